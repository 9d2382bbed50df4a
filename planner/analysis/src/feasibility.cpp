#include "snapplan/planner/analysis/feasibility.h"

#include "snapplan/planner/analysis/flatness.h"
#include "snapplan/planner/polynomial/bernstein.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <future>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace snapplan::planner {

namespace {

// A sampled peak whose verdict is at stake — its bound past its limit while its value is not,
// or, with a reporting tolerance, its value near the limit (SampledPeaks::Search::open) — is
// refined until bound − value ≤ this × |value|: a limit is decided to that precision, where a
// peak far from it is reported as its grid gives it (or to FeasibilityOptions::
// sampled_tolerance, when set).
constexpr double kDecidingTolerance = 1e-7;
constexpr int kMaxRefinements = 4000;

// The derivatives of orders 0..kOrders−1 of every basis function at one time of a segment of
// duration 2 (where s = τ + 1), by function: table[p·kOrders + d] = dᵈφ_p/dτᵈ. A segment of
// duration T scales them exactly: the d-th derivative in s of c_p φ_p is (2/T)ᵈ (T/2)^{e_p}
// c_p dᵈφ_p/dτᵈ (e_p: LegendreBasis::duration_power). So one table per grid time serves
// every segment, with no series built per segment.
//
// Two times are tabled side by side, [(p·kOrders + d)·2 + lane], so that σ is evaluated at
// two times at once in vector registers (SegmentOutputs::at_pair): a block of n·kOrders·2
// numbers.
constexpr int kOrders = 6;  // σ through its crackle
void basis_derivatives(const LegendreBasis& basis, double tau0, double tau1, double* block) {
  double values[32];  // n ≤ 32
  const double tau[2] = {tau0, tau1};
  for (int lane = 0; lane < 2; ++lane)
    for (int d = 0; d < kOrders; ++d) {
      basis.evaluate(tau[lane] + 1.0, 2.0, d, values);
      for (int p = 0; p < basis.coefficients(); ++p) block[(p * kOrders + d) * 2 + lane] = values[p];
    }
}

// A table of one basis (and size) built once in a process, for the last few bases asked for:
// each call site keeps its own (Build's type is its lambda's).
template <typename Table, typename Build>
std::shared_ptr<const Table> cached_table(const LegendreBasis& basis, int size, Build build) {
  struct Entry {
    int coefficients, minimized_derivative, size;
    std::shared_ptr<const Table> table;
  };
  constexpr size_t kKept = 8;
  static std::mutex mutex;
  static std::vector<Entry> cache;
  const std::lock_guard lock(mutex);
  for (const Entry& entry : cache)
    if (entry.coefficients == basis.coefficients() &&
        entry.minimized_derivative == basis.minimized_derivative() && entry.size == size)
      return entry.table;
  auto table = std::make_shared<const Table>(build());
  if (cache.size() == kKept) cache.erase(cache.begin());
  cache.push_back({basis.coefficients(), basis.minimized_derivative(), size, table});
  return table;
}

// The blocks at the grid's times τ_i = 2i/intervals − 1: block k holds states 2k and 2k + 1,
// an odd last state paired with itself. A few kB at the default grid, whose evaluations would cost
// a small report several per cent each time: a process keeps them for grids of up to
// kKeptIntervals (100 kB at n = 10), and builds a finer one's for each report, so that a
// caller's fine grid leaves no large table behind.
constexpr int kKeptIntervals = 256;
std::shared_ptr<const std::vector<double>> grid_tables(const LegendreBasis& basis, int intervals) {
  auto build = [&] {
    const size_t block = static_cast<size_t>(basis.coefficients()) * kOrders * 2;
    std::vector<double> tables((intervals / 2 + 1) * block);
    auto tau = [intervals](int i) { return 2.0 * std::min(i, intervals) / intervals - 1.0; };
    for (int k = 0; 2 * k <= intervals; ++k)
      basis_derivatives(basis, tau(2 * k), tau(2 * k + 1), &tables[k * block]);
    return tables;
  };
  if (intervals > kKeptIntervals) return std::make_shared<const std::vector<double>>(build());
  return cached_table<std::vector<double>>(basis, intervals, build);
}

// Column p: the Bernstein coefficients (degree n − 1, in u = (τ + 1)/2) of basis function p on
// a segment of duration 2, so that a segment's are those of its scaled coefficients
// (SegmentOutputs) times this.
std::shared_ptr<const Eigen::MatrixXd> bernstein_table(const LegendreBasis& basis) {
  return cached_table<Eigen::MatrixXd>(basis, 0, [&] {
    const int n = basis.coefficients();
    Eigen::MatrixXd table(n, n);
    for (int p = 0; p < n; ++p) {
      Eigen::VectorXd unit = Eigen::VectorXd::Unit(n, p), series(n);
      basis.legendre_series(unit.data(), 2.0, series.data());
      bernstein_from_legendre(series.data(), n, table.col(p).data());
    }
    return table;
  });
}

// σ and its derivatives on one segment (no knot ambiguity), from its coefficients scaled by
// (T/2)^{e_p} and tables of basis derivatives at the time (basis_derivatives) — x, y and z
// share a basis, ψ has its own (a lower minimised derivative): one pass over the
// coefficients serves all 19 values.
class SegmentOutputs {
 public:
  static constexpr int kLargest = 32;  // LegendreBasis allows n ≤ 32

