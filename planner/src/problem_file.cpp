#include "snapplan/planner/problem_file.h"

#include "json_fields.h"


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
  if (!reader.object(value, path, {"t", "position", "velocity", "acceleration", "jerk", "snap", "yaw",
                                   "yaw_rate", "yaw_acceleration"}))
    return keyframe;
  if (!value.contains("t")) reader.error(member_path(path, "t"), "required field is missing");
  else if (auto t = reader.number(value["t"], member_path(path, "t"))) keyframe.time = *t;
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

}  // namespace

ProblemReadResult read_problem_text(std::string_view text) {
  ProblemReadResult result;
  const auto document = json_fields::parse_strict(text, result.errors);
  if (!document) return result;
  Reader reader(result.errors);
  if (!reader.object(*document, "", {"format", "description", "basis", "vehicles"})) return result;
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
  if (!root.contains("vehicles")) {
    reader.error("vehicles", "required field is missing");
  } else if (reader.array(root["vehicles"], "vehicles")) {
    const json& vehicles = root["vehicles"];
    for (size_t v = 0; v < vehicles.size(); ++v) {
      const std::string path = index_path("vehicles", v);
      const json& entry = vehicles[v];
      Vehicle vehicle;
      if (reader.object(entry, path, {"id", "model", "keyframes"})) {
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
