#include "snapplan/planner/io/problem_file.h"

#include "snapplan/planner/model/time_allocation.h"
#include "snapplan/planner/model/validation.h"

#include "json_fields.h"
#include "model_fields.h"

#include <array>
#include <utility>

namespace snapplan::planner {

using json_fields::index_path;
using json_fields::json;
using json_fields::member_path;
using json_fields::Reader;

namespace {

// Every field of a problem file has a default.
constexpr field_table::Presence kDefaults = field_table::Presence::kDefaults;

// "attitude": {"roll", "pitch" (rad), "thrust" (m/s², optional)}.
void read_attitude(Reader& reader, const json& value, const std::string& path, Keyframe& keyframe) {
  if (!reader.object(value, path, {"roll", "pitch", "thrust"})) return;
  Attitude attitude;
  for (const auto& [name, angle] : {std::pair{"roll", &attitude.roll}, std::pair{"pitch", &attitude.pitch}}) {
    if (!value.contains(name))
      reader.error(member_path(path, name), "required field is missing");
    else if (auto number = reader.number(value[name], member_path(path, name)))
      *angle = *number;
  }
  if (value.contains("thrust")) attitude.thrust = reader.number(value["thrust"], member_path(path, "thrust"));
  keyframe.attitude = attitude;
}

// One keyframe; `at_end` applies the rest defaults of the first and last keyframe. A missing
// "t" is left to read_keyframes.
Keyframe read_keyframe(Reader& reader, const json& value, const std::string& path, bool at_end,
                       const Basis& basis) {
  Keyframe keyframe;
  std::vector<std::string_view> known = {"t", "t_fixed", "attitude"};
  for (int order = 0; order <= kMaxFixedOrder; ++order) known.push_back(derivative_name(order));
  for (int order = 0; order <= 2; ++order) known.push_back(yaw_derivative_name(order));
  if (!reader.object(value, path, known)) return keyframe;
  if (value.contains("t"))
    if (auto t = reader.number(value["t"], member_path(path, "t"))) keyframe.time = *t;
  if (value.contains("t_fixed"))
    if (auto pinned = reader.boolean(value["t_fixed"], member_path(path, "t_fixed")))
      keyframe.time_fixed = *pinned;
  if (!value.contains("position")) reader.error(member_path(path, "position"), "required field is missing");

  GivenValues given{};
  for (int order = 0; order <= kMaxFixedOrder; ++order) {
    const std::string_view name = derivative_name(order);
    const std::string field_path = member_path(path, name);
    if (!value.contains(name)) continue;
    for (int axis = 0; axis < 3; ++axis) given[axis][order] = true;
    const json& entry = value[std::string(name)];
    if (!entry.is_array() || entry.size() != 3) {
      reader.error(field_path, "must be an array of 3 entries (x, y, z), each a number or null");
      continue;
    }
    for (int axis = 0; axis < 3; ++axis) {
      bool ok = true;
      keyframe.fixed[axis][order] = reader.number_or_null(entry[axis], index_path(field_path, axis), ok);
    }
  }
  constexpr int yaw = static_cast<int>(Axis::kYaw);
  for (int order = 0; order < 3; ++order) {
    const std::string_view name = yaw_derivative_name(order);
    if (!value.contains(name)) continue;
    given[yaw][order] = true;
    if (order == 0 && value[std::string(name)].is_string()) {  // "hold": keep the heading (yaw.h)
      if (value[std::string(name)] == "hold")
        keyframe.yaw_hold = true;
      else
        reader.error(member_path(path, name), "must be a number (rad), null (free) or \"hold\"");
      continue;
    }
    bool ok = true;
    keyframe.fixed[yaw][order] = reader.number_or_null(value[std::string(name)], member_path(path, name), ok);
  }
  if (value.contains("attitude")) {
    read_attitude(reader, value["attitude"], member_path(path, "attitude"), keyframe);
    if (value.contains("acceleration"))
      reader.error(member_path(path, "attitude"),
                   "fixes the acceleration (attitude.h): leave out \"acceleration\"");
    for (int axis = 0; axis < 3; ++axis) given[axis][2] = true;  // not the end default
  }
  if (at_end) apply_end_defaults(keyframe, given, basis);
  return keyframe;
}

// "keyframes": every one with a "t", or only the first (or none: it starts at 0), when the
// times are allocated from the vehicle's limits (time_allocation.h) — done here, before
// validation, so that every rule sees real times; unit placeholder steps when allocation
// lacks something (validation then says what).
void read_keyframes(Reader& reader, const json& keyframes, const std::string& path, const Basis& basis,
                    Vehicle& vehicle) {
  std::vector<size_t> untimed;
  for (size_t i = 0; i < keyframes.size(); ++i) {
    vehicle.keyframes.push_back(
        read_keyframe(reader, keyframes[i], index_path(path, i), i == 0 || i + 1 == keyframes.size(), basis));
    if (i > 0 && keyframes[i].is_object() && !keyframes[i].contains("t")) untimed.push_back(i);
  }
  if (untimed.empty()) return;
  if (untimed.size() + 1 < keyframes.size()) {
    reader.error(member_path(index_path(path, untimed.front()), "t"),
                 "required field is missing (leave out t on every keyframe after the first to have the times "
                 "allocated from the vehicle's limits)");
    return;
  }
  vehicle.allocate_times = true;
  for (size_t i = 1; i < vehicle.keyframes.size(); ++i)
    vehicle.keyframes[i].time = vehicle.keyframes[i - 1].time + 1.0;
  if (reader.error_count() == 0) {
    Vehicle allocated = vehicle;
    if (allocate_times(allocated)) vehicle.keyframes = std::move(allocated.keyframes);
  }
}

std::optional<int> optional_integer(Reader& reader, const json& object, const std::string& path,
                                    const char* name, std::optional<int> fallback) {
  if (!object.contains(name)) {
    if (!fallback) reader.error(member_path(path, name), "required field is missing");
    return fallback;
  }
  return reader.integer(object[name], member_path(path, name));
}

// A 3-vector of numbers or nulls.
bool read_limits(Reader& reader, const json& value, const std::string& path,
                 std::array<std::optional<double>, 3>& out) {
  if (!value.is_array() || value.size() != 3) {
    reader.error(path, "must be an array of 3 entries (x, y, z), each a number or null");
    return false;
  }
  bool ok = true;
  for (int a = 0; a < 3; ++a) out[a] = reader.number_or_null(value[a], index_path(path, a), ok);
  return ok;
}

// "guarantee": "continuous" (the default) or "samples" (problem.h, Guarantee).
void read_guarantee(Reader& reader, const json& object, const std::string& where, Guarantee& guarantee) {
  if (!object.contains("guarantee")) return;
  const std::string path = member_path(where, "guarantee");
  const auto name = reader.string(object["guarantee"], path);
  if (!name) return;
  if (*name == to_string(Guarantee::kContinuous))
    guarantee = Guarantee::kContinuous;
  else if (*name == to_string(Guarantee::kSamples))
    guarantee = Guarantee::kSamples;
  else
    reader.error(path, "must be \"continuous\" or \"samples\", got \"" + *name + "\"");
}

// "corridors": [{segment, half_width, samples, guarantee}…] (§6.2.1 tubes around the keyframe line).
void read_corridors(Reader& reader, const json& list, const std::string& path, Vehicle& vehicle) {
  for (size_t c = 0; c < list.size(); ++c) {
    const std::string where = index_path(path, c);
    if (!reader.object(list[c], where, {"segment", "half_width", "samples", "guarantee"})) continue;
    Corridor corridor;
    read_guarantee(reader, list[c], where, corridor.guarantee);
    if (auto segment = optional_integer(reader, list[c], where, "segment", std::nullopt))
      corridor.segment = *segment;
    if (auto samples = optional_integer(reader, list[c], where, "samples", kDefaultSamples))
      corridor.samples = *samples;
    if (!list[c].contains("half_width"))
      reader.error(member_path(where, "half_width"), "required field is missing");
    else if (auto width = reader.number(list[c]["half_width"], member_path(where, "half_width")))
      corridor.half_width = *width;
    vehicle.corridors.push_back(corridor);
  }
}

// "polytopes": [{segment, A, b, samples, guarantee}…], {p : A p ≤ b} on a segment.
void read_polytope_corridors(Reader& reader, const json& list, const std::string& path, Vehicle& vehicle) {
  for (size_t q = 0; q < list.size(); ++q) {
    const std::string where = index_path(path, q);
    if (!reader.object(list[q], where, {"segment", "A", "b", "samples", "guarantee"})) continue;
    PolytopeCorridor polytope;
    read_guarantee(reader, list[q], where, polytope.guarantee);
    if (auto segment = optional_integer(reader, list[q], where, "segment", std::nullopt))
      polytope.segment = *segment;
    if (auto samples = optional_integer(reader, list[q], where, "samples", kDefaultSamples))
      polytope.samples = *samples;
    if (!list[q].contains("A") || !list[q].contains("b")) {
      reader.error(where, "needs both A (rows of 3 numbers) and b");
    } else if (reader.array(list[q]["A"], member_path(where, "A")) &&
               reader.array(list[q]["b"], member_path(where, "b"))) {
      const json& rows = list[q]["A"];
      for (size_t r = 0; r < rows.size(); ++r) {
        const std::string row_path = index_path(member_path(where, "A"), r);
        std::array<double, 3> normal{};
        if (!rows[r].is_array() || rows[r].size() != 3) {
          reader.error(row_path, "must be an array of 3 numbers");
          continue;
        }
        for (int a = 0; a < 3; ++a)
          if (auto value = reader.number(rows[r][a], index_path(row_path, a))) normal[a] = *value;
        polytope.normals.push_back(normal);
      }
      const json& offsets = list[q]["b"];
      for (size_t r = 0; r < offsets.size(); ++r)
        if (auto value = reader.number(offsets[r], index_path(member_path(where, "b"), r)))
          polytope.offsets.push_back(*value);
    }
    vehicle.polytopes.push_back(std::move(polytope));
  }
}

// "bounds": [{derivative, min, max, segments, samples, guarantee}…].
void read_bounds(Reader& reader, const json& list, const std::string& path, Vehicle& vehicle) {
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string where = index_path(path, i);
    if (!reader.object(list[i], where, {"derivative", "min", "max", "segments", "samples", "guarantee"}))
      continue;
    DerivativeBound bound;
    read_guarantee(reader, list[i], where, bound.guarantee);
    if (!list[i].contains("derivative")) {
      reader.error(member_path(where, "derivative"), "required field is missing");
    } else if (auto name = reader.string(list[i]["derivative"], member_path(where, "derivative"))) {
      bound.derivative = 0;
      for (int d = 1; d <= 3; ++d)
        if (*name == derivative_name(d)) bound.derivative = d;
      if (bound.derivative == 0)
        reader.error(member_path(where, "derivative"),
                     "must be velocity, acceleration or jerk, got \"" + *name + "\"");
    }
    if (list[i].contains("min")) read_limits(reader, list[i]["min"], member_path(where, "min"), bound.min);
    if (list[i].contains("max")) read_limits(reader, list[i]["max"], member_path(where, "max"), bound.max);
    if (auto samples = optional_integer(reader, list[i], where, "samples", kDefaultSamples))
      bound.samples = *samples;
    if (list[i].contains("segments") && reader.array(list[i]["segments"], member_path(where, "segments"))) {
      const json& segments = list[i]["segments"];
      for (size_t j = 0; j < segments.size(); ++j)
        if (auto segment = reader.integer(segments[j], index_path(member_path(where, "segments"), j)))
          bound.segments.push_back(*segment);
    }
    vehicle.bounds.push_back(std::move(bound));
  }
}

void read_inequalities(Reader& reader, const json& entry, const std::string& path, Vehicle& vehicle) {
  if (entry.contains("corridors") && reader.array(entry["corridors"], member_path(path, "corridors")))
    read_corridors(reader, entry["corridors"], member_path(path, "corridors"), vehicle);
  if (entry.contains("polytopes") && reader.array(entry["polytopes"], member_path(path, "polytopes")))
    read_polytope_corridors(reader, entry["polytopes"], member_path(path, "polytopes"), vehicle);
  if (entry.contains("bounds") && reader.array(entry["bounds"], member_path(path, "bounds")))
    read_bounds(reader, entry["bounds"], member_path(path, "bounds"), vehicle);
}

// [x, y, z], each a finite number.
std::optional<std::array<double, 3>> read_vector3(Reader& reader, const json& value,
                                                  const std::string& path) {
  if (!value.is_array() || value.size() != 3) {
    reader.error(path, "must be an array of 3 numbers (x, y, z)");
    return std::nullopt;
  }
  std::array<double, 3> out{};
  for (int a = 0; a < 3; ++a)
    if (auto number = reader.number(value[a], index_path(path, a)))
      out[a] = *number;
    else
      return std::nullopt;
  return out;
}

// "intercept": {"target": {position, velocity, t, motion}, "window": [t0, t1], match_velocity,
// samples}; the target's t defaults to the start keyframe's (read before it: `start_time`).
void read_intercept(Reader& reader, const json& value, const std::string& path, double start_time,
                    Vehicle& vehicle) {
  if (!reader.object(value, path, {"target", "window", "match_velocity", "time_penalty", "samples"})) return;
  Intercept intercept;
  intercept.target.time = start_time;
  const std::string target_path = member_path(path, "target");
  if (!value.contains("target")) {
    reader.error(target_path, "required field is missing");
  } else if (const json& target = value["target"];
             reader.object(target, target_path, {"position", "velocity", "t", "motion"})) {
    for (const auto& [name, out] : {std::pair{"position", &intercept.target.position},
                                    std::pair{"velocity", &intercept.target.velocity}}) {
      if (!target.contains(name))
        reader.error(member_path(target_path, name), "required field is missing");
      else if (auto vector = read_vector3(reader, target[name], member_path(target_path, name)))
        *out = *vector;
    }
    if (target.contains("t"))
      if (auto t = reader.number(target["t"], member_path(target_path, "t"))) intercept.target.time = *t;
    if (target.contains("motion"))
      if (auto motion = reader.string(target["motion"], member_path(target_path, "motion"))) {
        if (*motion == to_string(TargetMotion::kBallistic))
          intercept.target.motion = TargetMotion::kBallistic;
        else if (*motion == to_string(TargetMotion::kConstantVelocity))
          intercept.target.motion = TargetMotion::kConstantVelocity;
        else
          reader.error(member_path(target_path, "motion"),
                       "must be \"ballistic\" or \"constant_velocity\", got \"" + *motion + "\"");
      }
  }
  const std::string window_path = member_path(path, "window");
  if (!value.contains("window")) {
    reader.error(window_path, "required field is missing");
  } else if (!value["window"].is_array() || value["window"].size() != 2) {
    reader.error(window_path, "must be [earliest, latest] intercept times (s)");
  } else {
    if (auto t = reader.number(value["window"][0], index_path(window_path, 0))) intercept.window_start = *t;
    if (auto t = reader.number(value["window"][1], index_path(window_path, 1))) intercept.window_end = *t;
  }
  if (value.contains("match_velocity"))
    if (auto match = reader.boolean(value["match_velocity"], member_path(path, "match_velocity")))
      intercept.match_velocity = *match;
  if (value.contains("time_penalty"))
    if (auto penalty = reader.number(value["time_penalty"], member_path(path, "time_penalty")))
      intercept.time_penalty = *penalty;
  if (auto samples = optional_integer(reader, value, path, "samples", intercept.samples))
    intercept.samples = *samples;
  vehicle.intercept = intercept;
}

// "box": {min, max}; nullopt (with an error) when malformed.
std::optional<geometry::ConvexPolytope> read_box(Reader& reader, const json& value,
                                                 const std::string& where) {
  if (!reader.object(value, where, {"min", "max"})) return std::nullopt;
  if (!value.contains("min") || !value.contains("max")) {
    reader.error(where, "needs min and max");
    return std::nullopt;
  }
  const auto low = read_vector3(reader, value["min"], member_path(where, "min"));
  const auto high = read_vector3(reader, value["max"], member_path(where, "max"));
  if (!low || !high) return std::nullopt;
  const geometry::AxisAlignedBox box{Eigen::Vector3d(low->data()), Eigen::Vector3d(high->data())};
  if (!((box.min.array() < box.max.array()).all())) {
    reader.error(where, "min must be below max on every axis");
    return std::nullopt;
  }
  return geometry::ConvexPolytope::from_box(box);
}

// "polytope": {A (rows of 3 numbers), b}: {p : A p ≤ b}.
std::optional<geometry::ConvexPolytope> read_polytope(Reader& reader, const json& polytope,
                                                      const std::string& where) {
  if (!reader.object(polytope, where, {"A", "b"})) return std::nullopt;
  if (!polytope.contains("A") || !polytope.contains("b")) {
    reader.error(where, "needs A (rows of 3 numbers) and b");
    return std::nullopt;
  }
  if (!reader.array(polytope["A"], member_path(where, "A")) ||
      !reader.array(polytope["b"], member_path(where, "b")))
    return std::nullopt;
  if (polytope["A"].size() != polytope["b"].size() || polytope["A"].empty()) {
    reader.error(where, "A and b need the same, non-zero number of rows");
    return std::nullopt;
  }
  Eigen::Matrix<double, Eigen::Dynamic, 3> a(polytope["A"].size(), 3);
  Eigen::VectorXd b(polytope["b"].size());
  bool ok = true;
  for (size_t r = 0; r < polytope["A"].size(); ++r) {
    const auto row = read_vector3(reader, polytope["A"][r], index_path(member_path(where, "A"), r));
    const auto value = reader.number(polytope["b"][r], index_path(member_path(where, "b"), r));
    if (row && value)
      a.row(r) = Eigen::RowVector3d(row->data()), b[r] = *value;
    else
      ok = false;
  }
  if (!ok) return std::nullopt;
  return geometry::ConvexPolytope::from_half_spaces(a, b);
}

// "vertices": [[x, y, z]…], their convex hull.
std::optional<geometry::ConvexPolytope> read_vertices(Reader& reader, const json& value,
                                                      const std::string& where) {
  if (!reader.array(value, where)) return std::nullopt;
  if (value.size() > static_cast<size_t>(kMaxObstacleVertices)) {
    reader.error(where, "has " + std::to_string(value.size()) + " points; at most " +
                            std::to_string(kMaxObstacleVertices) +
                            " are taken (the hull costs about the cube of the points)");
    return std::nullopt;
  }
  std::vector<Eigen::Vector3d> vertices;
  bool ok = true;
  for (size_t i = 0; i < value.size(); ++i)
    if (auto v = read_vector3(reader, value[i], index_path(where, i)))
      vertices.emplace_back(v->data());
    else
      ok = false;
  if (!ok) return std::nullopt;
  return geometry::ConvexPolytope::from_vertices(vertices);
}

// "path": [{"t", "offset"}…].
void read_path(Reader& reader, const json& list, const std::string& path,
               std::vector<std::pair<double, std::array<double, 3>>>& poses) {
  if (!reader.array(list, path)) return;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string where = index_path(path, i);
    const json& pose = list[i];
    if (!reader.object(pose, where, {"t", "offset"})) continue;
    if (!pose.contains("t") || !pose.contains("offset")) {
      reader.error(where, "needs t and offset");
      continue;
    }
    const auto time = reader.number(pose["t"], member_path(where, "t"));
    const auto offset = read_vector3(reader, pose["offset"], member_path(where, "offset"));
    if (time && offset) poses.emplace_back(*time, *offset);
  }
}