  SegmentOutputs(const VehiclePlan& plan, int segment)
      : position_basis_(plan.axis(Axis::kX).basis()),
        yaw_basis_(plan.axis(Axis::kYaw).basis()),
        duration_(plan.axis(Axis::kX).duration(segment)),
        position_(3, position_basis_.coefficients()),
        yaw_(yaw_basis_.coefficients()) {
    const double half = 0.5 * duration_;
    double powers[kLargest];  // (T/2)^e, e < n
    powers[0] = 1.0;
    for (int e = 1; e < kLargest; ++e) powers[e] = powers[e - 1] * half;
    auto scale = [&powers, segment](const PiecewisePolynomial& axis, double* out) {
      const Eigen::VectorXd& c = axis.coefficients(segment);
      for (int p = 0; p < c.size(); ++p) out[p] = c[p] * powers[axis.basis().duration_power(p)];
    };
    for (int a = 0; a < 3; ++a) {
      double scaled[kLargest];
      scale(plan.axis(static_cast<Axis>(a)), scaled);
      for (int p = 0; p < position_.cols(); ++p) position_(a, p) = scaled[p];
    }
    scale(plan.axis(Axis::kYaw), yaw_.data());
    rate_[0] = 1.0;
    for (int d = 1; d < kOrders; ++d) rate_[d] = rate_[d - 1] / half;  // (2/T)ᵈ
  }

  double duration() const { return duration_; }
  // c_p (T/2)^{e_p} of x, y, z: column p.
  const auto& scaled_positions() const { return position_; }
  // σ at local time s, its position left out (neither the map nor the norms use it): both
  // lanes of a block at that time.
  FlatOutputs operator()(double s) const {
    double position[kLargest * kOrders * 2], yaw[kLargest * kOrders * 2];
    const double tau = 2.0 * s / duration_ - 1.0;
    basis_derivatives(position_basis_, tau, tau, position);
    basis_derivatives(yaw_basis_, tau, tau, yaw);
    FlatOutputs sigma[2];
    at_pair(position, yaw, sigma);
    return sigma[0];
  }
  // σ at the two times of a block of the position basis and one of ψ's (basis_derivatives),
  // side by side in vector registers.
  void at_pair(const double* position_block, const double* yaw_block, FlatOutputs* sigma) const {
    using Pair = Eigen::Vector2d;
    Pair sum[kOrders][3], yaw[4];  // sum[d][a]: axis a's derivative d in τ (d = 0 unused)
    for (auto& orders : sum)
      for (Pair& pair : orders) pair.setZero();
    for (Pair& pair : yaw) pair.setZero();
    for (int p = 0; p < position_.cols(); ++p) {
      const double* e = position_block + p * kOrders * 2;
      for (int a = 0; a < 3; ++a) {
        const double c = position_(a, p);
        for (int d = 1; d < kOrders; ++d) sum[d][a] += c * Eigen::Map<const Pair>(e + 2 * d);
      }
    }
    for (int p = 0; p < yaw_.size(); ++p) {
      const double* e = yaw_block + p * kOrders * 2;
      for (int d = 0; d < 4; ++d) yaw[d] += yaw_[p] * Eigen::Map<const Pair>(e + 2 * d);
    }
    for (int lane = 0; lane < 2; ++lane) {
      auto derivative = [&](int d) {
        return Eigen::Vector3d(rate_[d] * sum[d][0][lane], rate_[d] * sum[d][1][lane],
                               rate_[d] * sum[d][2][lane]);
      };
      FlatOutputs& out = sigma[lane];
      out.velocity = derivative(1);
      out.acceleration = derivative(2);
      out.jerk = derivative(3);
      out.snap = derivative(4);
      out.crackle = derivative(5);
      out.yaw = yaw[0][lane];
      out.yaw_rate = rate_[1] * yaw[1][lane];
      out.yaw_acceleration = rate_[2] * yaw[2][lane];
      out.yaw_jerk = rate_[3] * yaw[3][lane];
    }
  }
  // The acceleration and yaw alone at one lane of a block, the same bits as at_pair (the same
  // sums in the same order): what a chain of attitudes needs (FlatnessMap::attitude).
  FlatOutputs acceleration_and_yaw(const double* position_block, const double* yaw_block, int lane) const {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int p = 0; p < position_.cols(); ++p)
      for (int a = 0; a < 3; ++a) sum[a] += position_(a, p) * position_block[(p * kOrders + 2) * 2 + lane];
    double yaw = 0.0;
    for (int p = 0; p < yaw_.size(); ++p) yaw += yaw_[p] * yaw_block[p * kOrders * 2 + lane];
    FlatOutputs sigma;
    sigma.acceleration = Eigen::Vector3d(rate_[2] * sum[0], rate_[2] * sum[1], rate_[2] * sum[2]);
    sigma.yaw = yaw;
    return sigma;
  }

 private:
  const LegendreBasis& position_basis_;
  const LegendreBasis& yaw_basis_;
  double duration_;
  // c_p (T/2)^{e_p}: column p for x, y, z; and ψ's. At most 32 each, stored inline.
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::ColMajor, 3, kLargest> position_;
  Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kLargest, 1> yaw_;
  double rate_[kOrders];
};

// One segment's position per axis in Bernstein form and its derivatives in t, by differencing
// the coefficients (each derivative times 1/T): one conversion per axis serves every
// certified quantity.
class SegmentBernstein {
 public:
  // From the segment's scaled coefficients and its basis's bernstein_table.
  SegmentBernstein(const SegmentOutputs& outputs, const Eigen::MatrixXd& table) {
    const double rate = 1.0 / outputs.duration();
    const auto& scaled = outputs.scaled_positions();
    degree_ = static_cast<int>(scaled.cols()) - 1;
    for (int k = 0; k <= degree_; ++k) {  // the three axes side by side: a general product's set-up
      double sum[3] = {0.0, 0.0, 0.0};    // would cost more than its arithmetic here
      for (int p = 0; p <= degree_; ++p)
        for (int a = 0; a < 3; ++a) sum[a] += table(k, p) * scaled(a, p);
      for (int a = 0; a < 3; ++a) forms_[a][0][k] = sum[a];
    }
    for (int a = 0; a < 3; ++a) {
      for (int d = 1; d <= 4; ++d)
        for (int k = 0; k + d <= degree_; ++k)
          forms_[a][d][k] = (degree_ - d + 1) * (forms_[a][d - 1][k + 1] - forms_[a][d - 1][k]) * rate;
    }
  }
  static constexpr int kLargest = SegmentOutputs::kLargest - 1;  // degree n − 1
  static constexpr int kSquaredSize = 2 * kLargest + 1;          // coefficients of a squared norm

