#include "snapplan/planner/analysis/feasibility.h"

#include "snapplan/planner/analysis/flatness.h"
#include "snapplan/planner/polynomial/bernstein.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <sstream>

namespace snapplan::planner {

namespace {

// Sampled peaks are refined until bound − value ≤ this × |value| (or the budget runs out).
constexpr double kSampledRelativeTolerance = 1e-7;
constexpr int kMaxRefinements = 4000;

// σ and its derivatives on one segment at local time s (no knot ambiguity), from the
// Legendre series of every derivative: one recurrence per time serves all 18 values.
class SegmentOutputs {
 public:
  SegmentOutputs(const VehiclePlan& plan, int segment)
      : duration_(plan.axis(Axis::kX).duration(segment)), n_(plan.axis(Axis::kX).basis().coefficients()) {
    series_.resize(18, n_);
    for (int a = 0; a < 3; ++a)
      for (int d = 0; d <= 4; ++d)
        series_.row(5 * a + d) = plan.axes[a].legendre_series(segment, d).transpose();
    for (int d = 0; d <= 2; ++d)
      series_.row(15 + d) = plan.axis(Axis::kYaw).legendre_series(segment, d).transpose();
  }

  FlatOutputs operator()(double s) const {
    double legendre[32];
    legendre_values(2.0 * s / duration_ - 1.0, n_, legendre);
    // The 18 values as a sum of the series' columns (18 contiguous numbers each): a loop the
    // compiler vectorises, where a general matrix-vector product pays its set-up per time.
    Eigen::Matrix<double, 18, 1> v = Eigen::Matrix<double, 18, 1>::Zero();
    for (int p = 0; p < n_; ++p) v += legendre[p] * series_.col(p);
    FlatOutputs sigma;
    Eigen::Vector3d* derivatives[] = {&sigma.position, &sigma.velocity, &sigma.acceleration, &sigma.jerk,
                                      &sigma.snap};
    for (int a = 0; a < 3; ++a)
      for (int d = 0; d <= 4; ++d) (*derivatives[d])[a] = v[5 * a + d];
    sigma.yaw = v[15];
    sigma.yaw_rate = v[16];
    sigma.yaw_acceleration = v[17];
    return sigma;
  }

