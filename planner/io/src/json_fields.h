#pragma once
// Internal: strict JSON reading for the file formats. Every problem is reported with the
// JSON path of the field ("vehicles[0].keyframes[2].t") and a reason; nothing is dropped
// silently (duplicate keys and unknown fields are errors).
#include "snapplan/planner/model/problem.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <initializer_list>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace snapplan::planner::json_fields {

using nlohmann::json;

// The whole content of a file; nullopt when it cannot be read.
std::optional<std::string> read_file_text(const std::filesystem::path& path);

// Parses text; syntax errors (with line and column) and duplicate keys go to errors.
std::optional<json> parse_strict(std::string_view text, std::vector<ValidationError>& errors);

std::string member_path(const std::string& path, std::string_view name);
std::string index_path(const std::string& path, size_t index);

class Reader {
 public:
  explicit Reader(std::vector<ValidationError>& errors) : errors_(errors) {}

  void error(std::string path, std::string reason) {
    errors_.push_back({std::move(path), std::move(reason)});
  }
  size_t error_count() const { return errors_.size(); }

  // Object with only the given keys; false (and an error) otherwise.
  bool object(const json& value, const std::string& path, std::span<const std::string_view> known);
  bool object(const json& value, const std::string& path, std::initializer_list<std::string_view> known) {
    return object(value, path, std::span<const std::string_view>(known.begin(), known.size()));
  }
  bool array(const json& value, const std::string& path);
  // A finite number; nullopt (and an error) otherwise.
  std::optional<double> number(const json& value, const std::string& path);
  // A number, or null for free; `ok` false on a type error.
  std::optional<double> number_or_null(const json& value, const std::string& path, bool& ok);
  std::optional<int> integer(const json& value, const std::string& path);
  std::optional<std::string> string(const json& value, const std::string& path);
  std::optional<bool> boolean(const json& value, const std::string& path);

 private:
  std::vector<ValidationError>& errors_;
};

// The "parameters" object of a vehicle (problem and plan files): any VehicleModel value.
void read_vehicle_parameters(Reader& reader, const json& value, const std::string& path,
                             VehicleParameters& parameters);
json vehicle_parameters_json(const VehicleParameters& parameters);

}  // namespace snapplan::planner::json_fields