// {"id", one of "box" {min, max} / "polytope" {A, b} / "vertices" [[x,y,z]…], optional
// "velocity" [vx, vy, vz] or "path" [{"t", "offset"}…]}.
void read_obstacles(Reader& reader, const json& list, std::vector<Obstacle>& obstacles) {
  if (!reader.array(list, "obstacles")) return;
  for (size_t o = 0; o < list.size(); ++o) {
    const std::string path = index_path("obstacles", o);
    const json& entry = list[o];
    if (!reader.object(entry, path, {"id", "box", "polytope", "vertices", "velocity", "path"})) continue;
    Obstacle obstacle;
    if (!entry.contains("id"))
      reader.error(member_path(path, "id"), "required field is missing");
    else if (auto id = reader.string(entry["id"], member_path(path, "id")))
      obstacle.id = *id;
    const int shapes = entry.contains("box") + entry.contains("polytope") + entry.contains("vertices");
    if (shapes != 1) {
      reader.error(path, "needs exactly one shape: box, polytope or vertices");
      continue;
    }
    try {
      std::optional<geometry::ConvexPolytope> shape =
          entry.contains("box") ? read_box(reader, entry["box"], member_path(path, "box"))
          : entry.contains("polytope")
              ? read_polytope(reader, entry["polytope"], member_path(path, "polytope"))
              : read_vertices(reader, entry["vertices"], member_path(path, "vertices"));
      if (shape) obstacle.shape = std::move(*shape);
    } catch (const std::invalid_argument& e) {
      reader.error(path, e.what());
    }
    if (entry.contains("velocity"))
      if (auto v = read_vector3(reader, entry["velocity"], member_path(path, "velocity")))
        obstacle.velocity = *v;
    if (entry.contains("path")) read_path(reader, entry["path"], member_path(path, "path"), obstacle.path);
    obstacles.push_back(std::move(obstacle));
  }
}