  // ‖dᵈr/dtᵈ + offset_z z_W‖² as a function of u = (t − t_w)/T_w (a constant adds to every
  // coefficient), degree 2 (N − d), times `sign`, into `out` (kSquaredSize numbers at most):
  // returns the number of coefficients.
  int squared_norm(int derivative, double offset_z, double sign, double* out) const {
    if (degree_ < derivative) {  // the derivative vanishes (n_p ≤ its order)
      out[0] = sign * offset_z * offset_z;
      return 1;
    }
    const int degree = degree_ - derivative;
    double z[kLargest + 1];
    for (int k = 0; k <= degree; ++k) z[k] = forms_[2][derivative][k] + offset_z;
    sum_of_squares(forms_[0][derivative], forms_[1][derivative], z, degree, out);
    for (int k = 0; k <= 2 * degree; ++k) out[k] *= sign;
    return 2 * degree + 1;
  }

 private:
  int degree_ = 0;
  double forms_[3][5][kLargest + 1];
};

// A certified norm: scale · ‖dᵈr/dtᵈ + offset_z z_W‖, its maximum or its minimum.
struct CertifiedNorm {
  const char* name;
  const char* unit;
  int derivative;
  double offset_z, scale;
  bool minimum;
  std::optional<double> limit;
};

// The certified peaks: speed, acceleration, jerk, snap, and the total thrust m‖r̈ + g z_W‖
// against four rotors' range (2.3).
std::vector<CertifiedNorm> certified_norms(const VehicleModel& model) {
  return {{"speed", "m/s", 1, 0.0, 1.0, false, std::nullopt},
          {"acceleration", "m/s^2", 2, 0.0, 1.0, false, std::nullopt},
          {"jerk", "m/s^3", 3, 0.0, 1.0, false, std::nullopt},
          {"snap", "m/s^4", 4, 0.0, 1.0, false, std::nullopt},
          {"thrust_max", "N", 2, kGravity, model.mass, false, 4.0 * model.max_rotor_thrust()},
          {"thrust_min", "N", 2, kGravity, model.mass, true, 4.0 * model.min_rotor_thrust()}};
}

// The certified peaks over the plan, in two passes. 1 (add_segment, per segment): its squared
// norms and the bounds their hulls give (max or min coefficient), with the values at the
// segment's ends and at the sampled pass's grid times (sample()), which are attained. 2
// (peaks): per quantity, the segments in order of their hull bounds, each searched
// (certified_maximum) only while its hull can beat the best value so far by more than the
// tolerance — usually one or two segments, so the cost is one Bernstein form per segment and
// quantity plus the search of the few that hold the peak. The grid's values make the best
// so far close to the peak before any search, so the searches prune early.
class CertifiedPeaks {
 public:
  CertifiedPeaks(const VehiclePlan& plan, const VehicleModel& model, double tolerance)
      : plan_(plan),
        x_(plan.axis(Axis::kX)),
        norms_(certified_norms(model)),
        segments_(x_.segment_count()),
        tolerance_(tolerance),
        hull_(norms_.size() * segments_),
        floor_(norms_.size() * segments_),
        best_(norms_.size(), -std::numeric_limits<double>::infinity()),
        peaks_(norms_.size()),
        bernstein_(bernstein_table(x_.basis())),
        kept_segments_(std::min(segments_, kKeptSegments)),
        stride_(2 * x_.basis().coefficients() - 1),
        kept_(static_cast<size_t>(kept_segments_) * norms_.size() * stride_),
        sizes_(norms_.size()) {
    for (size_t q = 0; q < norms_.size(); ++q) {
      peaks_[q].quantity = norms_[q].name;
      peaks_[q].unit = norms_[q].unit;
      peaks_[q].minimum = norms_[q].minimum;
      peaks_[q].certified = true;
      peaks_[q].limit = norms_[q].limit;
    }
  }

  void add_segment(int w, const SegmentOutputs& outputs) {
    const SegmentBernstein forms(outputs, *bernstein_);
    double b[SegmentBernstein::kSquaredSize];
    int size = 0;
    for (size_t q = 0; q < norms_.size(); ++q) {
      if (q > 0 && same_norm(q - 1, q))  // the thrust's maximum and minimum: negated
        for (int k = 0; k < size; ++k) b[k] = -b[k];
      else
        size = forms.squared_norm(norms_[q].derivative, norms_[q].offset_z, sign(q), b);
      double largest = b[0], magnitude = 0.0;
      for (int k = 0; k < size; ++k)
        largest = std::max(largest, b[k]), magnitude = std::max(magnitude, std::abs(b[k]));
      hull_[q * segments_ + w] = largest;
      floor_[q * segments_ + w] = tolerance_ * magnitude + 1e-24;
      attain(q, b[0], w, 0.0);
      attain(q, b[size - 1], w, 1.0);
      sizes_[q] = size;
      if (w < kept_segments_) std::copy_n(b, size, kept(w, q));
    }
  }
  // Every norm at one of segment w's grid states, at u = (t − t_w)/T_w.
  void sample(int w, double u, const FlatOutputs& sigma) {
    const Eigen::Vector3d* derivatives[] = {nullptr, &sigma.velocity, &sigma.acceleration, &sigma.jerk,
                                            &sigma.snap};
    double value = 0.0;
    for (size_t q = 0; q < norms_.size(); ++q) {
      const Eigen::Vector3d& v = *derivatives[norms_[q].derivative];
      value = q > 0 && same_norm(q - 1, q)  // the thrust's minimum: its maximum's, negated
                  ? -value
                  : sign(q) * (v + Eigen::Vector3d(0.0, 0.0, norms_[q].offset_z)).squaredNorm();
      attain(q, value, w, u);
    }
  }