 private:
  double duration_;
  int n_;
  Eigen::Matrix<double, 18, Eigen::Dynamic> series_;  // column p: the 18 series' p-th coefficients
};

// max (or min) over the plan of ‖(dᵈr/dtᵈ) + offset‖, certified (bernstein.h).
Peak certified_norm(const VehiclePlan& plan, int derivative, double offset_z, bool minimum, double tolerance,
                    std::string quantity, std::string unit, double scale) {
  Peak peak;
  peak.quantity = std::move(quantity);
  peak.unit = std::move(unit);
  peak.minimum = minimum;
  peak.certified = true;
  peak.value = peak.bound = minimum ? std::numeric_limits<double>::infinity() : -1.0;
  const PiecewisePolynomial& x = plan.axis(Axis::kX);
  for (int w = 0; w < x.segment_count(); ++w) {
    BernsteinPolynomial squared;
    for (int a = 0; a < 3; ++a) {
      BernsteinPolynomial component = BernsteinPolynomial::from_segment(plan.axes[a], w, derivative);
      if (a == 2 && offset_z != 0.0) component = component + BernsteinPolynomial::constant(offset_z);
      squared = a == 0 ? component * component : squared + component * component;
    }
    const double floor = tolerance * squared.coefficients().cwiseAbs().maxCoeff() + 1e-24;
    const CertifiedExtremum e =
        minimum ? certified_minimum(squared, floor) : certified_maximum(squared, floor);
    const double value = scale * std::sqrt(std::max(0.0, e.value)),
                 bound = scale * std::sqrt(std::max(0.0, e.bound));
    if (minimum ? value < peak.value : value > peak.value) {
      peak.value = value;
      peak.time = x.knots()[w] + e.u * x.duration(w);
      peak.segment = w;
    }
    peak.bound = minimum ? std::min(peak.bound, bound) : std::max(peak.bound, bound);
  }
  return peak;
}

struct SampledQuantity {
  const char* name;
  const char* unit;
  bool minimum;
  std::optional<double> limit;
  // Of the state and the rotor commands the motors need there, Ω + Ω̇/k_m (SampledPeaks).
  std::function<double(const FlatState&, const Eigen::Vector4d&)> value;
  bool uses_command = false;  // the commands cost two more evaluations of the map per time
};

std::vector<SampledQuantity> sampled_quantities(const VehicleModel& model) {
  std::vector<SampledQuantity> q = {
      {"tilt", "rad", false, model.max_tilt,
       [](const FlatState& s, const Eigen::Vector4d&) { return s.tilt(); }, false},
      {"body_rate_xy", "rad/s", false, model.max_body_rate_xy,
       [](const FlatState& s, const Eigen::Vector4d&) { return s.body_rate.head<2>().norm(); }, false},
      {"yaw_rate", "rad/s", false, model.max_yaw_rate,
       [](const FlatState& s, const Eigen::Vector4d&) { return std::abs(s.body_rate.z()); }, false},
      {"moment_x", "N m", false, std::nullopt,
       [](const FlatState& s, const Eigen::Vector4d&) { return std::abs(s.moments.x()); }, false},
      {"moment_y", "N m", false, std::nullopt,
       [](const FlatState& s, const Eigen::Vector4d&) { return std::abs(s.moments.y()); }, false},
      {"moment_z", "N m", false, std::nullopt,
       [](const FlatState& s, const Eigen::Vector4d&) { return std::abs(s.moments.z()); }, false},
  };
  static const char* const max_names[] = {"rotor_1_speed_max", "rotor_2_speed_max", "rotor_3_speed_max",
                                          "rotor_4_speed_max"};
  static const char* const min_names[] = {"rotor_1_speed_min", "rotor_2_speed_min", "rotor_3_speed_min",
                                          "rotor_4_speed_min"};
  static const char* const command_max_names[] = {"rotor_1_command_max", "rotor_2_command_max",
                                                  "rotor_3_command_max", "rotor_4_command_max"};
  static const char* const command_min_names[] = {"rotor_1_command_min", "rotor_2_command_min",
                                                  "rotor_3_command_min", "rotor_4_command_min"};
  for (int i = 0; i < 4; ++i) {
    q.push_back({max_names[i], "rpm", false, model.max_rotor_speed,
                 [i](const FlatState& s, const Eigen::Vector4d&) { return s.signed_rotor_speed(i); }, false});
    q.push_back({min_names[i], "rpm", true, model.min_rotor_speed,
                 [i](const FlatState& s, const Eigen::Vector4d&) { return s.signed_rotor_speed(i); }, false});
  }
  for (int i = 0; i < 4; ++i) {
    q.push_back({command_max_names[i], "rpm", false, model.max_rotor_speed,
                 [i](const FlatState&, const Eigen::Vector4d& command) { return command[i]; }, true});
    q.push_back({command_min_names[i], "rpm", true, model.min_rotor_speed,
                 [i](const FlatState&, const Eigen::Vector4d& command) { return command[i]; }, true});
  }
  return q;
}

void set_verdict(Peak& peak) {
  if (!peak.limit) return;
  const double sign = peak.minimum ? -1.0 : 1.0;  // compare as maxima
  if (sign * (peak.value - *peak.limit) > 0.0)
    peak.verdict = Verdict::kInfeasible;
  else if (sign * (peak.bound - *peak.limit) <= 0.0)
    peak.verdict = Verdict::kFeasible;
  else
    peak.verdict = Verdict::kUndetermined;
}

// The certified peaks: speed, acceleration, jerk, snap, and the total thrust m‖r̈ + g z_W‖
// against four rotors' range (2.3).
std::vector<Peak> certified_peaks(const VehiclePlan& plan, const VehicleModel& model, double tol) {
  const double m = model.mass;
  std::vector<Peak> peaks;
  peaks.push_back(certified_norm(plan, 1, 0.0, false, tol, "speed", "m/s", 1.0));
  peaks.push_back(certified_norm(plan, 2, 0.0, false, tol, "acceleration", "m/s^2", 1.0));
  peaks.push_back(certified_norm(plan, 3, 0.0, false, tol, "jerk", "m/s^3", 1.0));
  peaks.push_back(certified_norm(plan, 4, 0.0, false, tol, "snap", "m/s^4", 1.0));
  peaks.push_back(certified_norm(plan, 2, kGravity, false, tol, "thrust_max", "N", m));
  peaks.back().limit = 4.0 * model.max_rotor_thrust();
  peaks.push_back(certified_norm(plan, 2, kGravity, true, tol, "thrust_min", "N", m));
  peaks.back().limit = 4.0 * model.min_rotor_thrust();
  return peaks;
}

// Intervals of one segment's grid: the rate's, within [min, max] per segment. Clamped before
// the conversion, so no duration overflows it (NaN takes the most).
int grid_intervals(double duration, const FeasibilityOptions& options) {
  const double wanted = std::ceil(duration * options.sample_rate_hz);
  const double lowest = std::max(options.min_samples_per_segment, 1);
  const double highest = std::max<double>(options.max_samples_per_segment, lowest);
  return static_cast<int>(std::isnan(wanted) ? highest : std::clamp(wanted, lowest, highest));
}

// The flatness-map quantities, in two passes with memory per segment, not per sample.
// 1. Every segment's grid in time order (the map's continuous choices run through the whole
//    plan), each quantity's values on it reduced at once to the segment's best value and
//    its bound max(g(a), g(b)) + M̂₂ (b − a)²/8 over the grid intervals (M̂₂: twice the
//    largest second difference over h², the segment's estimated curvature). The state that
//    seeds each segment is kept, so its grid can be computed again exactly.
// 2. Per segment whose bound beats some quantity's best (plus the tolerance): its grid again
//    (kept from pass 1 while the kept grids are small), and a best-first refinement of its
//    intervals against the quantity's best so far. Segments are taken in time order; the
//    best only grows, so the result is the same as a global best-first search to the
//    tolerance, and the bound is the largest bound left unrefined.
class SampledPeaks {
 public:
  SampledPeaks(const VehiclePlan& plan, const VehicleModel& model, const FeasibilityOptions& options)
      : plan_(plan),
        map_(model),
        x_(plan.axis(Axis::kX)),
        options_(options),
        quantities_(sampled_quantities(model)) {}