// One entry of "vehicles".
Vehicle read_vehicle(Reader& reader, const json& entry, const std::string& path, const Basis& basis) {
  Vehicle vehicle;
  if (reader.object(entry, path,
                    {"id", "model", "weight", "parameters", "safety", "keyframes", "corridors", "polytopes",
                     "bounds", "limits", "intercept"})) {
    if (entry.contains("parameters"))
      json_fields::read_vehicle_parameters(reader, entry["parameters"], member_path(path, "parameters"),
                                           vehicle.parameters);
    if (entry.contains("safety"))
      field_table::read(reader, entry["safety"], member_path(path, "safety"), vehicle.safety, kDefaults);
    read_inequalities(reader, entry, path, vehicle);
    if (entry.contains("limits"))
      field_table::read(reader, entry["limits"], member_path(path, "limits"), vehicle.limits, kDefaults);
    if (!entry.contains("id"))
      reader.error(member_path(path, "id"), "required field is missing");
    else if (auto id = reader.string(entry["id"], member_path(path, "id")))
      vehicle.id = *id;
    if (entry.contains("model"))
      if (auto model = reader.string(entry["model"], member_path(path, "model"))) vehicle.model = *model;
    if (entry.contains("weight"))
      if (auto weight = reader.number(entry["weight"], member_path(path, "weight"))) vehicle.weight = *weight;
    const std::string keyframes_path = member_path(path, "keyframes");
    if (!entry.contains("keyframes")) {
      reader.error(keyframes_path, "required field is missing");
    } else if (reader.array(entry["keyframes"], keyframes_path)) {
      read_keyframes(reader, entry["keyframes"], keyframes_path, basis, vehicle);
    }
    if (entry.contains("intercept"))
      read_intercept(reader, entry["intercept"], member_path(path, "intercept"),
                     vehicle.keyframes.empty() ? 0.0 : vehicle.keyframes.front().time, vehicle);
  }
  return vehicle;
}

}  // namespace