  // Pass 1 of segments [begin, end) as `later` (made for them alone) did it: their hull
  // bounds, and its attained values where they beat ours — strictly, so that a tie keeps the
  // earlier segment, as one pass in time order does.
  void take(const CertifiedPeaks& later, int begin, int end) {
    for (size_t q = 0; q < norms_.size(); ++q) {
      const size_t from = q * segments_ + begin, to = q * segments_ + end;
      std::copy(later.hull_.begin() + from, later.hull_.begin() + to, hull_.begin() + from);
      std::copy(later.floor_.begin() + from, later.floor_.begin() + to, floor_.begin() + from);
      for (int w = begin; w < std::min(end, kept_segments_); ++w)
        std::copy_n(later.kept(w, q), sizes_[q], kept(w, q));
      if (later.best_[q] > best_[q]) {
        best_[q] = later.best_[q];
        peaks_[q].segment = later.peaks_[q].segment;
        peaks_[q].time = later.peaks_[q].time;
      }
    }
  }

  std::vector<Peak> peaks() {
    std::vector<int> order;
    double b[SegmentBernstein::kSquaredSize];
    for (size_t q = 0; q < norms_.size(); ++q) {
      const double* hull = &hull_[q * segments_];
      const double* floor = &floor_[q * segments_];
      // Only segments whose hull beats pass 1's best can be searched (the best only grows):
      // the others give their hulls to the bound, and the few left are sorted.
      double bound = best_[q];
      order.clear();
      for (int w = 0; w < segments_; ++w)
        if (hull[w] > best_[q] + floor[w])
          order.push_back(w);
        else
          bound = std::max(bound, hull[w]);
      std::sort(order.begin(), order.end(), [&](int a, int b) { return hull[a] > hull[b]; });
      for (int w : order) {
        if (hull[w] <= best_[q] + floor[w]) {
          bound = std::max(bound, hull[w]);
          continue;
        }
        const double* norm = b;
        int size = sizes_[q];
        if (w < kept_segments_)
          norm = kept(w, q);
        else
          size = SegmentBernstein(SegmentOutputs(plan_, w), *bernstein_)
                     .squared_norm(norms_[q].derivative, norms_[q].offset_z, sign(q), b);
        const CertifiedExtremum e = certified_maximum(
            BernsteinPolynomial(Eigen::Map<const Eigen::VectorXd>(norm, size)), floor[w], best_[q]);
        attain(q, e.value, w, e.u);
        bound = std::max(bound, e.bound);
      }
      auto root = [&](double squared) {
        return norms_[q].scale * std::sqrt(std::max(0.0, sign(q) * squared));
      };
      peaks_[q].value = root(best_[q]);
      peaks_[q].bound = root(bound);
    }
    return std::move(peaks_);
  }

 private:
  double sign(size_t q) const { return norms_[q].minimum ? -1.0 : 1.0; }  // minima as maxima
  bool same_norm(size_t a, size_t b) const {
    return norms_[a].derivative == norms_[b].derivative && norms_[a].offset_z == norms_[b].offset_z &&
           norms_[a].minimum != norms_[b].minimum;
  }
  void attain(size_t q, double value, int w, double u) {
    if (value <= best_[q]) return;
    best_[q] = value;
    peaks_[q].segment = w;
    peaks_[q].time = std::min(x_.knots()[w] + u * x_.duration(w), x_.knots()[w + 1]);  // inside the plan
  }

  const VehiclePlan& plan_;
  const PiecewisePolynomial& x_;
  const std::vector<CertifiedNorm> norms_;
  const int segments_;
  const double tolerance_;
  // As maxima (minima negated), [quantity · segments + segment]: the hull bound, the tolerance.
  std::vector<double> hull_, floor_;
  std::vector<double> best_;  // per quantity, the best attained value so far
  std::vector<Peak> peaks_;
  const std::shared_ptr<const Eigen::MatrixXd> bernstein_;  // of the positions' basis
  // Pass 1's squared norms of the first kept_segments_ segments, for pass 2's searches there
  // (a segment's are about 1 kB at n = 10); beyond, pass 2 makes again the few it searches.
  static constexpr int kKeptSegments = 256;
  const int kept_segments_;
  const int stride_;          // the most coefficients a squared norm has, 2n − 1
  std::vector<double> kept_;  // [(segment · quantities + quantity) · stride_ + k]
  std::vector<int> sizes_;    // per quantity, its squared norm's coefficient count
  double* kept(int w, size_t q) { return &kept_[(w * norms_.size() + q) * stride_]; }
  const double* kept(int w, size_t q) const { return &kept_[(w * norms_.size() + q) * stride_]; }
};

// The quantities of the flatness map, in the order sampled_values() writes them.
struct SampledQuantity {
  const char* name;
  const char* unit;
  bool minimum;
  std::optional<double> limit;
};
constexpr int kSampledCount = 22;
using SampledValues = std::array<double, kSampledCount>;

std::vector<SampledQuantity> sampled_quantities(const VehicleModel& model) {
  std::vector<SampledQuantity> q = {
      {"tilt", "rad", false, model.max_tilt},
      {"body_rate_xy", "rad/s", false, model.max_body_rate_xy},
      {"yaw_rate", "rad/s", false, model.max_yaw_rate},
      {"moment_x", "N m", false, std::nullopt},
      {"moment_y", "N m", false, std::nullopt},
      {"moment_z", "N m", false, std::nullopt},
  };
  static const char* const names[4][4] = {
      {"rotor_1_speed_max", "rotor_1_speed_min", "rotor_1_command_max", "rotor_1_command_min"},
      {"rotor_2_speed_max", "rotor_2_speed_min", "rotor_2_command_max", "rotor_2_command_min"},
      {"rotor_3_speed_max", "rotor_3_speed_min", "rotor_3_command_max", "rotor_3_command_min"},
      {"rotor_4_speed_max", "rotor_4_speed_min", "rotor_4_command_max", "rotor_4_command_min"}};
  for (int kind = 0; kind < 2; ++kind)  // speeds, then commands
    for (int i = 0; i < 4; ++i) {
      q.push_back({names[i][2 * kind], "rpm", false, model.max_rotor_speed});
      q.push_back({names[i][2 * kind + 1], "rpm", true, model.min_rotor_speed});
    }
  return q;
}