  // Pass 1, with the grid states counted in the report.
  void sample(FeasibilityReport& report) {
    const int segments = x_.segment_count();
    summaries_.assign(quantities_.size(), std::vector<Summary>(segments));
    seeds_.resize(segments);
    kept_.assign(segments, Grid{});
    long kept_states = 0;
    FlatState previous;
    for (int w = 0; w < segments; ++w) {
      seeds_[w] = previous;
      Grid& grid = kept_states < kKeptStates ? kept_[w] : scratch_;
      build_grid(w, grid);
      for (const FlatState& state : grid.states) {
        report.free_fall_samples += state.free_fall;
        report.yaw_singular_samples += state.yaw_singular;
      }
      report.samples += static_cast<int>(grid.states.size());
      previous = grid.states.back();
      if (&grid == &kept_[w]) kept_states += static_cast<long>(grid.states.size());
      for (size_t q = 0; q < quantities_.size(); ++q) summaries_[q][w] = summarise(q, w, grid);
    }
  }

  // Pass 2: the peaks, in quantity order; refinement evaluations are added to `samples`.
  std::vector<Peak> peaks(int& samples) {
    const size_t count = quantities_.size();
    std::vector<Search> searches(count);
    for (size_t q = 0; q < count; ++q) {
      Search& search = searches[q];
      for (int w = 0; w < x_.segment_count(); ++w)
        if (summaries_[q][w].best > search.best.value)
          search.best = {summaries_[q][w].best, summaries_[q][w].best_time, w};
      search.tolerance = kSampledRelativeTolerance * std::max(std::abs(search.best.value), 1e-12);
    }
    for (int w = 0; w < x_.segment_count(); ++w) {
      const Grid* grid = nullptr;
      std::optional<SegmentOutputs> outputs;
      for (size_t q = 0; q < count; ++q) {
        Search& search = searches[q];
        if (summaries_[q][w].upper <= search.best.value + search.tolerance) continue;
        if (search.evaluations >= kMaxRefinements) {
          search.unrefined = std::max(search.unrefined, summaries_[q][w].upper);
          continue;
        }
        if (!grid) {
          grid = &grid_of(w);
          outputs.emplace(plan_, w);
        }
        refine(q, w, *grid, *outputs, search, samples);
      }
    }
    std::vector<Peak> out;
    for (size_t q = 0; q < count; ++q) out.push_back(peak_of(q, searches[q]));
    return out;
  }

