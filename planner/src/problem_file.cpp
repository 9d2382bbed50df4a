#include "snapplan/planner/problem_file.h"

#include "json_fields.h"

#include <array>


namespace snapplan::planner {

using json_fields::index_path;
using json_fields::json;
using json_fields::member_path;
using json_fields::Reader;

namespace {

constexpr std::string_view kVectorFields[] = {"position", "velocity", "acceleration", "jerk", "snap"};
constexpr std::string_view kYawFields[] = {"yaw", "yaw_rate", "yaw_acceleration"};

void read_basis(Reader& reader, const json& value, Basis& basis) {
  if (!reader.object(value, "basis", {"coefficients", "minimize_derivative", "yaw_minimize_derivative"}))
    return;
  auto field = [&](const char* name, int& target) {
    if (!value.contains(name)) return;
    if (auto number = reader.integer(value[name], member_path("basis", name))) target = *number;
  };
  field("coefficients", basis.coefficients);
  field("minimize_derivative", basis.minimize_derivative);
  field("yaw_minimize_derivative", basis.yaw_minimize_derivative);
}

// One keyframe; `at_end` applies the rest defaults of the first and last keyframe.
Keyframe read_keyframe(Reader& reader, const json& value, const std::string& path, bool at_end,
                       const Basis& basis) {
  Keyframe keyframe;
  if (!reader.object(value, path, {"t", "t_fixed", "position", "velocity", "acceleration", "jerk", "snap", "yaw",
                                   "yaw_rate", "yaw_acceleration"}))
    return keyframe;
  if (!value.contains("t")) reader.error(member_path(path, "t"), "required field is missing");
  else if (auto t = reader.number(value["t"], member_path(path, "t"))) keyframe.time = *t;
  if (value.contains("t_fixed"))
    if (auto pinned = reader.boolean(value["t_fixed"], member_path(path, "t_fixed"))) keyframe.time_fixed = *pinned;
  if (!value.contains("position")) reader.error(member_path(path, "position"), "required field is missing");

  for (int order = 0; order <= kMaxFixedOrder; ++order) {
    const std::string_view name = kVectorFields[order];
    const std::string field_path = member_path(path, name);
    if (!value.contains(name)) {
      const bool rest = at_end && order >= 1 && order < basis.minimize_derivative;
      for (int axis = 0; axis < 3; ++axis)
        if (rest) keyframe.fixed[axis][order] = 0.0;
      continue;
    }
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
    const std::string_view name = kYawFields[order];
    if (!value.contains(name)) {
      const bool rest = at_end && order < basis.yaw_minimize_derivative;  // yaw itself: 0
      if (rest) keyframe.fixed[yaw][order] = 0.0;
      continue;
    }
    bool ok = true;
    keyframe.fixed[yaw][order] = reader.number_or_null(value[std::string(name)], member_path(path, name), ok);
  }
  return keyframe;
}

std::optional<int> optional_integer(Reader& reader, const json& object, const std::string& path, const char* name,
                                    std::optional<int> fallback) {
  if (!object.contains(name)) {
    if (!fallback) reader.error(member_path(path, name), "required field is missing");
    return fallback;
  }
  return reader.integer(object[name], member_path(path, name));
}

// A 3-vector of numbers or nulls.
bool read_limits(Reader& reader, const json& value, const std::string& path, std::array<std::optional<double>, 3>& out) {
  if (!value.is_array() || value.size() != 3) {
    reader.error(path, "must be an array of 3 entries (x, y, z), each a number or null");
    return false;
  }
  bool ok = true;
  for (int a = 0; a < 3; ++a) out[a] = reader.number_or_null(value[a], index_path(path, a), ok);
  return ok;
}

void read_inequalities(Reader& reader, const json& entry, const std::string& path, Vehicle& vehicle) {
  if (entry.contains("corridors") && reader.array(entry["corridors"], member_path(path, "corridors"))) {
    const json& list = entry["corridors"];
    for (size_t c = 0; c < list.size(); ++c) {
      const std::string where = index_path(member_path(path, "corridors"), c);
      if (!reader.object(list[c], where, {"segment", "half_width", "samples"})) continue;
      Corridor corridor;
      if (auto segment = optional_integer(reader, list[c], where, "segment", std::nullopt)) corridor.segment = *segment;
      if (auto samples = optional_integer(reader, list[c], where, "samples", kDefaultSamples)) corridor.samples = *samples;
      if (!list[c].contains("half_width")) reader.error(member_path(where, "half_width"), "required field is missing");
      else if (auto width = reader.number(list[c]["half_width"], member_path(where, "half_width"))) corridor.half_width = *width;
      vehicle.corridors.push_back(corridor);
    }
  }
  if (entry.contains("polytopes") && reader.array(entry["polytopes"], member_path(path, "polytopes"))) {
    const json& list = entry["polytopes"];
    for (size_t q = 0; q < list.size(); ++q) {
      const std::string where = index_path(member_path(path, "polytopes"), q);
      if (!reader.object(list[q], where, {"segment", "A", "b", "samples"})) continue;
      PolytopeCorridor polytope;
      if (auto segment = optional_integer(reader, list[q], where, "segment", std::nullopt)) polytope.segment = *segment;
      if (auto samples = optional_integer(reader, list[q], where, "samples", kDefaultSamples)) polytope.samples = *samples;
      if (!list[q].contains("A") || !list[q].contains("b")) {
        reader.error(where, "needs both A (rows of 3 numbers) and b");
      } else if (reader.array(list[q]["A"], member_path(where, "A")) && reader.array(list[q]["b"], member_path(where, "b"))) {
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
          if (auto value = reader.number(offsets[r], index_path(member_path(where, "b"), r))) polytope.offsets.push_back(*value);
      }
      vehicle.polytopes.push_back(std::move(polytope));
    }
  }
  if (entry.contains("bounds") && reader.array(entry["bounds"], member_path(path, "bounds"))) {
    const json& list = entry["bounds"];
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string where = index_path(member_path(path, "bounds"), i);
      if (!reader.object(list[i], where, {"derivative", "min", "max", "segments", "samples"})) continue;
      DerivativeBound bound;
      if (!list[i].contains("derivative")) {
        reader.error(member_path(where, "derivative"), "required field is missing");
      } else if (auto name = reader.string(list[i]["derivative"], member_path(where, "derivative"))) {
        const std::string_view names[] = {"velocity", "acceleration", "jerk"};
        bound.derivative = 0;
        for (int d = 0; d < 3; ++d)
          if (*name == names[d]) bound.derivative = d + 1;
        if (bound.derivative == 0)
          reader.error(member_path(where, "derivative"), "must be velocity, acceleration or jerk, got \"" + *name + "\"");
      }
      if (list[i].contains("min")) read_limits(reader, list[i]["min"], member_path(where, "min"), bound.min);
      if (list[i].contains("max")) read_limits(reader, list[i]["max"], member_path(where, "max"), bound.max);
      if (auto samples = optional_integer(reader, list[i], where, "samples", kDefaultSamples)) bound.samples = *samples;
      if (list[i].contains("segments") && reader.array(list[i]["segments"], member_path(where, "segments"))) {
        const json& segments = list[i]["segments"];
        for (size_t j = 0; j < segments.size(); ++j)
          if (auto segment = reader.integer(segments[j], index_path(member_path(where, "segments"), j)))
            bound.segments.push_back(*segment);
      }
      vehicle.bounds.push_back(std::move(bound));
    }
  }
}

// §6.3.3 thresholds: {"velocity": …, "acceleration": …, "jerk": …, "snap": …}, each optional.
void read_safety(Reader& reader, const json& value, const std::string& path, SafetyThresholds& safety) {
  if (!reader.object(value, path, {"velocity", "acceleration", "jerk", "snap"})) return;
  const std::pair<const char*, std::optional<double>*> thresholds[] = {
      {"velocity", &safety.velocity}, {"acceleration", &safety.acceleration}, {"jerk", &safety.jerk}, {"snap", &safety.snap}};
  for (const auto& [name, target] : thresholds)
    if (value.contains(name))
      if (auto number = reader.number(value[name], member_path(path, name))) *target = *number;
}

void read_time(Reader& reader, const json& value, TimeOptimization& time) {
  if (!reader.object(value, "time", {"optimize", "total", "time_penalty", "method"})) return;
  if (value.contains("optimize"))
    if (auto optimize = reader.boolean(value["optimize"], "time.optimize")) time.optimize = *optimize;
  if (value.contains("total"))
    if (auto total = reader.number(value["total"], "time.total")) time.total = *total;
  if (value.contains("time_penalty"))
    if (auto penalty = reader.number(value["time_penalty"], "time.time_penalty")) time.time_penalty = *penalty;
  if (value.contains("method")) {
    const auto name = reader.string(value["method"], "time.method");
    if (!name) return;
    std::string known;
    if (const auto method = segment_time_method(*name, &known)) {
      time.method = *method;
      return;
    }
    reader.error("time.method", "unknown method \"" + *name + "\" (known: " + known + ")");
  }
}

}  // namespace