// Every sampled quantity at one state, as maxima (minima negated). The rotor command is what
// a motor with first-order lag needs to give the planned speed Ω: Ω + Ω̇/k_m
// (flight_simulator.h), with Ω̇ exact from the map's rates.
SampledValues sampled_values(const FlatState& s, double motor_gain) {
  SampledValues g;
  g[0] = s.tilt();
  g[1] = s.body_rate.head<2>().norm();
  g[2] = std::abs(s.body_rate.z());
  for (int a = 0; a < 3; ++a) g[3 + a] = std::abs(s.moments[a]);
  const double inverse_gain = 1.0 / motor_gain;
  for (int i = 0; i < 4; ++i) {
    const double speed = s.signed_rotor_speed(i),
                 command = speed + s.signed_rotor_speed_rate(i) * inverse_gain;
    g[6 + 2 * i] = speed;
    g[7 + 2 * i] = -speed;
    g[14 + 2 * i] = command;
    g[15 + 2 * i] = -command;
  }
  return g;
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

// The flatness-map quantities, in two passes with memory per segment, not per sample.
// 1. Every segment's grid of FeasibilityOptions::grid_intervals in time order (the map's
//    continuous choices run through the whole plan), each quantity's values on it reduced at
//    once to the best value so far and the segment's bound max(g(a), g(b)) + M̂₂ (b − a)²/8
//    over its intervals (M̂₂: 4× the largest second difference over h², the segment's
//    estimated curvature). The state that seeds each segment is kept, so its grid can be
//    computed again exactly. The grid is the same in normalised time on every segment, so
//    its Legendre values are computed once per plan.
// 2. Per segment whose bound beats some quantity's best by more than the tolerance (Search):
//    its grid again (kept from pass 1 while the kept grids are small), and a best-first
//    refinement of its intervals against the quantity's best so far. Segments are taken in
//    time order; the best only grows, so the result is that of a global best-first search to
//    the tolerance, and the bound is the largest bound left unrefined.
class SampledPeaks {
 public:
  SampledPeaks(const VehiclePlan& plan, const VehicleModel& model, const FeasibilityOptions& options)
      : plan_(plan),
        map_(model),
        x_(plan.axis(Axis::kX)),
        segments_(x_.segment_count()),
        intervals_(std::max(options.grid_intervals, 2)),
        kept_segments_(
            static_cast<int>(std::min<long>(segments_, std::max<long>(kKeptStates / (intervals_ + 1), 1)))),
        tolerance_(options.sampled_tolerance),
        quantities_(sampled_quantities(model)),
        upper_(quantities_.size() * segments_),
        best_(quantities_.size()),
        seeds_(segments_),
        seed_free_fall_(segments_),
        kept_states_(static_cast<size_t>(kept_segments_) * (intervals_ + 1)),
        kept_values_(kept_states_.size()),
        scratch_states_(intervals_ + 1),
        scratch_values_(intervals_ + 1),
        position_tables_(grid_tables(x_.basis(), intervals_)),
        yaw_tables_(grid_tables(plan.axis(Axis::kYaw).basis(), intervals_)) {}

  // Pass 1 on segment w (segments in time order), with the grid states counted in the report
  // and each state's outputs given to the certified peaks as attained values.
  void add_segment(int w, const SegmentOutputs& outputs, FeasibilityReport& report,
                   CertifiedPeaks& certified) {
    seeds_[w] = previous_.rotation;
    seed_free_fall_[w] = previous_.free_fall;
    const Grid grid = build_grid(w, outputs, &certified);
    for (int i = 0; i < grid.size; ++i) {
      report.free_fall_samples += grid.states[i].free_fall;
      report.yaw_singular_samples += grid.states[i].yaw_singular;
    }
    report.samples += grid.size;
    if (!first_) first_ = grid.states[0];
    previous_ = grid.states[grid.size - 1];
    const Reductions r = reduce(grid);
    for (size_t q = 0; q < quantities_.size(); ++q) {
      if (r.largest[q] > best_[q].value)
        best_[q] = {r.largest[q], first_at(grid, q, r.largest[q]) * grid.h, w};
      upper_[w * quantities_.size() + q] = r.largest[q] + r.slack[q];
    }
  }

  // A second thread's pass 1 from segment w on (w > 0), seeded with the state that pass 1
  // over segments [0, w) passes on to w: only its attitude and free fall matter (flatness.h),
  // so the attitudes alone are chained over those segments (FlatnessMap::attitude, from the
  // accelerations and yaws on the same grid, SegmentOutputs::acceleration_and_yaw: the same
  // bits, at a fraction of pass 1's cost). The first state it computes is kept for
  // continues_into().
  void start_at(int w) {
    FlatState previous;
    for (int s = 0; s < w; ++s) {
      const SegmentOutputs outputs(plan_, s);
      for (int i = 0; i <= intervals_; ++i)
        previous = FlatnessMap::attitude(outputs.acceleration_and_yaw(position_block(i), yaw_block(i), i % 2),
                                         s > 0 || i > 0 ? &previous : nullptr);
    }
    previous_ = previous;
    first_.reset();
  }
  // Whether `later`, started at segment w by start_at(), computed what this pass, which ended
  // just before w, would have: its first state is the one this pass's last state seeds, to
  // the bit. Each state depends on the one before only through its attitude and free fall
  // (flatness.h), so then every later state and value is the same too. start_at() makes it
  // so; the check keeps the report exact wherever the two sums could round apart (a compiler
  // that fuses multiply-adds in one and not the other): the caller then walks those
  // segments again on one thread.
  bool continues_into(const SampledPeaks& later, int w) const {
    const SegmentOutputs outputs(plan_, w);
    FlatOutputs sigma[2];
    outputs.at_pair(position_block(0), yaw_block(0), sigma);
    const FlatState first = map_(sigma[0], &previous_);
    const FlatState& guessed = *later.first_;
    return std::memcmp(first.rotation.data(), guessed.rotation.data(), 9 * sizeof(double)) == 0 &&
           first.free_fall == guessed.free_fall && first.yaw_singular == guessed.yaw_singular;
  }
  // Pass 1 of segments [begin, end) as `later` did it (continues_into() held): their bounds
  // and seeds, and its best values where they beat ours (strictly: a tie keeps the earlier).
  void take(const SampledPeaks& later, int begin, int end) {
    const size_t count = quantities_.size();
    std::copy(later.upper_.begin() + begin * count, later.upper_.begin() + end * count,
              upper_.begin() + begin * count);
    seeds_[begin] = previous_.rotation;  // what later guessed, to the bit
    seed_free_fall_[begin] = previous_.free_fall;
    std::copy(later.seeds_.begin() + begin + 1, later.seeds_.begin() + end, seeds_.begin() + begin + 1);
    std::copy(later.seed_free_fall_.begin() + begin + 1, later.seed_free_fall_.begin() + end,
              seed_free_fall_.begin() + begin + 1);
    const size_t size = intervals_ + 1;  // and the grids kept among them (few grid intervals)
    const size_t kept_from = begin * size, kept_to = std::min(end, kept_segments_) * size;
    for (size_t i = kept_from; i < kept_to; ++i) {
      kept_states_[i] = later.kept_states_[i];
      kept_values_[i] = later.kept_values_[i];
    }
    for (size_t q = 0; q < count; ++q)
      if (later.best_[q].value > best_[q].value) best_[q] = later.best_[q];
    previous_ = later.previous_;
  }

  // Pass 2: the peaks, in quantity order; refinement evaluations are added to `samples`.
  std::vector<Peak> peaks(int& samples) {
    const size_t count = quantities_.size();
    std::vector<Search> searches(count);
    for (size_t q = 0; q < count; ++q) {
      Search& search = searches[q];
      search.best = best_[q];
      const double scale = std::max(std::abs(search.best.value), 1e-12);
      search.tight = kDecidingTolerance * scale;
      if (tolerance_) search.loose = std::max(*tolerance_, kDecidingTolerance) * scale;
      if (quantities_[q].limit) {
        search.limit = (quantities_[q].minimum ? -1.0 : 1.0) * *quantities_[q].limit;
        if (tolerance_)
          search.near = 2.0 * std::max(*tolerance_, kDecidingTolerance) * std::abs(*search.limit);
      }
    }
    std::optional<SegmentOutputs> outputs;  // of the segment being refined
    Grid grid;
    Reductions reductions;
    for (int w = 0; w < segments_; ++w) {
      bool prepared = false;
      for (size_t q = 0; q < count; ++q) {
        Search& search = searches[q];
        const double upper = upper_[w * count + q];
        if (!search.open(upper) || search.evaluations >= kMaxRefinements) {
          search.unrefined = std::max(search.unrefined, upper);
          continue;
        }
        if (!prepared) {
          prepared = true;
          outputs.emplace(plan_, w);
          grid = w < kept_segments_ ? kept_grid(w) : build_grid(w, *outputs, nullptr);
          reductions = reduce(grid);
          midpoints_.resize(intervals_);
          for (auto& known : midpoints_) known.clear();
        }
        values_of(q, grid);
        refine(q, w, grid, *outputs, reductions.slack[q], search, samples);
      }
    }
    std::vector<Peak> out;
    for (size_t q = 0; q < count; ++q) out.push_back(peak_of(q, searches[q]));
    return out;
  }

 private:
  // Grids of this many states in all are kept from pass 1 (about 1.7 MB: 240 segments of the
  // default grid); beyond, pass 2 computes again the grids of the few segments it refines
  // (17 evaluations each), which costs less than keeping every grid of a long plan.
  static constexpr long kKeptStates = 4096;

  // One segment's grid: `size` states at local times i·h, and every quantity at each.
  struct Grid {
    double h = 0.0;
    const FlatState* states = nullptr;
    const SampledValues* values = nullptr;
    int size = 0;
  };
  struct Best {
    double value = -std::numeric_limits<double>::infinity(), local_time = 0.0;
    int segment = 0;
  };
  struct Search {
    Best best;
    double tight = 0.0;  // kDecidingTolerance, absolute
    // sampled_tolerance, absolute, and twice it of the limit: none without it.
    double loose = std::numeric_limits<double>::infinity(), near = 0.0;
    std::optional<double> limit;                                  // as a maximum
    double unrefined = -std::numeric_limits<double>::infinity();  // the largest bound left
    int evaluations = 0;
    // Whether an interval with this bound is refined (to kDecidingTolerance): it could pass
    // the limit that the best is within — the verdict is at stake. With a reporting tolerance
    // also when it could hold a value beyond that tolerance, or the best is within the limit
    // but closer to it than twice the tolerance (where the peak's value says how far the plan
    // is from its limit). Twice: a search refined only to `loose` ends with bound ≤ best +
    // loose, so outside that zone it is feasible with room to spare.
    bool open(double upper) const {
      if (upper <= best.value + tight) return false;
      if (limit && best.value <= *limit && *limit < upper) return true;  // the verdict at stake
      return upper > best.value + loose || (limit && best.value <= *limit && *limit < best.value + near);
    }
  };
  struct Interval {
    double upper;
    int left;  // the grid state that seeds the continuous choices
    double a, b, ga, gb;
    double slack;  // M̂₂ (b − a)²/8, in steps of the grid
    bool operator<(const Interval& other) const { return upper < other.upper; }
  };

  // Segment w's grid, into its kept storage (pass 1, while grids are kept) or the scratch
  // storage; `certified` (pass 1) takes every state's outputs as attained values.
  Grid build_grid(int w, const SegmentOutputs& outputs, CertifiedPeaks* certified) {
    const int size = intervals_ + 1;
    const bool kept = certified && w < kept_segments_;
    FlatState* states = kept ? &kept_states_[static_cast<size_t>(w) * size] : scratch_states_.data();
    SampledValues* values = kept ? &kept_values_[static_cast<size_t>(w) * size] : scratch_values_.data();
    FlatState seed;  // what the map takes from the state before the grid: its attitude, free fall
    seed.rotation = seeds_[w];
    seed.free_fall = seed_free_fall_[w];
    FlatOutputs pair[2];
    for (int i = 0; i < size; ++i) {
      if (i % 2 == 0) outputs.at_pair(position_block(i), yaw_block(i), pair);
      const FlatOutputs& sigma = pair[i % 2];
      if (certified) certified->sample(w, static_cast<double>(i) / intervals_, sigma);
      states[i] = map_(sigma, i > 0 ? &states[i - 1] : w > 0 ? &seed : nullptr);
      values[i] = sampled_values(states[i], map_.model().motor_gain);
    }
    return {outputs.duration() / intervals_, states, values, size};
  }
  Grid kept_grid(int w) const {
    const int size = intervals_ + 1;
    return {x_.duration(w) / intervals_, &kept_states_[static_cast<size_t>(w) * size],
            &kept_values_[static_cast<size_t>(w) * size], size};
  }

  // values_: quantity q on the grid.
  void values_of(size_t q, const Grid& grid) {
    values_.resize(grid.size);
    for (int i = 0; i < grid.size; ++i) values_[i] = grid.values[i][q];
  }
  // Every quantity on a grid: its largest value (every interval's max(g(a), g(b)) is one of
  // them), and the slack M̂₂/8 of one grid interval, M̂₂ being 4× the largest |second
  // difference| on the segment per unit step² (an interval of δ steps adds M̂₂ δ²/8). (2×,
  // estimates from the neighbouring differences only, or the parabola under |g''| ≤ M̂₂
  // instead of max(g(a), g(b)) + M̂₂ w²/8, missed the true peaks of dense scans: rotor speeds
  // turn sharply near their minima.) A segment's bound is largest + slack. The quantities are
  // reduced side by side, in loops without branches that the compiler vectorises; where the
  // largest value is, only a new best asks (first_at).
  struct Reductions {
    SampledValues largest, slack;
  };
  static Reductions reduce(const Grid& grid) {
    const SampledValues* v = grid.values;
    Reductions r{v[0], {}};
    SampledValues second{};
    for (int i = 1; i < grid.size; ++i)
      for (int q = 0; q < kSampledCount; ++q) r.largest[q] = std::max(r.largest[q], v[i][q]);
    for (int i = 1; i + 1 < grid.size; ++i)
      for (int q = 0; q < kSampledCount; ++q)
        second[q] = std::max(second[q], std::abs(v[i + 1][q] - 2.0 * v[i][q] + v[i - 1][q]));
    for (int q = 0; q < kSampledCount; ++q) r.slack[q] = 4.0 * second[q] / 8.0;
    return r;
  }
  // The first grid state where quantity q takes `value`.
  static int first_at(const Grid& grid, size_t q, double value) {
    int i = 0;
    while (grid.values[i][q] != value) ++i;
    return i;
  }

  // Best-first bisection of segment w's intervals (values_ on its grid) whose bound the
  // search opens, with the grid's slack M̂₂/8 (a quarter of it per halving).
  void refine(size_t q, int w, const Grid& grid, const SegmentOutputs& outputs, double slack, Search& search,
              int& samples) {
    std::vector<Interval>& open = open_;  // a max-heap on the bounds
    open.clear();
    auto push = [&open](const Interval& interval) {
      open.push_back(interval);
      std::push_heap(open.begin(), open.end());
    };
    const int n = grid.size - 1;
    for (int i = 0; i < n; ++i) {
      const double upper = std::max(values_[i], values_[i + 1]) + slack;
      if (search.open(upper))
        push({upper, i, i * grid.h, (i + 1) * grid.h, values_[i], values_[i + 1], slack});
      else
        search.unrefined = std::max(search.unrefined, upper);
    }
    while (!open.empty() && search.open(open.front().upper) && search.evaluations < kMaxRefinements) {
      std::pop_heap(open.begin(), open.end());
      const Interval interval = open.back();
      open.pop_back();
      ++search.evaluations;
      const double middle = 0.5 * (interval.a + interval.b);
      const double gm = midpoint(grid, outputs, interval.left, middle, samples)[q];
      if (gm > search.best.value) search.best = {gm, middle, w};
      const double half = interval.slack / 4.0;
      push({std::max(interval.ga, gm) + half, interval.left, interval.a, middle, interval.ga, gm, half});
      push({std::max(gm, interval.gb) + half, interval.left, middle, interval.b, gm, interval.gb, half});
    }
    if (!open.empty()) search.unrefined = std::max(search.unrefined, open.front().upper);
  }

  // Every quantity at local time `time` inside grid interval `left` of the segment being
  // refined: evaluated once, whichever quantity asks first (the copy is the caller's).
  SampledValues midpoint(const Grid& grid, const SegmentOutputs& outputs, int left, double time,
                         int& samples) {
    std::vector<std::pair<double, SampledValues>>& known = midpoints_[left];
    for (const auto& [at, values] : known)
      if (at == time) return values;
    known.emplace_back(time,
                       sampled_values(map_(outputs(time), &grid.states[left]), map_.model().motor_gain));
    ++samples;
    return known.back().second;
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
    const int w = search.best.segment;
    peak.time = std::min(x_.knots()[w] + search.best.local_time, x_.knots()[w + 1]);  // inside the plan
    peak.segment = search.best.segment;
    peak.certified = false;
    peak.limit = quantity.limit;
    return peak;
  }

  const VehiclePlan& plan_;
  const FlatnessMap map_;
  const PiecewisePolynomial& x_;
  const int segments_;
  const int intervals_;                    // of every segment's grid
  const int kept_segments_;                // the first segments, whose pass-1 grids are kept
  const std::optional<double> tolerance_;  // FeasibilityOptions::sampled_tolerance
  const std::vector<SampledQuantity> quantities_;
  std::vector<double> upper_;  // [segment · quantities + quantity] the segment's bound
  std::vector<Best> best_;     // per quantity, pass 1's best grid value
  // The state before each segment's grid, as far as the map's continuous choices use it (its
  // attitude and whether it was in free fall; flatness.h): a tenth of a FlatState's size.
  std::vector<Eigen::Matrix3d> seeds_;
  std::vector<char> seed_free_fall_;
  FlatState previous_;              // pass 1: the last state of the segment before
  std::optional<FlatState> first_;  // pass 1: the first state it computed (continues_into)
  // Pass 1's grids of the first kept_segments_ segments, one after another; and a grid
  // computed again.
  std::vector<FlatState> kept_states_;
  std::vector<SampledValues> kept_values_;
  std::vector<FlatState> scratch_states_;
  std::vector<SampledValues> scratch_values_;
  std::vector<double> values_;  // one quantity on one grid
  // The refinement's evaluations on one segment, by grid interval: they bisect the same
  // intervals for every quantity, so their midpoints coincide bit for bit.
  std::vector<std::vector<std::pair<double, SampledValues>>> midpoints_;
  std::vector<Interval> open_;  // refine()'s heap
  // The basis derivatives at the grid's times (grid_tables) of the positions' basis and ψ's.
  const std::shared_ptr<const std::vector<double>> position_tables_, yaw_tables_;
  // The blocks of grid state i (and its pair).
  const double* position_block(int i) const {
    return position_tables_->data() + static_cast<size_t>(i / 2) * x_.basis().coefficients() * kOrders * 2;
  }
  const double* yaw_block(int i) const {
    return yaw_tables_->data() +
           static_cast<size_t>(i / 2) * plan_.axis(Axis::kYaw).basis().coefficients() * kOrders * 2;
  }
};

// Pass 1 of segments [begin, end), in time order: each segment's scaled coefficients made
// once for both kinds of peaks.
void first_pass(const VehiclePlan& plan, int begin, int end, CertifiedPeaks& certified, SampledPeaks& sampled,
                FeasibilityReport& report) {
  for (int w = begin; w < end; ++w) {
    const SegmentOutputs outputs(plan, w);
    certified.add_segment(w, outputs);
    sampled.add_segment(w, outputs, report, certified);
  }
}

// Pass 1 of every segment; from kParallelSegments on, the second half on a second thread,
// which first chains the attitudes over the first half to seed its own (SampledPeaks::
// start_at, about a seventh of the first half's work), so that the two halves take about
// the same time. The result is the one thread's, to the bit (continues_into checks it, and
// the second half is walked again on this thread if not).
void first_pass(const VehiclePlan& plan, const VehicleModel& model, const FeasibilityOptions& options,
                CertifiedPeaks& certified, SampledPeaks& sampled, FeasibilityReport& report) {
  const int segments = plan.axis(Axis::kX).segment_count();
  if (!options.parallel || segments < kParallelSegments)
    return first_pass(plan, 0, segments, certified, sampled, report);
  const int half = segments / 2;
  CertifiedPeaks later_certified(plan, model, options.relative_tolerance);
  SampledPeaks later_sampled(plan, model, options);
  FeasibilityReport later_report;
  std::future<void> later = std::async(std::launch::async, [&] {
    later_sampled.start_at(half);
    first_pass(plan, half, segments, later_certified, later_sampled, later_report);
  });
  first_pass(plan, 0, half, certified, sampled, report);
  later.get();
  if (!sampled.continues_into(later_sampled, half))
    return first_pass(plan, half, segments, certified, sampled, report);
  certified.take(later_certified, half, segments);
  sampled.take(later_sampled, half, segments);
  report.samples += later_report.samples;
  report.free_fall_samples += later_report.free_fall_samples;
  report.yaw_singular_samples += later_report.yaw_singular_samples;
}

}  // namespace

