#pragma once
// Internal: field tables for the file formats. Each type's fields are named once, in a
// `describe(table, value)` function that both the writer and the reader walk (and the list
// of a type's known keys is taken from the same walk), so a field cannot be written under
// one name and read under another, or forgotten by one side:
//
//   template <class Table, class Report> void describe(Table& t, Report& r) {
//     t.required("samples", r.samples);           // written; missing on read: an error
//     t.optional("minimum_time_scale", r.scale);  // std::optional: written when set, read when present
//   }
//
// Kinds of field:
//   required(name, v)         always written; an error when missing on read
//   lenient(name, v)          always written; read when present (older or hand-made files)
//   optional(name, opt)       a std::optional: written when set; read when present
//   written_if(c, name, v)    written when c holds; read when present
//   required_if(c, name, v)   written when c holds; required on read when c holds (c read before)
//   choice(name, flag, a, b)  a flag written as the name a (true) or b (false), required
// A FieldReader in Presence::kDefaults mode reads every field as lenient: problem files,
// whose every field has a default, share the tables of the types that plan files require.
// Values: numbers, integers, booleans, strings, vectors of them, enums (EnumNames below),
// and any type with a describe() (written as a nested object, read with its own known keys).
#include "json_fields.h"

#include <array>
#include <cmath>
#include <concepts>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace snapplan::planner::field_table {

using json_fields::index_path;
using json_fields::json;
using json_fields::member_path;
using json_fields::Reader;

// An enum's file names: `values` lists every value once, to_string names it. A
// specialisation per enum that travels: template <> struct EnumNames<E> { static constexpr
// std::array values = {...}; static constexpr const char* what = "status"; };
template <class E>
struct EnumNames;

template <class E>
concept FileEnum = std::is_enum_v<E> && requires {
  EnumNames<E>::values;
};

// `S` is T or const T: describe() functions take both (the writer walks const values).
template <class S, class T>
concept Of = std::same_as<std::remove_const_t<S>, T>;

// Collects the names a describe() walk visits: the type's known keys.
class KeyList {
 public:
  template <class T>
  void required(std::string_view name, const T&) {
    names.push_back(name);
  }
  template <class T>
  void lenient(std::string_view name, const T&) {
    names.push_back(name);
  }
  template <class T>
  void optional(std::string_view name, const T&) {
    names.push_back(name);
  }
  template <class T>
  void written_if(bool, std::string_view name, const T&) {
    names.push_back(name);
  }
  template <class T>
  void required_if(bool, std::string_view name, const T&) {
    names.push_back(name);
  }
  void choice(std::string_view name, bool, std::string_view, std::string_view) { names.push_back(name); }
  std::vector<std::string_view> names;
};

template <class T>
std::vector<std::string_view> known_keys() {
  KeyList keys;
  T value{};
  describe(keys, value);
  return keys.names;
}

// Writes the fields into a JSON object.
class Writer {
 public:
  explicit Writer(json& out) : out_(out) {}
  template <class T>
  void required(std::string_view name, const T& value) {
    out_[std::string(name)] = to_json(value);
  }
  template <class T>
  void lenient(std::string_view name, const T& value) {
    required(name, value);
  }
  template <class T>
  void optional(std::string_view name, const std::optional<T>& value) {
    if (value) required(name, *value);
  }
  template <class T>
  void written_if(bool condition, std::string_view name, const T& value) {
    if (condition) required(name, value);
  }
  template <class T>
  void required_if(bool condition, std::string_view name, const T& value) {
    if (condition) required(name, value);
  }
  // A flag written as one of two names (required).
  void choice(std::string_view name, bool flag, std::string_view if_true, std::string_view if_false) {
    out_[std::string(name)] = std::string(flag ? if_true : if_false);
  }

  static json to_json(double value) { return value; }
  static json to_json(const std::array<double, 3>& value) { return value; }
  static json to_json(int value) { return value; }
  static json to_json(long value) { return value; }
  static json to_json(bool value) { return value; }
  static json to_json(const std::string& value) { return value; }
  template <FileEnum E>
  static json to_json(E value) {
    return std::string(to_string(value));
  }
  template <class T>
  static json to_json(const std::vector<T>& values) {
    json out = json::array();
    for (const T& value : values) out.push_back(to_json(value));
    return out;
  }
  template <class T>
  requires(!std::is_arithmetic_v<T> && !std::is_enum_v<T>) static json to_json(const T& value) {
    json out = json::object();
    Writer writer(out);
    describe(writer, value);
    return out;
  }

 private:
  json& out_;
};

template <class T>
json to_json(const T& value) {
  return Writer::to_json(value);
}

enum class Presence {
  kAsDescribed,  // required fields must be there
  kDefaults,     // every field may be absent and keeps its default (problem files)
};

