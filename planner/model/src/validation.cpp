#include "snapplan/planner/model/validation.h"

#include "snapplan/geometry/clearance.h"
#include "snapplan/planner/model/target.h"
#include "snapplan/planner/model/team.h"
#include "snapplan/planner/model/vehicle_model.h"
#include "snapplan/solvers/build_config.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>

namespace snapplan::planner {

namespace {

std::string keyframe_path(size_t vehicle, size_t keyframe) {
  return "vehicles[" + std::to_string(vehicle) + "].keyframes[" + std::to_string(keyframe) + "]";
}

// True when a nonzero polynomial q of degree < k meets q⁽ʲ⁾(t_i) = 0 for every fixed
// (keyframe i, order j) of the axis. Such a q has zero cost and satisfies the homogeneous
// constraints, and continuity glues the segments into one polynomial, so the minimiser
// would not be unique (see MinSnapProblem). Time is mapped to u ∈ [−1, 1] for conditioning.
bool axis_is_underdetermined(const std::vector<Keyframe>& keyframes, int axis, int k) {
  // Fast path: values at k distinct times determine a polynomial of degree < k.
  int fixed_positions = 0;
  for (const Keyframe& keyframe : keyframes) fixed_positions += keyframe.fixed[axis][0].has_value() ? 1 : 0;
  if (fixed_positions >= k) return false;
  const double t0 = keyframes.front().time;
  const double half = 0.5 * (keyframes.back().time - t0);
  std::vector<Eigen::RowVectorXd> rows;
  for (const Keyframe& keyframe : keyframes) {
    const double u = (keyframe.time - t0) / half - 1.0;
    for (int order = 0; order <= kMaxFixedOrder && order < k; ++order) {
      if (!keyframe.fixed[axis][order]) continue;
      Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(k);
      for (int power = order; power < k; ++power) {
        double value = std::pow(u, power - order);
        for (int i = power - order + 1; i <= power; ++i) value *= i;
        row[power] = value;
      }
      rows.push_back(row / row.norm());
    }
  }
  if (static_cast<int>(rows.size()) < k) return true;
  Eigen::MatrixXd matrix(rows.size(), k);
  for (size_t r = 0; r < rows.size(); ++r) matrix.row(static_cast<Eigen::Index>(r)) = rows[r];
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(matrix);
  qr.setThreshold(1e-10);
  return qr.rank() < k;
}

int fixed_count(const FixedValues& values) {
  int count = 0;
  for (const auto& value : values) count += value.has_value() ? 1 : 0;
  return count;
}

void validate_inequalities(const Vehicle& vehicle, const std::string& path,
                           std::vector<ValidationError>& errors) {
  auto error = [&errors](std::string where, std::string reason) {
    errors.push_back({std::move(where), std::move(reason)});
  };
  const int segments = static_cast<int>(vehicle.keyframes.size()) - 1;
  auto check_segment = [&](const std::string& where, int segment) {
    if (segment < 0 || segment >= segments) {
      error(where, "unknown segment " + std::to_string(segment) + " (this vehicle has segments 0.." +
                       std::to_string(segments - 1) + ")");
      return false;
    }
    return true;
  };
  auto check_samples = [&](const std::string& where, int samples) {
    if (samples < 1 || samples > kMaxSamples)
      error(where, "must be from 1 to " + std::to_string(kMaxSamples) + ", got " + std::to_string(samples));
  };
  for (size_t c = 0; c < vehicle.corridors.size(); ++c) {
    const Corridor& corridor = vehicle.corridors[c];
    const std::string where = path + ".corridors[" + std::to_string(c) + "]";
    check_samples(where + ".samples", corridor.samples);
    if (!(corridor.half_width > 0.0) || corridor.half_width > kMaxMagnitude)
      error(where + ".half_width", "must be positive (and at most 1e9 m)");
    if (!check_segment(where + ".segment", corridor.segment)) continue;
    double distance = 0.0;
    bool fixed = true;
    for (int a = 0; a < 3; ++a) {
      const auto& start = vehicle.keyframes[corridor.segment].fixed[a][0];
      const auto& end = vehicle.keyframes[corridor.segment + 1].fixed[a][0];
      fixed = fixed && start && end;
      if (start && end) distance = std::max(distance, std::abs(*end - *start));
    }
    if (!fixed)
      error(where, "a corridor needs the positions of both its keyframes fixed in x, y and z");
    else if (distance < 1e-9)
      error(where, "a corridor needs distinct keyframe positions (it follows the line between them)");
  }
  for (size_t q = 0; q < vehicle.polytopes.size(); ++q) {
    const PolytopeCorridor& polytope = vehicle.polytopes[q];
    const std::string where = path + ".polytopes[" + std::to_string(q) + "]";
    check_samples(where + ".samples", polytope.samples);
    check_segment(where + ".segment", polytope.segment);
    if (polytope.normals.empty()) error(where + ".A", "needs at least one face");
    if (polytope.normals.size() != polytope.offsets.size())
      error(where + ".b", "needs one entry per row of A (" + std::to_string(polytope.normals.size()) + ")");
    for (size_t r = 0; r < polytope.normals.size(); ++r) {
      double norm = 0.0;
      bool finite = true;
      for (double value : polytope.normals[r]) {
        norm += value * value;
        finite = finite && std::abs(value) <= kMaxMagnitude;
      }
      if (!finite || !(norm > 0.0))
        error(where + ".A[" + std::to_string(r) + "]", "must be a finite, nonzero normal");
      if (r < polytope.offsets.size() && !(std::abs(polytope.offsets[r]) <= kMaxMagnitude))
        error(where + ".b[" + std::to_string(r) + "]", "must be finite (within ±1e9)");
    }
  }
  for (size_t i = 0; i < vehicle.bounds.size(); ++i) {
    const DerivativeBound& bound = vehicle.bounds[i];
    const std::string where = path + ".bounds[" + std::to_string(i) + "]";
    check_samples(where + ".samples", bound.samples);
    if (bound.derivative < 1 || bound.derivative > 3)
      error(where + ".derivative", "must be velocity, acceleration or jerk");
    bool any = false;
    for (int a = 0; a < 3; ++a) {
      for (const auto* limit : {&bound.min[a], &bound.max[a]})
        if (*limit && !(std::abs(**limit) <= kMaxMagnitude))
          error(where, std::string("limit of axis ") + axis_name(a) + " is not finite or exceeds ±1e9");
      any = any || bound.min[a] || bound.max[a];
      if (bound.min[a] && bound.max[a] && *bound.min[a] > *bound.max[a])
        error(where + ".min[" + std::to_string(a) + "]", "exceeds max[" + std::to_string(a) + "]");
    }
    if (!any) error(where, "gives no limit: set min or max for at least one axis");
    for (size_t j = 0; j < bound.segments.size(); ++j)
      check_segment(where + ".segments[" + std::to_string(j) + "]", bound.segments[j]);
  }
}

// With Guarantee::kContinuous a constraint holds on its whole segment, its ends included:
// a keyframe that fixes a position outside a polytope, or a derivative outside a bound, makes
// the problem infeasible. Said here with the keyframe (the samples lie strictly inside the
// segment, so guarantee "samples" never sees the ends). Run on constraints that passed the
// checks above.
void validate_continuous_ends(const Vehicle& vehicle, const std::string& path,
                              std::vector<ValidationError>& errors) {
  const int segments = static_cast<int>(vehicle.keyframes.size()) - 1;
  auto fixed_vector = [&](int keyframe, int order) -> std::optional<std::array<double, 3>> {
    std::array<double, 3> value{};
    for (int a = 0; a < 3; ++a) {
      const auto& fixed = vehicle.keyframes[keyframe].fixed[a][order];
      if (!fixed) return std::nullopt;
      value[a] = *fixed;
    }
    return value;
  };
  for (size_t q = 0; q < vehicle.polytopes.size(); ++q) {
    const PolytopeCorridor& polytope = vehicle.polytopes[q];
    if (polytope.guarantee != Guarantee::kContinuous || polytope.segment < 0 ||
        polytope.segment >= segments || polytope.normals.size() != polytope.offsets.size())
      continue;
    for (int k : {polytope.segment, polytope.segment + 1}) {
      const auto p = fixed_vector(k, 0);
      if (!p) continue;
      for (size_t r = 0; r < polytope.normals.size(); ++r) {
        const auto& n = polytope.normals[r];
        const double excess = n[0] * (*p)[0] + n[1] * (*p)[1] + n[2] * (*p)[2] - polytope.offsets[r];
        if (excess > 1e-9 * (1.0 + std::abs(polytope.offsets[r]))) {
          errors.push_back(
              {path + ".polytopes[" + std::to_string(q) + "]",
               "keyframe " + std::to_string(k) + " lies outside face " + std::to_string(r) + " by " +
                   std::to_string(excess) +
                   "; with guarantee \"continuous\" the position stays inside at every instant of "
                   "the segment, its keyframes included"});
          break;
        }
      }
    }
  }
  for (size_t i = 0; i < vehicle.bounds.size(); ++i) {
    const DerivativeBound& bound = vehicle.bounds[i];
    if (bound.guarantee != Guarantee::kContinuous || bound.derivative < 1 || bound.derivative > 3) continue;
    std::set<int> keyframes;
    for (int w = 0; w < segments; ++w)
      if (bound.segments.empty() || std::count(bound.segments.begin(), bound.segments.end(), w) > 0)
        keyframes.insert(w), keyframes.insert(w + 1);
    for (int k : keyframes)
      for (int a = 0; a < 3; ++a) {
        const auto& fixed = vehicle.keyframes[k].fixed[a][bound.derivative];
        if (!fixed) continue;
        const bool above = bound.max[a] && *fixed > *bound.max[a],
                   below = bound.min[a] && *fixed < *bound.min[a];
        if (above || below)
          errors.push_back({path + ".bounds[" + std::to_string(i) + "]",
                            "keyframe " + std::to_string(k) + " fixes " + derivative_name(bound.derivative) +
                                " " + axis_name(a) + " = " + std::to_string(*fixed) +
                                ", outside the bound; with " +
                                "guarantee \"continuous\" the bound holds at the keyframes too"});
      }
  }
}

void validate_obstacles(const Problem& problem, std::vector<ValidationError>& errors) {
  std::set<std::string> ids;
  for (size_t o = 0; o < problem.obstacles.size(); ++o) {
    const Obstacle& obstacle = problem.obstacles[o];
    const std::string path = "obstacles[" + std::to_string(o) + "]";
    if (obstacle.id.empty() || obstacle.id.size() > kMaxIdLength)
      errors.push_back({path + ".id", "must be a string of 1 to " + std::to_string(kMaxIdLength) +
                                          " characters, got " + std::to_string(obstacle.id.size())});
    else if (!ids.insert(obstacle.id).second)
      errors.push_back({path + ".id", "\"" + obstacle.id + "\" is used twice"});
    if (obstacle.shape.faces() == 0 || !obstacle.shape.normals.allFinite() ||
        !obstacle.shape.offsets.allFinite())
      errors.push_back({path, "needs a shape with finite faces (box, polytope or vertices)"});
    else if (obstacle.shape.faces() > kMaxObstacleFaces)
      errors.push_back({path, "has " + std::to_string(obstacle.shape.faces()) + " faces; at most " +
                                  std::to_string(kMaxObstacleFaces) +
                                  " are taken (finding its vertices costs about the cube of the faces)"});
    else if (geometry::polytope_vertices(obstacle.shape).empty())
      errors.push_back(
          {path, "must be a bounded polytope with volume (the clearance check needs its vertices)"});
    for (double v : obstacle.velocity)
      if (!std::isfinite(v) || std::abs(v) > kMaxMagnitude)
        errors.push_back({path + ".velocity", "must be finite"});
    if (!obstacle.path.empty() && obstacle.velocity != std::array<double, 3>{})
      errors.push_back({path + ".path", "give a velocity or a path, not both"});
    for (size_t i = 0; i < obstacle.path.size(); ++i) {
      const auto& [time, offset] = obstacle.path[i];
      const std::string where = path + ".path[" + std::to_string(i) + "]";
      if (!std::isfinite(time) || (i > 0 && !(time > obstacle.path[i - 1].first)))
        errors.push_back({where + ".t", "times must be finite and strictly increasing"});
      for (double value : offset)
        if (!std::isfinite(value)) errors.push_back({where + ".offset", "must be finite"});
    }
  }
  const CollisionOptions& c = problem.collision;
  if (c.steps_per_segment < 1 || c.steps_per_segment > 200)
    errors.push_back({"collision.steps_per_segment", "must be an integer from 1 to 200"});
  if (!(c.margin >= 0.0) || !std::isfinite(c.margin))
    errors.push_back({"collision.margin", "must be a finite number >= 0"});
  if (!(c.time_limit_s > 0.0)) errors.push_back({"collision.time_limit_s", "must be positive"});
  if (c.node_limit < 1) errors.push_back({"collision.node_limit", "must be at least 1"});
  if (!(c.check_resolution > 0.0) || !std::isfinite(c.check_resolution))
    errors.push_back({"collision.check_resolution", "must be a positive number (m)"});
  if (!(c.relative_gap >= 0.0) || !std::isfinite(c.relative_gap))
    errors.push_back({"collision.relative_gap", "must be a finite number >= 0"});
  if (!problem.obstacles.empty() && problem.time.optimize)
    errors.push_back({"time.optimize", "segment-time optimisation with obstacles is not supported yet"});
  // A face per step cannot hold the path between steps: the continuous form is per interval.
  if (c.guarantee == Guarantee::kContinuous && !c.per_interval)
    errors.push_back({"collision.guarantee",
                      "\"continuous\" holds one face per interval between steps, so it needs "
                      "collision.per_interval true (or say \"samples\" for the thesis's face per step)"});
}

// A keyframe whose whole position is fixed inside an inflated obstacle can never be met.
void validate_against_obstacles(const Problem& problem, size_t v, const std::string& path,
                                std::vector<ValidationError>& errors) {
  const Vehicle& vehicle = problem.vehicles[v];
  if (!is_known_vehicle_model(vehicle.model)) return;
  const VehicleModel model = vehicle_model(vehicle);
  const Eigen::Vector3d size(model.collision_box.data());
  for (size_t k = 0; k < vehicle.keyframes.size(); ++k) {
    const Keyframe& keyframe = vehicle.keyframes[k];
    if (!keyframe.fixed[0][0] || !keyframe.fixed[1][0] || !keyframe.fixed[2][0]) continue;
    const Eigen::Vector3d p(*keyframe.fixed[0][0], *keyframe.fixed[1][0], *keyframe.fixed[2][0]);
    for (const Obstacle& obstacle : problem.obstacles)
      if (obstacle.at(keyframe.time).inflated(size, problem.collision.margin).contains(p, -1e-9)) {
        std::ostringstream reason;
        reason << "at t = " << keyframe.time << " s the position is inside obstacle \"" << obstacle.id
               << "\" inflated by the vehicle's collision box and collision.margin: no plan can meet it";
        errors.push_back({path + ".keyframes[" + std::to_string(k) + "].position", reason.str()});
      }
  }
}

}  // namespace

namespace {

using Errors = std::vector<ValidationError>;

void add(Errors& errors, std::string path, std::string reason) {
  errors.push_back({std::move(path), std::move(reason)});
}

// The orders k_r and the coefficient count n_p; false when the basis cannot be built.
bool validate_basis(const Basis& basis, Errors& errors) {
  bool basis_ok = true;
  if (basis.minimize_derivative < 2 || basis.minimize_derivative > kMaxFixedOrder + 1) {
    add(errors, "basis.minimize_derivative",
        "must be an integer from 2 to 5 (4 = snap; rest at the ends fixes orders 1..k_r-1, at most snap), "
        "got " +
            std::to_string(basis.minimize_derivative));
    basis_ok = false;
  }
  if (basis.yaw_minimize_derivative < 1 || basis.yaw_minimize_derivative > 3) {
    add(errors, "basis.yaw_minimize_derivative",
        "must be an integer from 1 to 3 (2 = yaw acceleration; files fix yaw up to its second derivative), "
        "got " +
            std::to_string(basis.yaw_minimize_derivative));
    basis_ok = false;
  }
  if (basis_ok) {
    const int k = std::max(basis.minimize_derivative, basis.yaw_minimize_derivative);
    if (basis.coefficients < 2 * k || basis.coefficients > kMaxCoefficients) {
      add(errors, "basis.coefficients",
          "must be from " + std::to_string(2 * k) +
              " (2·k_r, the fewest that meet rest-to-rest conditions on one segment) to " +
              std::to_string(kMaxCoefficients) + ", got " + std::to_string(basis.coefficients));
      basis_ok = false;
    }
  }
  return basis_ok;
}

void validate_time(const TimeOptimization& time, Errors& errors) {
  if (time.total && !(*time.total > 0.0 && *time.total <= kMaxMagnitude))
    add(errors, "time.total", "must be a positive number of seconds up to 1e9");
  if (!(time.time_penalty >= 0.0 && time.time_penalty <= kMaxMagnitude))
    add(errors, "time.time_penalty", "must be a non-negative number up to 1e9");
  if (!time.optimize && time.total) add(errors, "time.total", "has effect only with \"optimize\": true");
  if (!time.optimize && time.time_penalty > 0.0)
    add(errors, "time.time_penalty", "has effect only with \"optimize\": true");
  if (!(time.yaw_weight >= 0.0 && time.yaw_weight <= kMaxMagnitude))
    add(errors, "time.yaw_weight", "must be a non-negative number up to 1e9");
  if (time.fastest && time.total) add(errors, "time.total", "time.fastest chooses the total: leave one out");
  if (time.fastest && time.time_penalty > 0.0)
    add(errors, "time.time_penalty", "time.fastest chooses the total: leave one out");
  if (time.method == SegmentTimeMethod::kNlopt && !solvers::kHaveNlopt)
    add(errors, "time.method", "\"nlopt\" is not in this build (SNAPPLAN_WITH_NLOPT=OFF): use \"lbfgs\"");
}

// Id, model (a preset, with its inline parameters) and safety thresholds.
void validate_identity(const Vehicle& vehicle, const std::string& path, std::set<std::string>& ids,
                       Errors& errors) {
  if (vehicle.id.empty() || vehicle.id.size() > kMaxIdLength)
    add(errors, path + ".id",
        "must be a string of 1 to " + std::to_string(kMaxIdLength) + " characters, got " +
            std::to_string(vehicle.id.size()));
  else if (!ids.insert(vehicle.id).second)
    add(errors, path + ".id", "duplicate vehicle id \"" + vehicle.id + "\"");
  if (!is_known_vehicle_model(vehicle.model)) {
    std::string known;
    for (auto name : vehicle_model_names()) known += (known.empty() ? "" : ", ") + std::string(name);
    add(errors, path + ".model", "unknown vehicle model \"" + vehicle.model + "\" (known: " + known + ")");
  } else {
    for (auto& e : vehicle_model(vehicle).validate(path + ".parameters")) errors.push_back(std::move(e));
  }
  for (int d = 1; d <= 4; ++d)
    if (const auto& threshold = vehicle.safety.of_order(d); threshold && !(*threshold > 0.0))
      add(errors, path + ".safety." + derivative_name(d), "a safety threshold must be positive");
}

// Keyframe times finite and increasing by at least the minimum duration, fixed values
// finite; false when the times are unusable.
bool validate_keyframes(size_t v, const std::vector<Keyframe>& keyframes, Errors& errors) {
  bool times_ok = true;
  bool yaw_before = false;  // an earlier keyframe fixes a yaw ("hold" keeps it)
  for (size_t i = 0; i < keyframes.size(); ++i) {
    const Keyframe& keyframe = keyframes[i];
    const std::string kpath = keyframe_path(v, i);
    if (keyframe.yaw_hold && !yaw_before)
      add(errors, kpath + ".yaw",
          "\"hold\" keeps the yaw of an earlier keyframe, and none before this one fixes a yaw");
    yaw_before =
        yaw_before || keyframe.yaw_hold || keyframe.fixed[static_cast<int>(Axis::kYaw)][0].has_value();
    if (!std::isfinite(keyframe.time) || std::abs(keyframe.time) > kMaxMagnitude) {
      add(errors, kpath + ".t", "must be a finite number within ±1e9 s");
      times_ok = false;
    } else if (i > 0 && std::isfinite(keyframes[i - 1].time)) {
      const double gap = keyframe.time - keyframes[i - 1].time;
      if (gap <= 0.0) {
        std::ostringstream reason;
        reason << "times must increase strictly: " << keyframe.time << " follows " << keyframes[i - 1].time;
        add(errors, kpath + ".t", reason.str());
        times_ok = false;
      } else if (gap < kMinSegmentDuration || !std::isfinite(gap)) {
        std::ostringstream reason;
        reason.precision(12);  // a gap just below the minimum must not print as the minimum
        reason << "segment " << i - 1 << " lasts " << gap << " s, less than the minimum "
               << kMinSegmentDuration << " s";
        add(errors, kpath + ".t", reason.str());
        times_ok = false;
      }
    }
    for (int axis = 0; axis < kAxisCount; ++axis)
      for (int order = 0; order <= kMaxFixedOrder; ++order) {
        const auto& value = keyframe.fixed[axis][order];
        if (value && !(std::abs(*value) <= kMaxMagnitude))
          add(errors, kpath,
              std::string("fixed value of axis ") + axis_name(axis) + ", derivative " +
                  std::to_string(order) + " is not finite or exceeds ±1e9");
      }
  }
  return times_ok;
}

// With a total time: pinned keyframes inside the new span, and no segment scaled below the
// minimum duration; false otherwise.
bool validate_total_time(size_t v, const Vehicle& vehicle, const TimeOptimization& time, Errors& errors) {
  const auto& keyframes = vehicle.keyframes;
  // Pinned keyframes keep their times: they must fall inside the new span.
  const double end = keyframes.front().time + *time.total;
  bool ok = true;
  for (size_t i = 1; i < keyframes.size(); ++i) {
    if (!keyframes[i].time_fixed) continue;
    const bool last = i + 1 == keyframes.size();
    if (last ? std::abs(keyframes[i].time - end) > 1e-12 * std::max(1.0, std::abs(end))
             : keyframes[i].time >= end) {
      std::ostringstream reason;
      reason << "the pinned time " << keyframes[i].time << " s " << (last ? "differs from" : "is not before")
             << " the end t_0 + time.total = " << end << " s";
      add(errors, keyframe_path(v, i) + ".t_fixed", reason.str());
      ok = false;
    }
  }
  if (!ok) return false;
  const Vehicle scaled = initial_timing(vehicle, time);
  for (size_t i = 1; i < keyframes.size(); ++i)
    if (const double gap = scaled.keyframes[i].time - scaled.keyframes[i - 1].time;
        !(gap >= kMinSegmentDuration)) {
      std::ostringstream reason;
      reason.precision(12);
      reason << "scaled to time.total, segment " << i - 1 << " would last " << gap
             << " s, less than the minimum " << kMinSegmentDuration << " s";
      add(errors, "time.total", reason.str());
      return false;
    }
  return true;
}

// A unique optimum: no segment has more fixed values at its ends than coefficients, and no
// axis admits a zero-cost polynomial through its fixed values (see axis_is_underdetermined).
void validate_uniqueness(size_t v, const std::vector<Keyframe>& keyframes, const Basis& basis,
                         Errors& errors) {
  // Fixed values at both ends of a segment constrain its n_p coefficients alone.
  for (size_t i = 0; i + 1 < keyframes.size(); ++i)
    for (int axis = 0; axis < kAxisCount; ++axis) {
      const int count = fixed_count(keyframes[i].fixed[axis]) + fixed_count(keyframes[i + 1].fixed[axis]);
      if (count > basis.coefficients)
        add(errors, keyframe_path(v, i + 1),
            "segment " + std::to_string(i) + " (keyframes " + std::to_string(i) + " to " +
                std::to_string(i + 1) + ") has " + std::to_string(count) + " fixed values of axis " +
                axis_name(axis) + " at its ends, more than its " + std::to_string(basis.coefficients) +
                " coefficients: basis.coefficients must be at least " + std::to_string(count));
    }
}

void validate_determinacy(const std::string& path, const std::vector<Keyframe>& keyframes, const Basis& basis,
                          Errors& errors) {
  for (int axis = 0; axis < kAxisCount; ++axis) {
    const int k = basis.minimized_derivative(axis);
    if (axis_is_underdetermined(keyframes, axis, k))
      add(errors, path + ".keyframes",
          std::string("axis ") + axis_name(axis) +
              " is underdetermined: its fixed values admit a nonzero polynomial of degree < " +
              std::to_string(k) +
              " with zero cost, so the optimum is not unique; fix the value at more keyframes or "
              "derivatives at the ends");
  }
}

// The team's options and separation rules (§7.3): known vehicles, each pair once, distances
// non-negative; the work bounded before it starts.
void validate_team_options(const Problem& problem, Errors& errors) {
  const TeamOptions& team = problem.team;
  if (!(team.downwash >= 0.0 && team.downwash <= 100.0))
    add(errors, "team.downwash", "must be from 0 to 100 rotor spans");
  if (problem.collision.refine_points < 0 || problem.collision.refine_points > 64)
    add(errors, "collision.refine_points", "must be an integer from 0 to 64");
  if (team.max_pair_steps < 1) add(errors, "team.max_pair_steps", "must be at least 1");
  std::set<std::string> ids;
  for (const Vehicle& vehicle : problem.vehicles) ids.insert(vehicle.id);
  std::set<std::pair<std::string, std::string>> pairs;
  for (size_t r = 0; r < team.separations.size(); ++r) {
    const SeparationRule& rule = team.separations[r];
    const std::string path = "team.separations[" + std::to_string(r) + "]";
    if (rule.vehicles.size() != 2 || rule.vehicles[0] == rule.vehicles[1]) {
      add(errors, path + ".vehicles", "must name two different vehicles");
      continue;
    }
    for (size_t i = 0; i < 2; ++i)
      if (!ids.count(rule.vehicles[i]))
        add(errors, path + ".vehicles[" + std::to_string(i) + "]",
            "unknown vehicle \"" + rule.vehicles[i] + "\"");
    if (!pairs.insert(std::minmax(rule.vehicles[0], rule.vehicles[1])).second)
      add(errors, path + ".vehicles", "a second rule for the same pair");
    const std::pair<const char*, const std::optional<double>*> distances[] = {
        {"horizontal", &rule.horizontal}, {"a_below_b", &rule.a_below_b}, {"b_below_a", &rule.b_below_a}};
    for (const auto& [name, value] : distances)
      if (*value && !(**value >= 0.0 && **value <= kMaxMagnitude))
        add(errors, path + "." + name, "must be a distance from 0 to 1e9 m");
  }
}

// The position of a keyframe when all of x, y and z are fixed.
std::optional<Eigen::Vector3d> fixed_position(const Keyframe& keyframe) {
  if (!keyframe.fixed[0][0] || !keyframe.fixed[1][0] || !keyframe.fixed[2][0]) return std::nullopt;
  return Eigen::Vector3d(*keyframe.fixed[0][0], *keyframe.fixed[1][0], *keyframe.fixed[2][0]);
}

// Pairs whose keyframes already break their rule at a common fixed time, and the number of
// (pair, step) disjunctions against team.max_pair_steps. Needs valid vehicles.
void validate_team_pairs(const Problem& problem, Errors& errors) {
  const auto& vehicles = problem.vehicles;
  long pair_steps = 0;
  auto steps = [&](const Vehicle& v) {
    return static_cast<long>(v.keyframes.size() - 1) * (problem.collision.steps_per_segment + 1) + 1;
  };
  for (size_t a = 0; a < vehicles.size(); ++a)
    for (size_t b = a + 1; b < vehicles.size(); ++b) {
      pair_steps += steps(vehicles[a]) + steps(vehicles[b]);
      const Separation rule = separation(problem, a, b);
      const auto& later = vehicles[b].keyframes;
      for (size_t k = 0; k < vehicles[a].keyframes.size(); ++k) {
        const Keyframe& keyframe = vehicles[a].keyframes[k];
        const auto same_time = std::lower_bound(
            later.begin(), later.end(), keyframe.time - 1e-9 * std::max(1.0, std::abs(keyframe.time)),
            [](const Keyframe& other, double t) { return other.time < t; });
        if (same_time == later.end() ||
            std::abs(same_time->time - keyframe.time) > 1e-9 * std::max(1.0, std::abs(keyframe.time)))
          continue;
        const auto p = fixed_position(keyframe), q = fixed_position(*same_time);
        if (!p || !q || separation_slack(rule, *p - *q) >= 0.0) continue;
        std::ostringstream reason;
        reason << "at t = " << keyframe.time << " s vehicles \"" << vehicles[a].id << "\" and \""
               << vehicles[b].id << "\" are closer than their separation rule allows (side by side "
               << rule.horizontal << " m, \"" << vehicles[a].id << "\" below \"" << vehicles[b].id << "\" "
               << rule.a_below_b << " m, the reverse " << rule.b_below_a
               << " m): no team plan can meet it (team.separations can change the rule)";
        add(errors, keyframe_path(a, k) + ".position", reason.str());
      }
    }
  if (pair_steps > problem.team.max_pair_steps)
    add(errors, "team.max_pair_steps",
        "the team has " + std::to_string(pair_steps) + " (vehicle pair, time step) combinations, more than " +
            std::to_string(problem.team.max_pair_steps) +
            ": fewer vehicles, segments or collision.steps_per_segment, or raise the limit");
}

// MotionLimits: positive finite limits; fixed keyframe derivatives within them (with
// guarantee "continuous" they hold at the keyframes too); what allocation and the fastest
// search need.
void validate_limits(const Problem& problem, size_t v, const std::string& path, Errors& errors) {
  const Vehicle& vehicle = problem.vehicles[v];
  const MotionLimits& limits = vehicle.limits;
  const std::pair<int, const std::optional<double>*> norms[] = {
      {1, &limits.speed}, {2, &limits.acceleration}, {3, &limits.jerk}};
  const char* names[] = {"", "speed", "acceleration", "jerk"};
  for (const auto& [order, limit] : norms) {
    if (!*limit) continue;
    if (!(**limit > 0.0 && **limit <= kMaxMagnitude)) {
      add(errors, path + ".limits." + names[order], "must be a positive number up to 1e9");
      continue;
    }
    for (size_t k = 0; k < vehicle.keyframes.size() && limits.guarantee == Guarantee::kContinuous; ++k) {
      Eigen::Vector3d value;
      bool fixed = true;
      for (int a = 0; a < 3; ++a) {
        fixed = fixed && vehicle.keyframes[k].fixed[a][order];
        if (fixed) value[a] = *vehicle.keyframes[k].fixed[a][order];
      }
      if (fixed && value.norm() > **limit)
        add(errors, keyframe_path(v, k) + "." + derivative_name(order),
            "its norm " + std::to_string(value.norm()) + " exceeds limits." + names[order] + " = " +
                std::to_string(**limit) + ", which holds at the keyframes too");
    }
  }
  if (limits.samples < 1 || limits.samples > kMaxSamples)
    add(errors, path + ".limits.samples", "must be from 1 to " + std::to_string(kMaxSamples));
  if (const long planes =
          static_cast<long>(limits.planes_per_segment()) * static_cast<long>(vehicle.keyframes.size() - 1);
      planes > kMaxLimitPlanes)
    add(errors, path + ".limits",
        "would be " + std::to_string(planes) + " planes (" + std::to_string(limits.planes_per_segment()) +
            " per segment), more than " + std::to_string(kMaxLimitPlanes) +
            ": fewer segments or limits (each norm limit is 162 planes per segment)");
  if (vehicle.allocate_times) {
    if (!limits.speed)
      add(errors, path + ".limits.speed",
          "is needed to allocate the keyframe times (no keyframe after the first gives a t)");
    for (size_t k = 0; k < vehicle.keyframes.size(); ++k)
      if (!fixed_position(vehicle.keyframes[k]))
        add(errors, keyframe_path(v, k) + ".position",
            "needs x, y and z to allocate the keyframe times from the distances (or give every t)");
  }
  if (!(vehicle.allocate_times || problem.time.fastest)) return;
  if (!limits.any())
    add(errors, path + ".limits", "time.fastest needs a limit to make the plan as fast as (speed, ...)");
  for (size_t k = 1; k < vehicle.keyframes.size(); ++k)
    if (vehicle.keyframes[k].time_fixed)
      add(errors, keyframe_path(v, k) + ".t_fixed",
          "the fastest plan scales every time after the first: no later one can be pinned");
}

// Keyframe attitudes (attitude.h): angles inside ±90° (z_B keeps upward, so the default thrust
// exists), a positive thrust, a yaw to turn them by, no acceleration of its own.
void validate_attitudes(size_t v, const Vehicle& vehicle, Errors& errors) {
  constexpr int kYaw = static_cast<int>(Axis::kYaw);
  for (size_t k = 0; k < vehicle.keyframes.size(); ++k) {
    const Keyframe& keyframe = vehicle.keyframes[k];
    if (!keyframe.attitude) continue;
    const std::string path = keyframe_path(v, k) + ".attitude";
    const Attitude& attitude = *keyframe.attitude;
    for (const auto& [name, angle] : {std::pair{"roll", attitude.roll}, std::pair{"pitch", attitude.pitch}})
      if (!(std::abs(angle) < std::numbers::pi / 2))
        add(errors, path + "." + name, "must be an angle in (−π/2, π/2) rad");
    if (attitude.thrust && !(*attitude.thrust > 0.0 && *attitude.thrust <= kMaxMagnitude))
      add(errors, path + ".thrust", "must be a positive mass-normalised thrust (m/s²) up to 1e9");
    if (!keyframe.fixed[kYaw][0] && !keyframe.yaw_hold)
      add(errors, path,
          "needs this keyframe's yaw (a number or \"hold\"): roll and pitch are turned by the heading");
    for (int a = 0; a < 3; ++a)
      if (keyframe.fixed[a][2]) {
        add(errors, path, "fixes the acceleration: leave out \"acceleration\"");
        break;
      }
  }
}

// An intercept (problem.h, Intercept): the start keyframe alone, a finite target, a window
// after the start, no other way of choosing times.
void validate_intercept(const Problem& problem, size_t v, Errors& errors) {
  const Vehicle& vehicle = problem.vehicles[v];
  const Intercept& intercept = *vehicle.intercept;
  const std::string path = "vehicles[" + std::to_string(v) + "].intercept";
  if (vehicle.keyframes.size() != 1) {
    add(errors, "vehicles[" + std::to_string(v) + "].keyframes",
        "with an intercept, give only the start keyframe (the planner adds the intercept), got " +
            std::to_string(vehicle.keyframes.size()));
    return;
  }
  for (int a = 0; a < 3; ++a)
    if (!vehicle.keyframes.front().fixed[a][0]) {
      add(errors, keyframe_path(v, 0) + ".position",
          "an intercept starts from a position fixed on x, y and z");
      break;
    }
  for (int a = 0; a < 3; ++a)
    if (!(std::abs(intercept.target.position[a]) <= kMaxMagnitude) ||
        !(std::abs(intercept.target.velocity[a]) <= kMaxMagnitude)) {
      add(errors, path + ".target", "position and velocity must be finite, within ±1e9");
      break;
    }
  if (!(std::abs(intercept.target.time) <= kMaxMagnitude)) add(errors, path + ".target.t", "must be finite");
  const double start = vehicle.keyframes.front().time;
  if (!(intercept.window_start >= start + kMinSegmentDuration && intercept.window_start <= kMaxMagnitude))
    add(errors, path + ".window[0]",
        "must be at least 1e-6 s after the start keyframe's t (" + std::to_string(start) + ")");
  if (!(intercept.window_end >= intercept.window_start && intercept.window_end <= kMaxMagnitude))
    add(errors, path + ".window[1]", "must be finite and not before window[0]");
  if (!(intercept.time_penalty >= 0.0 && intercept.time_penalty <= kMaxMagnitude))
    add(errors, path + ".time_penalty", "must be a non-negative number up to 1e9");
  if (intercept.samples < 2 || intercept.samples > kMaxSamples)
    add(errors, path + ".samples", "must be from 2 to " + std::to_string(kMaxSamples));
  if (problem.time.optimize || problem.time.fastest)
    add(errors, path, "chooses the intercept time itself: time.optimize and time.fastest do not apply");
}

std::vector<ValidationError> validate_planned(const Problem& problem);

}  // namespace

std::vector<ValidationError> validate(const Problem& given) {
  // Intercepts checked on their own, then the problem as it will be planned: each such vehicle
  // with its intercept keyframe at the window's end.
  Errors errors;
  bool intercepts = false;
  for (size_t v = 0; v < given.vehicles.size(); ++v)
    if (given.vehicles[v].intercept) validate_intercept(given, v, errors), intercepts = true;
  if (!errors.empty()) return errors;
  if (!intercepts) return validate_planned(given);
  Problem problem = given;
  for (Vehicle& vehicle : problem.vehicles)
    if (vehicle.intercept) vehicle = with_intercept(vehicle, vehicle.intercept->window_end, problem.basis);
  return validate_planned(problem);
}

namespace {

std::vector<ValidationError> validate_planned(const Problem& problem) {
  Errors errors;
  const bool basis_ok = validate_basis(problem.basis, errors);
  validate_time(problem.time, errors);
  if (problem.vehicles.empty()) add(errors, "vehicles", "must list at least one vehicle");
  std::set<std::string> ids;
  for (size_t v = 0; v < problem.vehicles.size(); ++v) {
    const Vehicle& vehicle = problem.vehicles[v];
    const std::string path = "vehicles[" + std::to_string(v) + "]";
    validate_identity(vehicle, path, ids, errors);
    if (!(vehicle.weight > 0.0 && vehicle.weight <= kMaxMagnitude))
      add(errors, path + ".weight",
          "must be a positive relative cost weight (μ of thesis 7.3.1), at most 1e9");
    if (vehicle.keyframes.size() < 2) {
      add(errors, path + ".keyframes",
          "needs at least two keyframes, got " + std::to_string(vehicle.keyframes.size()));
      continue;
    }
    bool times_ok = validate_keyframes(v, vehicle.keyframes, errors);
    if (times_ok && problem.time.optimize && problem.time.total)
      times_ok = validate_total_time(v, vehicle, problem.time, errors);
    if (!basis_ok || !times_ok) continue;
    validate_uniqueness(v, vehicle.keyframes, problem.basis, errors);
    const size_t before = errors.size();
    validate_inequalities(vehicle, path, errors);
    if (errors.size() == before) validate_continuous_ends(vehicle, path, errors);
    validate_limits(problem, v, path, errors);
    validate_attitudes(v, vehicle, errors);
    if (!problem.obstacles.empty()) validate_against_obstacles(problem, v, path, errors);
    validate_determinacy(path, vehicle.keyframes, problem.basis, errors);
  }
  validate_obstacles(problem, errors);
  validate_team_options(problem, errors);
  const bool fastest = problem.time.fastest || std::any_of(problem.vehicles.begin(), problem.vehicles.end(),
                                                           [](const Vehicle& v) { return v.allocate_times; });
  if (fastest && !problem.obstacles.empty())
    add(errors, "obstacles",
        "the fastest plan (time.fastest, or keyframes without times) is not supported with obstacles yet: "
        "give "
        "the times");
  if (fastest && plans_as_team(problem))
    add(errors, "team.joint",
        "the fastest plan (time.fastest, or keyframes without times) is searched per vehicle: set team.joint "
        "false, or give the times");
  if (errors.empty() && plans_as_team(problem)) validate_team_pairs(problem, errors);
  return errors;
}

}  // namespace

}  // namespace snapplan::planner
