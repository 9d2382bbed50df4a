#pragma once
// The keyframe problem of thesis §6.2.1 (6.3), (7.1): per vehicle, keyframes at given
// times with positions, yaw and optional fixed derivatives; the planner minimises
// ∫‖dᵏʳr/dtᵏʳ‖² dt for position and ∫(d^{k_ψ}ψ/dt^{k_ψ})² dt for yaw.
//
// This is the in-memory model. Files (snapplan.problem/1) are read by problem_file.h,
// which also applies the file's defaults (ends at rest); a Problem built in code states
// every fixed value explicitly.
#include "snapplan/geometry/clearance.h"
#include "snapplan/geometry/convex_polytope.h"

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace snapplan::planner {

inline constexpr int kAxisCount = 4;  // x, y, z, yaw
enum class Axis { kX = 0, kY = 1, kZ = 2, kYaw = 3 };
const char* axis_name(int axis);  // "x", "y", "z", "yaw"
// The file names of a position's derivatives, order 0..4 ("position", "velocity",
// "acceleration", "jerk", "snap"), and of yaw's, order 0..2 ("yaw", "yaw_rate",
// "yaw_acceleration"): keyframes, bounds, safety thresholds and reports all use these.
const char* derivative_name(int order);
const char* yaw_derivative_name(int order);

// Highest derivative order a keyframe can fix (snap). Yaw uses orders 0..2 in files.
inline constexpr int kMaxFixedOrder = 4;
// Shortest segment the planner accepts (seconds).
inline constexpr double kMinSegmentDuration = 1e-6;
// Largest magnitude of a time (s) or fixed value (SI units) the planner accepts: beyond it
// the nondimensional scaling factors α^±k would leave the range of double precision.
inline constexpr double kMaxMagnitude = 1e9;
// Largest n_p accepted (the thesis uses 9–15, §7.2.2).
inline constexpr int kMaxCoefficients = 15;

struct Basis {
  int coefficients = 10;            // n_p, per segment and axis
  int minimize_derivative = 4;      // k_r for position (4 = snap)
  int yaw_minimize_derivative = 2;  // k_r for yaw (2, as in (6.3))

  int minimized_derivative(int axis) const {
    return axis == static_cast<int>(Axis::kYaw) ? yaw_minimize_derivative : minimize_derivative;
  }
};

// A derivative order of one axis at a keyframe: a value to meet, or nullopt (free).
using FixedValues = std::array<std::optional<double>, kMaxFixedOrder + 1>;

// A keyframe's attitude (attitude.h): roll φ and pitch θ (rad, the Z-X-Y Euler angles of
// thesis §2.1) and optionally the mass-normalised thrust ‖r̈ + g z_W‖ (m/s²).
struct Attitude {
  double roll = 0.0, pitch = 0.0;
  std::optional<double> thrust;
};

struct Keyframe {
  double time = 0.0;
  std::array<FixedValues, kAxisCount> fixed;  // fixed[axis][order]
  // With segment-time optimisation: this time is kept (pinned); the others are a guess.
  bool time_fixed = false;
  // "yaw": "hold": the yaw of the nearest earlier keyframe that fixes one — keep the heading
  // (yaw.h; fixed[yaw][0] stays empty here, the planner fills it).
  bool yaw_hold = false;
  // Roll and pitch to have here: the planner fixes the acceleration they imply (attitude.h);
  // fixed[x..z][2] stay empty.
  std::optional<Attitude> attitude;
};

// Which values of a keyframe its author gave (a number or an explicit null: free), as
// opposed to left out. given[axis][order].
using GivenValues = std::array<std::array<bool, kMaxFixedOrder + 1>, kAxisCount>;

// The defaults of the first and last keyframe (problem files and ProblemBuilder alike): a
// derivative of x, y or z of order 1..k_r−1, and yaw with its derivatives below k_ψ, that was
// not given is 0 — the vehicle starts and ends at rest with yaw 0.
void apply_end_defaults(Keyframe& keyframe, const GivenValues& given, const Basis& basis);

// How an inequality constraint holds. kContinuous (the default): at every instant of its
// segment — the constrained quantity is a polynomial, so it lies in the hull of its
// Bernstein control points on each sub-interval, and the QP bounds those control points
// (joint_position_qp.h); sub-intervals are split where that hull is loose at the optimum
// (keyframe_planner.cpp, refine_intervals). kSamples: the thesis's §6.2.1 method, at
// `samples` points strictly inside the segment, t = t_w + j/(samples+1)·T_w, j = 1..samples;
// between them the plan may exceed the constraint (the dense check reports by how much).
// Enum values travel in files: they only grow at the end.
enum class Guarantee { kContinuous, kSamples };
std::string_view to_string(Guarantee guarantee);  // "continuous", "samples"

inline constexpr int kDefaultSamples = 8;  // with Guarantee::kSamples
inline constexpr int kMaxSamples = 1000;

// Mellinger corridor (§6.2.1): ‖δ(t)‖∞ ≤ half_width, δ the perpendicular distance from the
// straight line between the segment's keyframes (whose positions must be fixed and distinct).
struct Corridor {
  int segment = 0;
  double half_width = 0.0;
  int samples = kDefaultSamples;
  Guarantee guarantee = Guarantee::kContinuous;
};

// Convex polytope {p : A p ≤ b} that the position stays in on one segment (as safe-flight-
// corridor generators produce).
struct PolytopeCorridor {
  int segment = 0;
  std::vector<std::array<double, 3>> normals;  // rows of A
  std::vector<double> offsets;                 // b
  int samples = kDefaultSamples;
  Guarantee guarantee = Guarantee::kContinuous;
};

// Box limits min ≤ dᵈr_a/dtᵈ ≤ max per axis on the listed segments (all when empty), for
// d = 1 (velocity), 2 (acceleration) or 3 (jerk).
struct DerivativeBound {
  int derivative = 1;
  std::array<std::optional<double>, 3> min, max;
  std::vector<int> segments;
  int samples = kDefaultSamples;
  Guarantee guarantee = Guarantee::kContinuous;
};

// Limits on the whole motion of a vehicle, kept by the QP on every segment (motion_limits.h
// turns each into families (P) of inequality_constraints.h): ‖ṙ‖ ≤ speed, ‖r̈‖ ≤ acceleration,
// ‖d³r/dt³‖ ≤ jerk (m/s, m/s², m/s³); with `thrust`, the mass-normalised thrust u = r̈ + g e_z
// of the flatness map (§2.3) within the vehicle model's rotor range: ‖u‖ ≤ 4 k_F ω_max²/m and
// u_z ≥ 4 k_F ω_min²/m (the thesis's §6.2.1 "constraints on inputs", through flatness); with
// `tilt`, u within max_tilt of vertical. Norms and the cone are approximated from inside by
// polyhedra (motion_limits.h states the error), so a plan that keeps them keeps the limits.
// The planes each limit becomes on every segment (motion_limits.h): a norm limit 162, the
// thrust range 163, the tilt cone 24. A vehicle may have at most kMaxLimitPlanes in all, a
// bound checked by validation before any row is built.
inline constexpr int kNormLimitPlanes = 162;
inline constexpr int kTiltLimitPlanes = 24;
inline constexpr long kMaxLimitPlanes = 200000;

struct MotionLimits {
  std::optional<double> speed, acceleration, jerk;
  bool thrust = false;
  bool tilt = false;
  int samples = kDefaultSamples;
  Guarantee guarantee = Guarantee::kContinuous;
  bool any() const { return speed || acceleration || jerk || thrust || tilt; }
  int planes_per_segment() const {
    return kNormLimitPlanes * ((speed ? 1 : 0) + (acceleration ? 1 : 0) + (jerk ? 1 : 0) + (thrust ? 1 : 0)) +
           (thrust ? 1 : 0) + (tilt ? kTiltLimitPlanes : 0);
  }
};

// A moving target to intercept (thesis §6.3.2–6.3.3; intercept.h): its state at `time` and how
// it moves after — in free flight under gravity (kBallistic, the thesis's parabolic model
// (6.7) without drag), or in a straight line (kConstantVelocity). Enum values travel in files.
enum class TargetMotion { kBallistic = 0, kConstantVelocity = 1 };
std::string_view to_string(TargetMotion motion);  // "ballistic", "constant_velocity"

struct InterceptTarget {
  std::array<double, 3> position{}, velocity{};  // m, m/s at `time`
  double time = 0.0;                             // s
  TargetMotion motion = TargetMotion::kBallistic;
};

// The vehicle's start keyframe is followed by one more, at the time T in [window_start,
// window_end] the planner chooses — the least position cost J(T) + time_penalty · T
// (intercept.h; without a penalty a later catch is almost always cheaper) — at the target's
// predicted position; with `match_velocity` at its velocity too (a catch), else with the
// velocity free (fly through). Acceleration and jerk are 0 there (level, not turning: the
// thesis's catch state), yaw is held. The vehicle's safety thresholds then apply as §6.3.3
// does: unsafe, re-planned with the final velocity free; still unsafe, status unsafe.
struct Intercept {
  InterceptTarget target;
  double window_start = 0.0, window_end = 0.0;  // s
  bool match_velocity = true;
  double time_penalty = 0.0;  // k_T ≥ 0, in the position cost's units per second
  int samples = 32;           // grid over the window before the golden-section refinement
};

// Vehicle parameters given inline (problem file "parameters"): each replaces the value of
// the model preset (vehicle_model.h, same names and units).
struct VehicleParameters {
  std::optional<double> mass, arm_length, thrust_coefficient, moment_coefficient, motor_gain, min_rotor_speed,
      max_rotor_speed, max_tilt, max_body_rate_xy, max_yaw_rate;
  std::optional<std::array<double, 9>> inertia;  // row-major 3 × 3, kg m²
  std::optional<std::array<double, 3>> collision_box;
};

// §6.3.3 safety thresholds on per-axis peaks |dᵈx_a/dtᵈ| (d = 1..4); a plan exceeding one is
// re-planned with the final velocity free, and reported unsafe if that exceeds one too.
struct SafetyThresholds {
  std::optional<double> velocity, acceleration, jerk, snap;  // m/s, m/s², m/s³, m/s⁴
  bool any() const { return velocity || acceleration || jerk || snap; }
  // By derivative order 1..4.
  const std::optional<double>& of_order(int derivative) const;
};

struct Vehicle {
  std::string id;
  std::string model = "hummingbird";
  // μ_q of §7.3.1 (7.7): the vehicle's cost counts μ_q times in a team's joint objective,
  // so a heavier weight gets the more direct path and the others yield. > 0.
  double weight = 1.0;
  VehicleParameters parameters;
  SafetyThresholds safety;
  std::vector<Keyframe> keyframes;
  std::vector<Corridor> corridors;
  std::vector<PolytopeCorridor> polytopes;
  std::vector<DerivativeBound> bounds;
  MotionLimits limits;
  std::optional<Intercept> intercept;
  // Only the first keyframe gave a time: the others are allocated from the limits
  // (time_allocation.h) and the plan is made as fast as the limits allow.
  bool allocate_times = false;

  bool has_inequalities() const {
    return !corridors.empty() || !polytopes.empty() || !bounds.empty() || limits.any();
  }
};

// Segment-time optimisation (§6.2.1, (6.6)) of every vehicle, each on its own: the keyframe
// times (except the first, pinned ones and, with a fixed total, the last) become a guess.
// Methods in segment_times.h. Enum values travel in files: they only grow at the end.
enum class SegmentTimeMethod { kFiniteDifference = 0, kGradient = 1, kLbfgs = 2, kNlopt = 3 };
const char* to_string(SegmentTimeMethod method);  // "finite_difference", "gradient", "lbfgs", "nlopt"

struct TimeOptimization {
  bool optimize = false;
  // The total time t_m: the keyframe times, scaled between the pinned ones to fit it, give
  // the initial guess. Absent: the span of the keyframe times.
  std::optional<double> total;
  // k_T ≥ 0. Positive: minimise cost + k_T Σ T_w with the total free (the last keyframe's
  // time moves unless pinned); `total` is then only the initial guess.
  double time_penalty = 0.0;
  SegmentTimeMethod method = SegmentTimeMethod::kLbfgs;
  // w_ψ ≥ 0: the objective is the position cost + w_ψ × the yaw cost (+ k_T Σ T_w), so that
  // moving time between segments does not buy a smoother path with a violent turn. 0: the
  // thesis's (6.6), position alone.
  double yaw_weight = 1.0;
  // The keyframe times after the first scaled about it by the smallest factor at which every
  // vehicle's plan keeps its MotionLimits (time_allocation.h): "as fast as the vehicle
  // allows". Implied for a vehicle whose times are allocated.
  bool fastest = false;
};

// A convex obstacle (thesis §7.2.3), optionally moving: at time t its shape is `shape`
// translated by velocity · t, or by the offset interpolated linearly in `path` (clamped to
// its ends) — a time-varying n_of(t_k), s_of(t_k).
struct Obstacle {
  std::string id;
  geometry::ConvexPolytope shape;
  std::array<double, 3> velocity{};                            // m/s
  std::vector<std::pair<double, std::array<double, 3>>> path;  // (t, offset m), times increasing

  std::array<double, 3> offset(double time) const;
  geometry::ConvexPolytope at(double time) const {
    return shape.translated(Eigen::Vector3d(offset(time).data()));
  }
  // Per face, the farthest the face inflated by a box and a margin (ConvexPolytope::inflated)
  // reaches over [t0, t1]: it translates linearly between path times, so at an end or at a
  // path time. The plane a path must keep beyond to stay clear for the whole interval.
  Eigen::VectorXd inflated_offsets(const Eigen::Vector3d& size, double margin, double t0, double t1) const;
};

// How obstacles are imposed (§7.2.4): the vehicle's position keeps out of every obstacle,
// inflated by the vehicle's collision box and `margin`, at `steps_per_segment` times inside
// each segment (t_w + k/(n_k+1) T_w) and at the keyframes; with `overlap`, consecutive steps
// stay within the box size of each other (7.6). Between consecutive steps, `refine_points`
// equally spaced times more. With `per_interval`, the disjunction is one per interval
// between consecutive steps: the face chosen (for a pair of vehicles, the side) holds at both
// steps and every refinement time between, so no corner is cut where the choice changes;
// without it, one face per step as the thesis's (7.5), and refinement times are imposed only
// where a candidate plan cuts a corner there (refine_points = 0: the thesis's method).
// `guarantee` kContinuous (the default; needs per_interval) replaces the points of each
// interval by the Bernstein control points of the position there: the face chosen holds for
// the whole path between the two steps, not at sampled times, so the path cannot enter an
// inflated obstacle anywhere, and neither the refinement times nor the overlap rows (7.6) are
// needed. kSamples: the steps and refinement times as above. collision_avoidance.h says how.
// Search limits of the branch and bound.
struct CollisionOptions {
  int steps_per_segment = 16;  // n_k
  bool overlap = true;
  int refine_points = 2;
  bool per_interval = true;
  Guarantee guarantee = Guarantee::kContinuous;
  double margin = 0.05;  // m
  // The clearance check (FCL) of the real shape: the vehicle's collision box, or the
  // tip-to-tip cylinder; samples close enough that the motion between them is at most
  // `check_resolution`.
  geometry::VehicleShape shape = geometry::VehicleShape::kBox;
  double check_resolution = 1e-3;  // m
  double time_limit_s = 10.0;
  long node_limit = 200000;
  double relative_gap = 1e-6;
};

// A per-pair override of the separation between two vehicles (thesis §7.3.2, (7.8)): at
// every enforced time, |x_a − x_b| ≥ horizontal, or |y_a − y_b| ≥ horizontal, or a is at
// least `a_below_b` below b, or b at least `b_below_a` below a (centre to centre, m). A
// distance left out keeps its default (team.h).
struct SeparationRule {
  std::vector<std::string> vehicles;  // the ids of a and b
  std::optional<double> horizontal, a_below_b, b_below_a;
};

// Team planning (thesis §7.3). With two or more vehicles and `joint`, every pair keeps its
// separation: the vehicles are planned on their own first and, if some pair comes closer
// than its rule at an enforced time, planned again together as one mixed-integer problem
// (collision_avoidance.h). Enforced times: the union of both vehicles' collision time steps
// while both fly, plus collision.refine_points equally spaced times between consecutive
// ones, added where a candidate plan breaks the rule there.
struct TeamOptions {
  bool joint = true;
  // The extra vertical distance kept below a vehicle of similar or larger size (the
  // downwash rule of §7.3.2), in rotor spans of the upper vehicle.
  double downwash = 1.0;
  std::vector<SeparationRule> separations;
  // The most (pair, enforced step) combinations a problem may have: each is a disjunction
  // of six half-spaces in the search.
  long max_pair_steps = 20000;
};

struct Problem {
  Basis basis;
  std::vector<Vehicle> vehicles;
  TimeOptimization time;
  std::vector<Obstacle> obstacles;
  CollisionOptions collision;
  TeamOptions team;
  // Given yaws moved to the nearest turn from the one before them (yaw.h); false: as given.
  bool yaw_wrap = true;
};

// One reason a problem cannot be planned, with the JSON path of the field at fault
// ("vehicles[0].keyframes[2].t"), in file vocabulary, so file and code users read the same.
struct ValidationError {
  std::string path;
  std::string reason;
};
std::string to_string(const ValidationError& error);

// The starting keyframe times that `time` asks for: with `total`, the keyframe times scaled,
// between pinned keyframes, to end at t_0 + total; otherwise the vehicle as it is.
Vehicle initial_timing(const Vehicle& vehicle, const TimeOptimization& time);

}  // namespace snapplan::planner
