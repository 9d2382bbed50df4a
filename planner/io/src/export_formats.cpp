#include "snapplan/planner/io/export_formats.h"

#include "snapplan/planner/polynomial/monomial.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <iomanip>
#include <sstream>

namespace snapplan::planner {

namespace {

constexpr int kCrazyflieCoefficients = 8;  // degree 7 (the firmware's PP_DEGREE)
constexpr int kCrazyflieMatchedOrder = 2;  // position, velocity, acceleration at the knots
constexpr int kMaxRefitParts = 64;
constexpr double kMaxPieces = 100000;  // per vehicle: a bound on the work and the file, checked first

// One piece of a vehicle's trajectory: a duration and the ascending power-basis
// coefficients of x, y, z, yaw in local time.
struct Piece {
  double t0 = 0.0, duration = 0.0;
  std::array<Eigen::VectorXd, kAxisCount> axes;
};

std::vector<Piece> pieces_of(const VehiclePlan& vehicle) {
  std::vector<Piece> pieces;
  const PiecewisePolynomial& x = vehicle.axis(Axis::kX);
  for (int w = 0; w < x.segment_count(); ++w) {
    Piece piece{.t0 = x.knots()[w], .duration = x.duration(w), .axes = {}};
    for (int a = 0; a < kAxisCount; ++a) piece.axes[a] = vehicle.axes[a].monomial_coefficients(w);
    pieces.push_back(std::move(piece));
  }
  return pieces;
}

std::ostringstream number_stream() {
  std::ostringstream out;
  out << std::setprecision(17);
  return out;
}

// One segment as `parts` equal pieces, each refitted to degree 7 (pos/vel/acc kept at its
// ends); the worst deviation from the plan, position (m) and yaw (rad), checked densely.
std::vector<Piece> refitted(const VehiclePlan& vehicle, int w, const Piece& segment, int parts, int samples,
                            double& position_deviation, double& yaw_deviation) {
  std::vector<Piece> out;
  position_deviation = yaw_deviation = 0.0;
  const double length = segment.duration / parts;
  for (int k = 0; k < parts; ++k) {
    Piece piece{.t0 = segment.t0 + k * length, .duration = length, .axes = {}};
    for (int a = 0; a < kAxisCount; ++a)
      piece.axes[a] = refit_monomial(shifted_monomial(segment.axes[a], k * length), length,
                                     kCrazyflieCoefficients, kCrazyflieMatchedOrder);
    for (int i = 0; i <= samples; ++i) {
      const double s = length * i / samples, local = k * length + s;
      Eigen::Vector3d error;
      for (int a = 0; a < 3; ++a)
        error[a] = evaluate_monomial(piece.axes[a], s) - vehicle.axes[a].evaluate_segment(w, local, 0);
      position_deviation = std::max(position_deviation, error.norm());
      yaw_deviation =
          std::max(yaw_deviation, std::abs(evaluate_monomial(piece.axes[3], s) -
                                           vehicle.axis(Axis::kYaw).evaluate_segment(w, local, 0)));
    }
    out.push_back(std::move(piece));
  }
  return out;
}

// Degree 7 for the firmware: padded (exact), or refitted, each segment split in 2, 4, … up
// to kMaxRefitParts equal pieces until the deviation is within the tolerance.
bool to_crazyflie_degree(const VehiclePlan& vehicle, std::vector<Piece>& pieces, const ExportOptions& options,
                         ExportResult& result) {
  std::vector<Piece> out;
  for (size_t w = 0; w < pieces.size(); ++w) {
    Piece& segment = pieces[w];
    if (segment.axes[0].size() <= kCrazyflieCoefficients) {
      for (auto& a : segment.axes) a.conservativeResizeLike(Eigen::VectorXd::Zero(kCrazyflieCoefficients));
      out.push_back(std::move(segment));
      continue;
    }
    ++result.refitted_segments;
    double position = 0.0, yaw = 0.0;
    std::vector<Piece> fitted;
    for (int parts = 1; parts <= kMaxRefitParts; parts *= 2) {
      fitted =
          refitted(vehicle, static_cast<int>(w), segment, parts, options.deviation_samples, position, yaw);
      if (std::max(position, yaw) <= options.max_deviation) break;
    }
    result.refit_pieces += static_cast<int>(fitted.size()) - 1;
    result.position_deviation = std::max(result.position_deviation, position);
    result.yaw_deviation = std::max(result.yaw_deviation, yaw);
    for (Piece& piece : fitted) out.push_back(std::move(piece));
  }
  pieces = std::move(out);
  if (std::max(result.position_deviation, result.yaw_deviation) <= options.max_deviation) return true;
  std::ostringstream why;
  why << "vehicle " << vehicle.id << ": refitting to degree 7 (segments split in up to " << kMaxRefitParts
      << " pieces) deviates " << result.position_deviation << " m in position and " << result.yaw_deviation
      << " rad in yaw, above --max-deviation " << options.max_deviation
      << " (plan with basis.coefficients 8 for an exact export, or allow more)";
  result.error = why.str();
  return false;
}

// Pieces no longer than the limit, each split exactly into equal parts.
std::vector<Piece> split_long_pieces(const std::vector<Piece>& pieces, double limit, int& added) {
  std::vector<Piece> out;
  for (const Piece& piece : pieces) {
    const int parts = std::max(1, static_cast<int>(std::ceil(piece.duration / limit)));
    added += parts - 1;
    for (int k = 0; k < parts; ++k) {
      const double shift = piece.duration * k / parts;
      Piece part{.t0 = piece.t0 + shift, .duration = piece.duration / parts, .axes = {}};
      for (int a = 0; a < kAxisCount; ++a) part.axes[a] = shifted_monomial(piece.axes[a], shift);
      out.push_back(std::move(part));
    }
  }
  return out;
}

// "x^0,…,x^{n−1},y^0,…,yaw^{n−1}", after `first` and a comma when `first` is given.
std::string axis_header(int coefficients, std::string_view first) {
  std::ostringstream header;
  header << first;
  bool comma = !first.empty();
  for (const char* name : {"x", "y", "z", "yaw"})
    for (int j = 0; j < coefficients; ++j) {
      header << (comma ? "," : "") << name << '^' << j;
      comma = true;
    }
  return header.str();
}

void write_coefficients(const Piece& piece, std::ostream& out) {
  for (const auto& a : piece.axes)
    for (double c : a) out << ',' << c;
}

std::string crazyflie_text(const std::vector<Piece>& pieces) {
  std::ostringstream out = number_stream();
  out << axis_header(kCrazyflieCoefficients, "Duration") << "\n";
  for (const Piece& piece : pieces) {
    out << piece.duration;
    write_coefficients(piece, out);
    out << "\n";
  }
  return out.str();
}

std::string eth_yaml_text(const std::vector<Piece>& pieces) {
  std::ostringstream out = number_stream();
  out << "segments:\n";
  for (const Piece& piece : pieces) {
    out << "  - N: " << piece.axes[0].size() << "\n    D: 4\n    time: " << std::llround(piece.duration * 1e9)
        << "\n    coefficients:\n";
    for (const auto& a : piece.axes) {
      out << "      - [";
      for (Eigen::Index j = 0; j < a.size(); ++j) out << (j ? ", " : "") << a[j];
      out << "]\n";
    }
  }
  return out.str();
}

std::string monomial_json_text(const Plan& plan) {
  nlohmann::ordered_json file = {{"format", kMonomialFormat}, {"vehicles", nlohmann::ordered_json::array()}};
  for (const VehiclePlan& vehicle : plan.vehicles) {
    nlohmann::ordered_json segments = nlohmann::ordered_json::array();
    for (const Piece& piece : pieces_of(vehicle)) {
      nlohmann::ordered_json segment = {{"t0", piece.t0}, {"t1", piece.t0 + piece.duration}};
      const char* names[] = {"x", "y", "z", "yaw"};
      for (int a = 0; a < kAxisCount; ++a)
        segment[names[a]] =
            std::vector<double>(piece.axes[a].data(), piece.axes[a].data() + piece.axes[a].size());
      segments.push_back(std::move(segment));
    }
    file["vehicles"].push_back(
        {{"id", vehicle.id}, {"model", vehicle.model}, {"segments", std::move(segments)}});
  }
  return file.dump(2) + "\n";
}

std::string csv_text(const Plan& plan) {
  std::ostringstream out = number_stream();
  out << "vehicle,t0,duration," << axis_header(plan.basis.coefficients, "") << "\n";
  for (const VehiclePlan& vehicle : plan.vehicles)
    for (const Piece& piece : pieces_of(vehicle)) {
      out << vehicle.id << ',' << piece.t0 << ',' << piece.duration;
      write_coefficients(piece, out);
      out << "\n";
    }
  return out.str();
}

}  // namespace

std::optional<ExportFormat> export_format_named(std::string_view name) {
  if (name == "crazyflie") return ExportFormat::kCrazyflie;
  if (name == "eth-yaml") return ExportFormat::kEthYaml;
  if (name == "monomial-json") return ExportFormat::kMonomialJson;
  if (name == "csv") return ExportFormat::kCsv;
  return std::nullopt;
}

ExportResult export_plan(const Plan& plan, ExportFormat format, const ExportOptions& options) {
  ExportResult result;
  if (format == ExportFormat::kMonomialJson || format == ExportFormat::kCsv) {
    result.files.push_back({"", format == ExportFormat::kCsv ? csv_text(plan) : monomial_json_text(plan)});
    return result;
  }
  for (const VehiclePlan& vehicle : plan.vehicles) {
    std::vector<Piece> pieces = pieces_of(vehicle);
    if (format == ExportFormat::kEthYaml) {
      result.files.push_back({vehicle.id, eth_yaml_text(pieces)});
      continue;
    }
    if (!to_crazyflie_degree(vehicle, pieces, options, result)) {
      result.files.clear();
      return result;
    }
    double wanted = 0.0;  // the pieces splitting would make, counted before any is made
    for (const Piece& piece : pieces)
      wanted += std::max(1.0, std::ceil(piece.duration / options.max_piece_duration));
    if (!(wanted <= kMaxPieces)) {
      std::ostringstream why;
      why << "vehicle " << vehicle.id << ": --max-piece-duration " << options.max_piece_duration
          << " s would split " << vehicle.end_time() - vehicle.start_time() << " s of flight into " << wanted
          << " pieces, more than " << kMaxPieces;
      result.error = why.str();
      result.files.clear();
      return result;
    }
    pieces = split_long_pieces(pieces, options.max_piece_duration, result.split_pieces);
    result.most_pieces = std::max(result.most_pieces, static_cast<int>(pieces.size()));
    result.files.push_back({vehicle.id, crazyflie_text(pieces)});
  }
  return result;
}

}  // namespace snapplan::planner