ProblemReadResult read_problem_text(std::string_view text) {
  ProblemReadResult result;
  const auto document = json_fields::parse_strict(text, result.errors);
  if (!document) return result;
  Reader reader(result.errors);
  if (!reader.object(*document, "", {"format", "description", "basis", "time", "vehicles"})) return result;
  const json& root = *document;

  if (!root.contains("format")) {
    reader.error("format", "required field is missing (expected \"" + std::string(kProblemFormat) + "\")");
  } else if (auto format = reader.string(root["format"], "format"); format && *format != kProblemFormat) {
    reader.error("format", "unknown format \"" + *format + "\" (this version reads \"" +
                               std::string(kProblemFormat) + "\")");
  }
  if (root.contains("description")) reader.string(root["description"], "description");

  Problem problem;
  if (root.contains("basis")) read_basis(reader, root["basis"], problem.basis);
  if (root.contains("time")) read_time(reader, root["time"], problem.time);
  if (!root.contains("vehicles")) {
    reader.error("vehicles", "required field is missing");
  } else if (reader.array(root["vehicles"], "vehicles")) {
    const json& vehicles = root["vehicles"];
    for (size_t v = 0; v < vehicles.size(); ++v) {
      const std::string path = index_path("vehicles", v);
      const json& entry = vehicles[v];
      Vehicle vehicle;
      if (reader.object(entry, path,
                        {"id", "model", "parameters", "safety", "keyframes", "corridors", "polytopes", "bounds"})) {
        if (entry.contains("parameters"))
          json_fields::read_vehicle_parameters(reader, entry["parameters"], member_path(path, "parameters"), vehicle.parameters);
        if (entry.contains("safety")) read_safety(reader, entry["safety"], member_path(path, "safety"), vehicle.safety);
        read_inequalities(reader, entry, path, vehicle);
        if (!entry.contains("id")) reader.error(member_path(path, "id"), "required field is missing");
        else if (auto id = reader.string(entry["id"], member_path(path, "id"))) vehicle.id = *id;
        if (entry.contains("model"))
          if (auto model = reader.string(entry["model"], member_path(path, "model"))) vehicle.model = *model;
        const std::string keyframes_path = member_path(path, "keyframes");
        if (!entry.contains("keyframes")) {
          reader.error(keyframes_path, "required field is missing");
        } else if (reader.array(entry["keyframes"], keyframes_path)) {
          const json& keyframes = entry["keyframes"];
          for (size_t i = 0; i < keyframes.size(); ++i)
            vehicle.keyframes.push_back(read_keyframe(reader, keyframes[i], index_path(keyframes_path, i),
                                                      i == 0 || i + 1 == keyframes.size(), problem.basis));
        }
      }
      problem.vehicles.push_back(std::move(vehicle));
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
