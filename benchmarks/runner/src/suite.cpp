// Suite files (format "snapplan.suite/1", docs/benchmarks.md): a name, a description, the
// runs per case and the cases, each a problem file relative to the suite file with the
// thesis's numbers for it.
#include "snapplan/bench/suite.h"

#include "snapplan/planner/io/problem_file.h"

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <fstream>
#include <set>
#include <stdexcept>

namespace snapplan::bench {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr const char* kSuiteFormat = "snapplan.suite/1";

[[noreturn]] void fail(const fs::path& file, const std::string& path, const std::string& reason) {
  throw std::invalid_argument(file.string() + ": " + path + ": " + reason);
}

// The file's "description", or "" when it has none or is not JSON.
std::string file_description(const fs::path& path) {
  std::ifstream in(path);
  const json root = json::parse(in, nullptr, false);
  if (root.is_object() && root.contains("description") && root["description"].is_string())
    return root["description"].get<std::string>();
  return {};
}

std::string joined(const std::vector<planner::ValidationError>& errors) {
  std::string text;
  for (const planner::ValidationError& error : errors) {
    if (!text.empty()) text += "; ";
    text += planner::to_string(error);
  }
  return text;
}

ThesisFigures read_thesis(const json& node, const fs::path& file, const std::string& path) {
  if (!node.is_object()) fail(file, path, "must be an object");
  ThesisFigures figures;
  auto fields = figures.named();
  for (const auto& [key, value] : node.items()) {
    auto field =
        std::find_if(std::begin(fields), std::end(fields), [&](const auto& f) { return key == f.first; });
    if (field == std::end(fields))
      fail(file, path + "." + key,
           "unknown field (n_q, n_p, n_k, n_b, t1_s, t_opt_s, peak_speed, peak_tilt_deg)");
    if (!value.is_number()) fail(file, path + "." + key, "must be a number");
    *field->second = value.get<double>();
  }
  return figures;
}

BenchCase read_case(const json& node, const fs::path& file, const std::string& path) {
  if (!node.is_object()) fail(file, path, "must be an object");
  for (const auto& [key, value] : node.items())
    if (key != "name" && key != "problem" && key != "figure" && key != "thesis" && key != "feasibility")
      fail(file, path + "." + key, "unknown field (name, problem, figure, thesis, feasibility)");
  if (!node.contains("problem") || !node["problem"].is_string())
    fail(file, path + ".problem", "required: the problem file, relative to the suite file");
  BenchCase bench_case = case_from_file(file.parent_path() / node["problem"].get<std::string>());
  if (node.contains("name")) {
    if (!node["name"].is_string() || node["name"].get<std::string>().empty())
      fail(file, path + ".name", "must be a non-empty string");
    bench_case.name = node["name"].get<std::string>();
  }
  if (node.contains("figure")) {
    if (!node["figure"].is_string()) fail(file, path + ".figure", "must be a string");
    bench_case.figure = node["figure"].get<std::string>();
  }
  if (node.contains("thesis")) bench_case.thesis = read_thesis(node["thesis"], file, path + ".thesis");
  if (node.contains("feasibility")) {
    if (!node["feasibility"].is_boolean()) fail(file, path + ".feasibility", "must be true or false");
    bench_case.feasibility = node["feasibility"].get<bool>();
  }
  return bench_case;
}

Suite read_suite_file(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file.string() + ": cannot read the suite file");
  const json root = json::parse(in, nullptr, false);
  if (root.is_discarded()) throw std::invalid_argument(file.string() + ": not valid JSON");
  if (!root.is_object()) fail(file, "(root)", "must be an object");
  for (const auto& [key, value] : root.items())
    if (key != "format" && key != "name" && key != "description" && key != "runs" && key != "cases")
      fail(file, key, "unknown field (format, name, description, runs, cases)");
  if (!root.contains("format") || root["format"] != kSuiteFormat)
    fail(file, "format", std::string("must be \"") + kSuiteFormat + "\"");
  Suite suite;
  suite.name = root.contains("name") && root["name"].is_string() ? root["name"].get<std::string>()
                                                                 : file.parent_path().filename().string();
  if (root.contains("description") && root["description"].is_string())
    suite.description = root["description"].get<std::string>();
  if (root.contains("runs")) {
    if (!root["runs"].is_number_integer() || root["runs"].get<int>() < 1 || root["runs"].get<int>() > 1000)
      fail(file, "runs", "must be an integer from 1 to 1000");
    suite.runs = root["runs"].get<int>();
  }
  if (!root.contains("cases") || !root["cases"].is_array() || root["cases"].empty())
    fail(file, "cases", "required: a non-empty array");
  for (size_t c = 0; c < root["cases"].size(); ++c)
    suite.cases.push_back(read_case(root["cases"][c], file, "cases[" + std::to_string(c) + "]"));
  return suite;
}