 private:
  // Grids of this many states in all are kept from pass 1 (about 7 MB); beyond, pass 2
  // computes the grids it needs again.
  static constexpr long kKeptStates = 32768;

  struct Grid {
    double h = 0.0;
    std::vector<FlatState> states;
    std::vector<Eigen::Vector4d> commands;  // Ω + Ω̇/k_m at each state
  };
  struct Summary {
    double best = -std::numeric_limits<double>::infinity(), best_time = 0.0;
    double upper = -std::numeric_limits<double>::infinity();
    double curvature = 0.0;
  };
  struct Best {
    double value = -std::numeric_limits<double>::infinity(), local_time = 0.0;
    int segment = 0;
  };
  struct Search {
    Best best;
    double tolerance = 0.0;
    double unrefined = -std::numeric_limits<double>::infinity();  // the largest bound left
    int evaluations = 0;
  };
  struct Interval {
    double upper;
    int left;  // the grid state that seeds the continuous choices
    double a, b, ga, gb;
    bool operator<(const Interval& other) const { return upper < other.upper; }
  };

  // The quantity as a maximum (minima negated).
  double g(size_t q, const FlatState& state, const Eigen::Vector4d& command) const {
    return (quantities_[q].minimum ? -1.0 : 1.0) * quantities_[q].value(state, command);
  }

  void build_grid(int w, Grid& grid) const {
    const SegmentOutputs outputs(plan_, w);
    const double T = x_.duration(w);
    const int intervals = grid_intervals(T, options_);
    grid.h = T / intervals;
    grid.states.clear();
    FlatState previous = seeds_[w];
    for (int i = 0; i <= intervals; ++i) {
      const double s = i == intervals ? T : i * grid.h;
      previous = map_(outputs(s), w > 0 || i > 0 ? &previous : nullptr);
      grid.states.push_back(previous);
    }
    commands_from_grid(grid);
  }
  const Grid& grid_of(int w) {
    if (!kept_[w].states.empty()) return kept_[w];
    build_grid(w, scratch_);
    return scratch_;
  }

  double interval_end(int w, const Grid& grid, int i) const {
    return i + 1 == static_cast<int>(grid.states.size()) - 1 ? x_.duration(w) : (i + 1) * grid.h;
  }

