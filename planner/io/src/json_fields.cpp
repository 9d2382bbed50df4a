#include "json_fields.h"

#include <array>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace snapplan::planner::json_fields {

std::string member_path(const std::string& path, std::string_view name) {
  return path.empty() ? std::string(name) : path + "." + std::string(name);
}

std::string index_path(const std::string& path, size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

std::optional<std::string> read_file_text(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return std::nullopt;
  std::ostringstream text;
  text << file.rdbuf();
  if (file.bad()) return std::nullopt;
  return text.str();
}

namespace {

// Tracks where the parser is, to name duplicate keys by path (nlohmann keeps the last
// value of a repeated key without a word, which would lose what the user wrote).
struct Frame {
  bool is_object;
  std::set<std::string> keys;
  std::string key;   // current member, objects
  size_t index = 0;  // current element, arrays
};

std::string frames_path(const std::vector<Frame>& frames, size_t depth) {
  std::string path;
  for (size_t i = 0; i < depth; ++i)
    path = frames[i].is_object ? member_path(path, frames[i].key) : index_path(path, frames[i].index);
  return path;
}

// A SAX pass that only finds repeated keys (no document is built): the DOM parser with a
// callback, which did this before, scans the enclosing array at every object's end — O(n²)
// in a file's keyframes (10⁵ keyframes took 6.8 s to read).
class DuplicateKeys : public nlohmann::json_sax<json> {
 public:
  explicit DuplicateKeys(std::vector<ValidationError>& errors) : errors_(errors) {}

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override {
    frames_.push_back({true, {}, {}, 0});
    return true;
  }
  bool key(string_t& key) override {
    if (!frames_.back().keys.insert(key).second)
      errors_.push_back({member_path(frames_path(frames_, frames_.size() - 1), key),
                         "duplicate key: each field may be given once"});
    frames_.back().key = key;
    return true;
  }
  bool end_object() override { return end(); }
  bool start_array(std::size_t) override {
    frames_.push_back({false, {}, {}, 0});
    return true;
  }
  bool end_array() override { return end(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;  // the DOM parse reports it, with its position
  }

 private:
  bool value() {
    if (!frames_.empty() && !frames_.back().is_object) ++frames_.back().index;
    return true;
  }
  bool end() {
    frames_.pop_back();
    return value();
  }

  std::vector<ValidationError>& errors_;
  std::vector<Frame> frames_;
};

}  // namespace

std::optional<json> parse_strict(std::string_view text, std::vector<ValidationError>& errors) {
  const size_t errors_before = errors.size();
  try {
    json document = json::parse(text.begin(), text.end());
    DuplicateKeys duplicates(errors);
    json::sax_parse(text.begin(), text.end(), &duplicates);
    if (errors.size() != errors_before) return std::nullopt;
    return document;
  } catch (const json::exception& e) {
    errors.push_back({"", std::string("not valid JSON: ") + e.what()});
    return std::nullopt;
  }
}

bool Reader::object(const json& value, const std::string& path, std::span<const std::string_view> known) {
  if (!value.is_object()) {
    error(path, std::string("must be an object, got ") + value.type_name());
    return false;
  }
  bool ok = true;
  for (const auto& [key, member] : value.items()) {
    bool found = false;
    for (auto name : known) found = found || key == name;
    if (!found) {
      std::string list;
      for (auto name : known) list += (list.empty() ? "" : ", ") + std::string(name);
      error(member_path(path, key), "unknown field (known here: " + list + ")");
      ok = false;
    }
  }
  return ok;
}

bool Reader::array(const json& value, const std::string& path) {
  if (value.is_array()) return true;
  error(path, std::string("must be an array, got ") + value.type_name());
  return false;
}

std::optional<double> Reader::number(const json& value, const std::string& path) {
  if (!value.is_number()) {
    error(path, std::string("must be a number, got ") + value.type_name());
    return std::nullopt;
  }
  const double number = value.get<double>();
  if (!std::isfinite(number)) {
    error(path, "must be finite");
    return std::nullopt;
  }
  return number;
}

std::optional<double> Reader::number_or_null(const json& value, const std::string& path, bool& ok) {
  if (value.is_null()) return std::nullopt;
  auto number = this->number(value, path);
  ok = ok && number.has_value();
  return number;
}

std::optional<int> Reader::integer(const json& value, const std::string& path) {
  const auto number = this->number(value, path);
  if (!number) return std::nullopt;
  if (std::floor(*number) != *number || std::abs(*number) > 1e9) {
    error(path, "must be an integer");
    return std::nullopt;
  }
  return static_cast<int>(*number);
}

std::optional<std::string> Reader::string(const json& value, const std::string& path) {
  if (value.is_string()) return value.get<std::string>();
  error(path, std::string("must be a string, got ") + value.type_name());
  return std::nullopt;
}

std::optional<bool> Reader::boolean(const json& value, const std::string& path) {
  if (value.is_boolean()) return value.get<bool>();
  error(path, std::string("must be true or false, got ") + value.type_name());
  return std::nullopt;
}

namespace {

// The scalar fields of "parameters", by file name (for VehicleParameters or a const one).
template <class Parameters>
auto numeric_parameters(Parameters& p) {
  using Field = decltype(&p.mass);
  return std::array<std::pair<const char*, Field>, 10>{{{"mass", &p.mass},
                                                        {"arm_length", &p.arm_length},
                                                        {"thrust_coefficient", &p.thrust_coefficient},
                                                        {"moment_coefficient", &p.moment_coefficient},
                                                        {"motor_gain", &p.motor_gain},
                                                        {"min_rotor_speed", &p.min_rotor_speed},
                                                        {"max_rotor_speed", &p.max_rotor_speed},
                                                        {"max_tilt", &p.max_tilt},
                                                        {"max_body_rate_xy", &p.max_body_rate_xy},
                                                        {"max_yaw_rate", &p.max_yaw_rate}}};
}

}  // namespace

void read_vehicle_parameters(Reader& reader, const json& value, const std::string& path,
                             VehicleParameters& parameters) {
  const auto numbers = numeric_parameters(parameters);
  if (!reader.object(
          value, path,
          {"mass", "arm_length", "thrust_coefficient", "moment_coefficient", "motor_gain", "min_rotor_speed",
           "max_rotor_speed", "max_tilt", "max_body_rate_xy", "max_yaw_rate", "inertia", "collision_box"}))
    return;
  for (const auto& [name, target] : numbers)
    if (value.contains(name))
      if (auto number = reader.number(value[name], member_path(path, name))) *target = *number;
  if (value.contains("collision_box")) {
    const json& box = value["collision_box"];
    const std::string where = member_path(path, "collision_box");
    if (!box.is_array() || box.size() != 3) {
      reader.error(where, "must be an array of 3 numbers (l_x, l_y, l_z in m)");
    } else {
      std::array<double, 3> lengths{};
      bool ok = true;
      for (int a = 0; a < 3; ++a)
        if (auto number = reader.number(box[a], index_path(where, a)))
          lengths[a] = *number;
        else
          ok = false;
      if (ok) parameters.collision_box = lengths;
    }
  }
  if (value.contains("inertia")) {
    // [I_xx, I_yy, I_zz] (principal axes) or a 3 × 3 matrix, kg m².
    const json& inertia = value["inertia"];
    const std::string where = member_path(path, "inertia");
    std::array<double, 9> matrix{};
    bool ok = inertia.is_array() && (inertia.size() == 3);
    if (ok && inertia[0].is_array()) {
      for (int row = 0; row < 3 && ok; ++row) {
        ok = inertia[row].is_array() && inertia[row].size() == 3;
        for (int col = 0; col < 3 && ok; ++col)
          if (auto number = reader.number(inertia[row][col], index_path(index_path(where, row), col)))
            matrix[3 * row + col] = *number;
          else
            ok = false;
      }
    } else if (ok) {
      for (int a = 0; a < 3 && ok; ++a)
        if (auto number = reader.number(inertia[a], index_path(where, a)))
          matrix[4 * a] = *number;
        else
          ok = false;
    }
    if (ok)
      parameters.inertia = matrix;
    else
      reader.error(where, "must be [I_xx, I_yy, I_zz] or a 3 x 3 matrix of numbers (kg m^2)");
  }
}

json vehicle_parameters_json(const VehicleParameters& parameters) {
  json out = json::object();
  const auto numbers = numeric_parameters(parameters);
  for (const auto& [name, value] : numbers)
    if (*value) out[name] = **value;
  if (parameters.collision_box) out["collision_box"] = *parameters.collision_box;
  if (const auto& m = parameters.inertia)
    out["inertia"] = {{(*m)[0], (*m)[1], (*m)[2]}, {(*m)[3], (*m)[4], (*m)[5]}, {(*m)[6], (*m)[7], (*m)[8]}};
  return out;
}

}  // namespace snapplan::planner::json_fields