// A folder: its suite.json, else each problem file in it (sorted) as a case.
Suite read_folder(const fs::path& folder) {
  if (fs::exists(folder / "suite.json")) return read_suite_file(folder / "suite.json");
  Suite suite;
  suite.name = folder.filename().string();
  std::vector<fs::path> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder))
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  if (files.empty())
    throw std::invalid_argument(folder.string() + ": no suite.json and no *.json problem files");
  for (const fs::path& file : files) suite.cases.push_back(case_from_file(file));
  return suite;
}

Suite read_spec(const std::string& spec) {
  const fs::path path(spec);
  if (fs::is_directory(path)) return read_folder(path);
  if (fs::is_regular_file(path)) {
    std::ifstream in(path);
    const json root = json::parse(in, nullptr, false);
    if (root.is_object() && root.contains("format") && root["format"] == kSuiteFormat)
      return read_suite_file(path);
    Suite suite;
    suite.name = path.stem().string();
    suite.cases.push_back(case_from_file(path));
    return suite;
  }
  if (spec.find('/') == std::string::npos && fs::is_directory(shipped_suites_folder() / spec))
    return read_folder(shipped_suites_folder() / spec);
  throw std::invalid_argument(spec + ": neither a shipped suite (in " + shipped_suites_folder().string() +
                              "), a suite file, a folder nor a problem file");
}

}  // namespace

std::array<std::pair<const char*, std::optional<double>*>, 8> ThesisFigures::named() {
  return {{{"n_q", &n_q},
           {"n_p", &n_p},
           {"n_k", &n_k},
           {"n_b", &n_b},
           {"t1_s", &t1_s},
           {"t_opt_s", &t_opt_s},
           {"peak_speed", &peak_speed},
           {"peak_tilt_deg", &peak_tilt_deg}}};
}

bool ThesisFigures::any() const {
  return n_q || n_p || n_k || n_b || t1_s || t_opt_s || peak_speed || peak_tilt_deg;
}

fs::path shipped_suites_folder() {
  if (const char* folder = std::getenv("SNAPPLAN_SUITES"); folder != nullptr && *folder != '\0')
    return folder;
  // An installed snapplan-bench finds its suites at <prefix>/share/snapplan/suites, beside
  // <prefix>/bin; a build tree uses the source folder.
  std::error_code error;
  const fs::path installed =
      fs::read_symlink("/proc/self/exe", error).parent_path().parent_path() / "share" / "snapplan" / "suites";
  if (!error && fs::is_directory(installed)) return installed;
  return SNAPPLAN_SUITES_DIR;
}

BenchCase case_from_file(const fs::path& path) {
  BenchCase bench_case;
  bench_case.name = path.stem().string();
  bench_case.source = path;
  if (!fs::is_regular_file(path)) {
    bench_case.error = "missing problem file " + path.string();
    return bench_case;
  }
  bench_case.description = file_description(path);
  planner::ProblemReadResult read = planner::read_problem_file(path);
  if (read.problem)
    bench_case.problem = std::move(read.problem);
  else
    bench_case.error = "invalid problem: " + joined(read.errors);
  return bench_case;
}

Suite load_suite(const std::vector<std::string>& specs) {
  if (specs.empty()) throw std::invalid_argument("no suite given");
  Suite suite = read_spec(specs.front());
  for (size_t s = 1; s < specs.size(); ++s) {
    Suite more = read_spec(specs[s]);
    for (BenchCase& bench_case : more.cases) suite.cases.push_back(std::move(bench_case));
  }
  if (specs.size() > 1) suite.name = "files";
  // Names identify cases in comparisons: make repeated ones unique (a.json in two folders).
  std::set<std::string> seen;
  for (BenchCase& bench_case : suite.cases) {
    std::string name = bench_case.name;
    for (int n = 2; !seen.insert(name).second; ++n) name = bench_case.name + "#" + std::to_string(n);
    bench_case.name = name;
  }
  return suite;
}

}  // namespace snapplan::bench