  Summary summarise(size_t q, int w, const Grid& grid) {
    values_.resize(grid.states.size());
    Summary summary;
    for (size_t i = 0; i < grid.states.size(); ++i) {
      values_[i] = g(q, grid.states[i], grid.commands[i]);
      if (values_[i] > summary.best) {
        summary.best = values_[i];
        summary.best_time = std::min(i * grid.h, x_.duration(w));
      }
    }
    const int n = static_cast<int>(values_.size()) - 1;
    double second = 0.0;  // largest |second difference|
    for (int i = 1; i < n; ++i)
      second = std::max(second, std::abs(values_[i + 1] - 2.0 * values_[i] + values_[i - 1]));
    summary.curvature = 2.0 * second / (grid.h * grid.h);  // M̂₂, with a factor 2 of margin
    for (int i = 0; i < n; ++i) {
      const double width = interval_end(w, grid, i) - i * grid.h;
      summary.upper = std::max(
          summary.upper, std::max(values_[i], values_[i + 1]) + summary.curvature * width * width / 8.0);
    }
    return summary;
  }

  // Best-first bisection of segment w's intervals whose bound beats the search's best.
  void refine(size_t q, int w, const Grid& grid, const SegmentOutputs& outputs, Search& search,
              int& samples) {
    const double curvature = summaries_[q][w].curvature;
    std::priority_queue<Interval> open;
    const int n = static_cast<int>(grid.states.size()) - 1;
    for (int i = 0; i < n; ++i) {
      const double a = i * grid.h, b = interval_end(w, grid, i);
      const double ga = g(q, grid.states[i], grid.commands[i]),
                   gb = g(q, grid.states[i + 1], grid.commands[i + 1]);
      const double upper = std::max(ga, gb) + curvature * (b - a) * (b - a) / 8.0;
      if (upper > search.best.value + search.tolerance) open.push({upper, i, a, b, ga, gb});
    }
    const bool uses_command = quantities_[q].uses_command;
    while (!open.empty() && open.top().upper > search.best.value + search.tolerance &&
           search.evaluations < kMaxRefinements) {
      const Interval interval = open.top();
      open.pop();
      ++search.evaluations;
      const double middle = 0.5 * (interval.a + interval.b);
      const FlatState at_middle = map_(outputs(middle), &grid.states[interval.left]);
      const Eigen::Vector4d command =
          uses_command ? command_at(outputs, w, middle, 1e-3 * (interval.b - interval.a), at_middle)
                       : Eigen::Vector4d::Zero();
      const double gm = g(q, at_middle, command);
      samples += uses_command ? 3 : 1;
      if (gm > search.best.value) search.best = {gm, middle, w};
      const double half = 0.5 * (interval.b - interval.a), slack = curvature * half * half / 8.0;
      open.push({std::max(interval.ga, gm) + slack, interval.left, interval.a, middle, interval.ga, gm});
      open.push({std::max(gm, interval.gb) + slack, interval.left, middle, interval.b, gm, interval.gb});
    }
    if (!open.empty() && open.top().upper > search.best.value)
      search.unrefined = std::max(search.unrefined, open.top().upper);
  }

  Peak peak_of(size_t q, const Search& search) const {
    const SampledQuantity& quantity = quantities_[q];
    const double sign = quantity.minimum ? -1.0 : 1.0;
    Peak peak;
    peak.quantity = quantity.name;
    peak.unit = quantity.unit;
    peak.minimum = quantity.minimum;
    peak.value = sign * search.best.value;
    peak.bound = sign * std::max(search.best.value, search.unrefined);
    peak.time = x_.knots()[search.best.segment] + search.best.local_time;
    peak.segment = search.best.segment;
    peak.certified = false;
    peak.limit = quantity.limit;
    return peak;
  }

