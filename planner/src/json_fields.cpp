#include "json_fields.h"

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

}  // namespace

std::optional<json> parse_strict(std::string_view text, std::vector<ValidationError>& errors) {
  std::vector<Frame> frames;
  const size_t errors_before = errors.size();
  auto element_done = [&frames]() {
    if (!frames.empty() && !frames.back().is_object) ++frames.back().index;
  };
  json::parser_callback_t callback = [&](int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start: frames.push_back({true, {}, {}, 0}); break;
      case json::parse_event_t::array_start: frames.push_back({false, {}, {}, 0}); break;
      case json::parse_event_t::key: {
        const std::string key = parsed.get<std::string>();
        if (!frames.back().keys.insert(key).second)
          errors.push_back({member_path(frames_path(frames, frames.size() - 1), key),
                            "duplicate key: each field may be given once"});
        frames.back().key = key;
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        frames.pop_back();
        element_done();
        break;
      case json::parse_event_t::value: element_done(); break;
    }
    return true;
  };
  try {
    json document = json::parse(text.begin(), text.end(), callback);
    if (errors.size() != errors_before) return std::nullopt;
    return document;
  } catch (const json::exception& e) {
    errors.push_back({"", std::string("not valid JSON: ") + e.what()});
    return std::nullopt;
  }
}

bool Reader::object(const json& value, const std::string& path,
                    std::initializer_list<std::string_view> known) {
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

}  // namespace snapplan::planner::json_fields