// Reads the fields of a JSON object that has been checked for unknown keys.
class FieldReader {
 public:
  FieldReader(Reader& reader, const json& object, std::string path,
              Presence presence = Presence::kAsDescribed)
      : reader_(reader), object_(object), path_(std::move(path)), presence_(presence) {}
  template <class T>
  void required(std::string_view name, T& target) {
    if (const json* value = member(name))
      read(reader_, *value, member_path(path_, name), target, presence_);
    else if (presence_ == Presence::kAsDescribed)
      reader_.error(member_path(path_, name), "required field is missing");
  }
  template <class T>
  void lenient(std::string_view name, T& target) {
    if (const json* value = member(name)) read(reader_, *value, member_path(path_, name), target, presence_);
  }
  template <class T>
  void optional(std::string_view name, std::optional<T>& target) {
    if (const json* value = member(name))
      read(reader_, *value, member_path(path_, name), target.emplace(), presence_);
  }
  template <class T>
  void written_if(bool, std::string_view name, T& target) {
    lenient(name, target);
  }
  template <class T>
  void required_if(bool condition, std::string_view name, T& target) {
    if (condition) required(name, target);
  }
  void choice(std::string_view name, bool& flag, std::string_view if_true, std::string_view if_false) {
    std::string text;
    required(name, text);
    if (text.empty() && !member(name)) return;  // absent: an error already, or the default
    if (text == if_true || text == if_false)
      flag = text == if_true;
    else if (!text.empty())
      reader_.error(member_path(path_, name),
                    "must be \"" + std::string(if_false) + "\" or \"" + std::string(if_true) + "\"");
  }

  static void read(Reader& reader, const json& value, const std::string& path, double& target,
                   Presence = {}) {
    if (auto number = reader.number(value, path)) target = *number;
  }
  static void read(Reader& reader, const json& value, const std::string& path, std::array<double, 3>& target,
                   Presence = {}) {
    if (!value.is_array() || value.size() != 3) {
      reader.error(path, "must be an array of 3 numbers (x, y, z)");
      return;
    }
    for (int a = 0; a < 3; ++a)
      if (auto number = reader.number(value[a], index_path(path, a))) target[a] = *number;
  }
  static void read(Reader& reader, const json& value, const std::string& path, int& target, Presence = {}) {
    if (auto number = reader.integer(value, path)) target = *number;
  }
  static void read(Reader& reader, const json& value, const std::string& path, long& target, Presence = {}) {
    const auto number = reader.number(value, path);
    if (!number) return;
    if (std::floor(*number) != *number || std::abs(*number) > 9e15)
      reader.error(path, "must be an integer");
    else
      target = static_cast<long>(*number);
  }
  static void read(Reader& reader, const json& value, const std::string& path, bool& target, Presence = {}) {
    if (auto flag = reader.boolean(value, path)) target = *flag;
  }
  static void read(Reader& reader, const json& value, const std::string& path, std::string& target,
                   Presence = {}) {
    if (auto text = reader.string(value, path)) target = *text;
  }
  template <FileEnum E>
  static void read(Reader& reader, const json& value, const std::string& path, E& target, Presence = {}) {
    const auto text = reader.string(value, path);
    if (!text) return;
    for (E candidate : EnumNames<E>::values)
      if (*text == to_string(candidate)) {
        target = candidate;
        return;
      }
    std::string known;
    for (E candidate : EnumNames<E>::values)
      known += (known.empty() ? "" : ", ") + std::string(to_string(candidate));
    reader.error(path,
                 "unknown " + std::string(EnumNames<E>::what) + " \"" + *text + "\" (known: " + known + ")");
  }
  template <class T>
  static void read(Reader& reader, const json& value, const std::string& path, std::vector<T>& target,
                   Presence presence = {}) {
    if (!reader.array(value, path)) return;
    for (size_t i = 0; i < value.size(); ++i)
      read(reader, value[i], index_path(path, i), target.emplace_back(), presence);
  }
  template <class T>
  requires(!std::is_arithmetic_v<T> &&
           !std::is_enum_v<T>) static void read(Reader& reader, const json& value, const std::string& path,
                                                T& target, Presence presence = {}) {
    static const std::vector<std::string_view> keys = known_keys<T>();
    if (!reader.object(value, path, keys)) return;
    FieldReader fields(reader, value, path, presence);
    describe(fields, target);
  }

 private:
  const json* member(std::string_view name) const {
    const auto found = object_.find(std::string(name));
    return found == object_.end() ? nullptr : &*found;
  }

  Reader& reader_;
  const json& object_;
  std::string path_;
  Presence presence_;
};

template <class T>
void read(Reader& reader, const json& value, const std::string& path, T& target,
          Presence presence = Presence::kAsDescribed) {
  FieldReader::read(reader, value, path, target, presence);
}

}  // namespace snapplan::planner::field_table