  // The rotor commands the first-order motor model needs to give the planned speeds Ω,
  // Ω + Ω̇/k_m (flight_simulator.h): Ω̇ by central differences over the grid (one-sided at
  // the segment's ends), an estimate like the grid's other quantities.
  void commands_from_grid(Grid& grid) const {
    const int n = static_cast<int>(grid.states.size()) - 1;
    const double k_m = map_.model().motor_gain;
    grid.commands.resize(grid.states.size());
    for (int i = 0; i <= n; ++i) {
      const int a = std::max(i - 1, 0), b = std::min(i + 1, n);
      const Eigen::Vector4d rate =
          (signed_speeds(grid.states[b]) - signed_speeds(grid.states[a])) / ((b - a) * grid.h);
      grid.commands[i] = signed_speeds(grid.states[i]) + rate / k_m;
    }
  }
  // The same at a local time s between grid points, by central differences over ±delta.
  Eigen::Vector4d command_at(const SegmentOutputs& outputs, int segment, double s, double delta,
                             const FlatState& state) const {
    const double T = x_.duration(segment), a = std::max(s - delta, 0.0), b = std::min(s + delta, T);
    const Eigen::Vector4d rate =
        (signed_speeds(map_(outputs(b), &state)) - signed_speeds(map_(outputs(a), &state))) / (b - a);
    return signed_speeds(state) + rate / map_.model().motor_gain;
  }
  static Eigen::Vector4d signed_speeds(const FlatState& state) {
    return {state.signed_rotor_speed(0), state.signed_rotor_speed(1), state.signed_rotor_speed(2),
            state.signed_rotor_speed(3)};
  }