FeasibilityReport analyze_feasibility(const VehiclePlan& plan, const VehicleModel& model,
                                      const FeasibilityOptions& options) {
  if (std::string why; !options.valid(&why)) throw std::invalid_argument("FeasibilityOptions: " + why);
  FeasibilityReport report;
  CertifiedPeaks certified(plan, model, options.relative_tolerance);
  SampledPeaks sampled(plan, model, options);
  first_pass(plan, model, options, certified, sampled, report);
  report.peaks = certified.peaks();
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

bool FeasibilityOptions::valid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (!(relative_tolerance > 0.0 && relative_tolerance < 1.0))
    return fail("relative_tolerance must be in (0, 1)");
  if (sampled_tolerance && !(*sampled_tolerance > 0.0 && *sampled_tolerance < 1.0))
    return fail("sampled_tolerance must be in (0, 1) when set");
  return true;
}

std::optional<double> minimum_time_scale(const VehiclePlan& plan, const VehicleModel& model,
                                         const FeasibilityOptions& options) {
  // Every scaled plan is sampled at the same relative times (the grid is per segment), so
  // slow scalings cost no more than fast ones, and α* is exactly as feasible as
  // analyze_feasibility(time_scaled(plan, α*), model, options) says.
  auto feasible = [&](double alpha) {
    return analyze_feasibility(time_scaled(plan, alpha), model, options).verdict == Verdict::kFeasible;
  };
  constexpr double kLargest = 64.0, kSmallest = 1.0 / 64.0;
  const double ratio = std::pow(2.0, 0.25);
  double upper = kLargest;
  if (!feasible(upper)) return std::nullopt;
  double lower = upper / ratio;
  while (feasible(lower)) {
    upper = lower;
    if (upper <= kSmallest * (1.0 + 1e-12)) break;
    lower = upper / ratio;
  }
  if (upper <= kSmallest * (1.0 + 1e-12)) return upper;
  while (upper - lower > 1e-8 * upper) {
    const double middle = 0.5 * (lower + upper);
    (feasible(middle) ? upper : lower) = middle;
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