ProblemReadResult read_problem_text(std::string_view text) {
  ProblemReadResult result;
  const auto document = json_fields::parse_strict(text, result.errors);
  if (!document) return result;
  Reader reader(result.errors);
  if (document->is_object() && document->contains("format") && (*document)["format"] == kPlanFormat) {
    reader.error("format", std::string("this is a plan file (") + std::string(kPlanFormat) +
                               "), not a problem: sample, scale or fly it");
    return result;
  }
  if (!reader.object(*document, "",
                     {"format", "description", "basis", "time", "obstacles", "collision", "team", "yaw_wrap",
                      "vehicles"}))
    return result;
  const json& root = *document;

  if (!root.contains("format")) {
    reader.error("format", "required field is missing (expected \"" + std::string(kProblemFormat) + "\")");
  } else if (auto format = reader.string(root["format"], "format"); format && *format != kProblemFormat) {
    reader.error("format", "unknown format \"" + *format + "\" (this version reads \"" +
                               std::string(kProblemFormat) + "\")");
  }
  if (root.contains("description")) reader.string(root["description"], "description");

  Problem problem;
  if (root.contains("basis")) field_table::read(reader, root["basis"], "basis", problem.basis, kDefaults);
  if (root.contains("time")) field_table::read(reader, root["time"], "time", problem.time, kDefaults);
  if (root.contains("obstacles")) read_obstacles(reader, root["obstacles"], problem.obstacles);
  if (root.contains("collision"))
    field_table::read(reader, root["collision"], "collision", problem.collision, kDefaults);
  if (root.contains("team")) field_table::read(reader, root["team"], "team", problem.team, kDefaults);
  if (root.contains("yaw_wrap"))
    if (auto wrap = reader.boolean(root["yaw_wrap"], "yaw_wrap")) problem.yaw_wrap = *wrap;
  if (!root.contains("vehicles")) {
    reader.error("vehicles", "required field is missing");
  } else if (reader.array(root["vehicles"], "vehicles")) {
    const json& vehicles = root["vehicles"];
    for (size_t v = 0; v < vehicles.size(); ++v) {
      problem.vehicles.push_back(read_vehicle(reader, vehicles[v], index_path("vehicles", v), problem.basis));
    }
  }
  // Semantic rules need well-typed input; report them only when the types were right.
  if (reader.error_count() == 0) {
    for (auto& error : validate(problem)) result.errors.push_back(std::move(error));
  }
  if (result.errors.empty()) result.problem = std::move(problem);
  return result;
}

ProblemReadResult read_problem_file(const std::filesystem::path& path) {
  const auto text = json_fields::read_file_text(path);
  if (!text) return {std::nullopt, {{"", "cannot read problem file " + path.string()}}};
  return read_problem_text(*text);
}

}  // namespace snapplan::planner