  const VehiclePlan& plan_;
  const FlatnessMap map_;
  const PiecewisePolynomial& x_;
  const FeasibilityOptions& options_;
  const std::vector<SampledQuantity> quantities_;
  std::vector<std::vector<Summary>> summaries_;  // [quantity][segment]
  std::vector<FlatState> seeds_;                 // the state before each segment's grid
  std::vector<Grid> kept_;                       // pass 1's grids, while they are few
  Grid scratch_;                                 // a grid computed again
  std::vector<double> values_;                   // one quantity on one grid
};

}  // namespace

FeasibilityReport analyze_feasibility(const VehiclePlan& plan, const VehicleModel& model,
                                      const FeasibilityOptions& options) {
  FeasibilityReport report;
  report.peaks = certified_peaks(plan, model, options.relative_tolerance);
  SampledPeaks sampled(plan, model, options);
  sampled.sample(report);
  for (Peak& peak : sampled.peaks(report.samples)) report.peaks.push_back(std::move(peak));
  for (Peak& peak : report.peaks) {
    set_verdict(peak);
    if (peak.verdict == Verdict::kInfeasible)
      report.verdict = Verdict::kInfeasible;
    else if (peak.verdict == Verdict::kUndetermined && report.verdict == Verdict::kFeasible)
      report.verdict = Verdict::kUndetermined;
  }
  return report;
}

std::optional<double> minimum_time_scale(const VehiclePlan& plan, const VehicleModel& model,
                                         const FeasibilityOptions& options) {
  // The scan samples each scaled plan at the same relative times as the plan itself (its
  // grid rate scales with 1/α), so slow scalings cost no more than fast ones; the bracket's
  // ends and the bisection use the caller's options, so α* is exactly as feasible as
  // analyze_feasibility(time_scaled(plan, α*), model, options) says.
  auto feasible = [&](double alpha, bool coarse) {
    FeasibilityOptions scaled = options;
    if (coarse) scaled.sample_rate_hz = options.sample_rate_hz / alpha;
    return analyze_feasibility(time_scaled(plan, alpha), model, scaled).verdict == Verdict::kFeasible;
  };
  constexpr double kLargest = 64.0, kSmallest = 1.0 / 64.0;
  const double ratio = std::pow(2.0, 0.25);
  double upper = kLargest;
  if (!feasible(upper, true)) return std::nullopt;
  double lower = upper / ratio;
  while (feasible(lower, true)) {
    upper = lower;
    if (upper <= kSmallest * (1.0 + 1e-12)) break;
    lower = upper / ratio;
  }
  while (!feasible(upper, false)) {  // the coarse grid was too kind near a limit
    lower = upper;
    upper *= ratio;
  }
  if (upper <= kSmallest * (1.0 + 1e-12)) return upper;
  while (upper - lower > 1e-8 * upper) {
    const double middle = 0.5 * (lower + upper);
    (feasible(middle, false) ? upper : lower) = middle;
  }
  return upper;
}

double certified_axis_peak(const VehiclePlan& plan, Axis axis, int derivative, double relative_tolerance,
                           double* time) {
  const PiecewisePolynomial& p = plan.axis(axis);
  double peak = -1.0;
  for (int w = 0; w < p.segment_count(); ++w) {
    const BernsteinPolynomial f = BernsteinPolynomial::from_segment(p, w, derivative);
    const double tolerance = relative_tolerance * f.coefficients().cwiseAbs().maxCoeff() + 1e-300;
    const CertifiedExtremum high = certified_maximum(f, tolerance), low = certified_minimum(f, tolerance);
    for (const CertifiedExtremum& e : {high, low})
      if (std::abs(e.value) > peak) {
        peak = std::abs(e.value);
        if (time) *time = p.knots()[w] + e.u * p.duration(w);
      }
  }
  return peak;
}

void fit_to_limits(VehiclePlan& plan, const VehicleModel& model, const FeasibilityOptions& options) {
  const std::optional<double> alpha = minimum_time_scale(plan, model, options);
  if (alpha && *alpha > 1.0) {
    std::optional<SafetyReport> safety = std::move(plan.safety);
    plan = time_scaled(plan, *alpha);
    plan.safety = std::move(safety);
    plan.feasibility = analyze_feasibility(plan, model, options);
    plan.feasibility->applied_time_scale = *alpha;
  } else if (!plan.feasibility) {
    plan.feasibility = analyze_feasibility(plan, model, options);
  }
  plan.feasibility->minimum_time_scale = alpha;
}

void fit_team_to_limits(std::vector<VehiclePlan>& plans, const std::vector<VehicleModel>& models,
                        const FeasibilityOptions& options) {
  double alpha = 1.0, origin = std::numeric_limits<double>::infinity();
  std::vector<std::optional<double>> own;
  for (size_t q = 0; q < plans.size(); ++q) {
    own.push_back(minimum_time_scale(plans[q], models[q], options));
    if (own.back()) alpha = std::max(alpha, *own.back());
    origin = std::min(origin, plans[q].start_time());
  }
  for (size_t q = 0; q < plans.size(); ++q) {
    VehiclePlan& plan = plans[q];
    if (alpha > 1.0) {
      std::optional<SafetyReport> safety = std::move(plan.safety);
      plan = time_scaled(plan, alpha, origin);
      plan.safety = std::move(safety);
      plan.feasibility.reset();
    }
    if (!plan.feasibility) plan.feasibility = analyze_feasibility(plan, models[q], options);
    plan.feasibility->applied_time_scale = alpha;
    plan.feasibility->minimum_time_scale = own[q];
  }
}

SafetyCheck check_safety(const VehiclePlan& plan, const SafetyThresholds& thresholds) {
  static const char* const axes[] = {"x", "y", "z"};
  SafetyCheck check;
  for (int d = 1; d <= 4; ++d)
    for (int a = 0; a < 3; ++a) {
      double& peak = check.peaks[d - 1][a];
      double& time = check.times[d - 1][a];
      peak = certified_axis_peak(plan, static_cast<Axis>(a), d, 1e-9, &time);
      if (const auto& threshold = thresholds.of_order(d); threshold && peak > *threshold) {
        std::ostringstream reason;
        reason << derivative_name(d) << " " << axes[a] << " " << peak << " > " << *threshold
               << " at t = " << time << " s";
        check.exceeded.push_back(reason.str());
      }
    }
  return check;
}

Vehicle with_final_velocity_free(const Vehicle& vehicle) {
  Vehicle relaxed = vehicle;
  for (int a = 0; a < 3; ++a) relaxed.keyframes.back().fixed[a][1].reset();
  return relaxed;
}

}  // namespace snapplan::planner
