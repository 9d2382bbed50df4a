// Loading suites: the shipped thesis suite, a suite whose cases are missing or invalid (they
// stay as rows), malformed suite files (refused, naming the field), and the generated
// scaling families (valid problems of the stated size).
#include "snapplan/bench/scaling.h"
#include "snapplan/bench/suite.h"

#include "snapplan/planner/io/problem_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

namespace snapplan::bench {
namespace {

namespace fs = std::filesystem;

fs::path temporary_folder(const std::string& name) {
  const fs::path folder =
      fs::temp_directory_path() / ("snapplan_suite_" + name + "_" + std::to_string(getpid()));
  fs::create_directories(folder);
  return folder;
}

void write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

TEST(LoadSuite, TheShippedThesisSuiteHasTheTableSevenOneRows) {
  const Suite suite = load_suite({"thesis"});
  EXPECT_EQ(suite.name, "thesis");
  EXPECT_EQ(suite.runs, 5);
  int table_rows = 0;
  for (const BenchCase& c : suite.cases) {
    EXPECT_TRUE(c.problem.has_value()) << c.name << ": " << c.error;
    EXPECT_FALSE(c.figure.empty()) << c.name;
    if (c.thesis.t_opt_s) ++table_rows;
  }
  EXPECT_EQ(table_rows, 5);  // Fig. 7.2(b), 7.5, 7.3, 7.7(a), 7.7(b)
}

TEST(LoadSuite, MissingAndInvalidProblemsStayAsCasesWithTheirReason) {
  const fs::path folder = temporary_folder("bad_cases");
  write(folder / "invalid.json", R"({"format": "snapplan.problem/1", "vehicles": [{"id": "q", "model": "nope",
        "keyframes": [{"t": 0, "position": [0, 0, 1]}, {"t": 1, "position": [1, 0, 1]}]}]})");
  write(folder / "suite.json", R"({"format": "snapplan.suite/1", "name": "bad", "runs": 2, "cases": [
        {"problem": "absent.json"}, {"problem": "invalid.json", "name": "broken"}]})");
  const Suite suite = load_suite({folder.string()});
  EXPECT_EQ(suite.name, "bad");
  EXPECT_EQ(suite.runs, 2);
  ASSERT_EQ(suite.cases.size(), 2u);
  EXPECT_EQ(suite.cases[0].name, "absent");
  EXPECT_FALSE(suite.cases[0].problem);
  EXPECT_NE(suite.cases[0].error.find("missing problem file"), std::string::npos) << suite.cases[0].error;
  EXPECT_EQ(suite.cases[1].name, "broken");
  EXPECT_FALSE(suite.cases[1].problem);
  EXPECT_NE(suite.cases[1].error.find("vehicles[0].model"), std::string::npos) << suite.cases[1].error;
  fs::remove_all(folder);
}

TEST(LoadSuite, MalformedSuiteFilesAreRefusedNamingTheField) {
  const fs::path folder = temporary_folder("malformed");
  const std::pair<const char*, const char*> cases[] = {
      {R"({"format": "snapplan.suite/1", "cases": [{"problem": "a.json", "thesis": {"n_x": 3}}]})",
       "cases[0].thesis.n_x"},
      {R"({"format": "snapplan.suite/1", "cases": [{"file": "a.json"}]})", "cases[0].file"},
      {R"({"format": "snapplan.suite/1", "runs": 0, "cases": [{"problem": "a.json"}]})", "runs"},
      {R"({"format": "snapplan.suite/1", "cases": []})", "cases"},
      {R"({"format": "snapplan.suite/1", "cases": [{"problem": "a.json", "thesis": {"n_b": "many"}}]})",
       "cases[0].thesis.n_b"}};
  for (const auto& [text, field] : cases) {
    write(folder / "suite.json", text);
    try {
      load_suite({folder.string()});
      ADD_FAILURE() << "accepted " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string(": ") + field + ": "), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(load_suite({(folder / "nothing_here.json").string()}), std::invalid_argument);
  fs::remove_all(folder);
}

TEST(LoadSuite, ProblemFilesFromTwoFoldersGetUniqueNames) {
  const fs::path a = temporary_folder("a"), b = temporary_folder("b");
  const std::string problem = R"({"format": "snapplan.problem/1", "vehicles": [{"id": "q",
        "keyframes": [{"t": 0, "position": [0, 0, 1]}, {"t": 1, "position": [1, 0, 1]}]}]})";
  write(a / "same.json", problem);
  write(b / "same.json", problem);
  const Suite suite = load_suite({(a / "same.json").string(), b.string()});
  ASSERT_EQ(suite.cases.size(), 2u);
  EXPECT_EQ(suite.cases[0].name, "same");
  EXPECT_EQ(suite.cases[1].name, "same#2");
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(ScalingSuite, FamiliesAreValidProblemsOfTheirSize) {
  const Suite suite = scaling_suite(7, 40);
  int families = 0;
  for (const BenchCase& c : suite.cases) {
    ASSERT_TRUE(c.problem) << c.name;
    EXPECT_LE(c.size, 40);
    const planner::Problem& p = *c.problem;
    if (c.family == "chain" || c.family == "corridor") {
      EXPECT_EQ(p.vehicles[0].keyframes.size(), static_cast<size_t>(c.size) + 1);
      EXPECT_EQ(p.vehicles[0].corridors.size(), c.family == "corridor" ? static_cast<size_t>(c.size) : 0u);
    } else if (c.family == "boxes") {
      EXPECT_EQ(p.obstacles.size(), static_cast<size_t>(c.size));
    } else {
      EXPECT_EQ(c.family, "team");
      EXPECT_EQ(p.vehicles.size(), static_cast<size_t>(c.size));
    }
    families += c.size == 2 ? 1 : 0;
  }
  EXPECT_EQ(families, 4);  // every family has size 2 (boxes: 2 boxes)
  // The seed decides the problem: the same seed, the same text; another, another.
  EXPECT_EQ(keyframe_chain_text(10, 3), keyframe_chain_text(10, 3));
  EXPECT_NE(keyframe_chain_text(10, 3), keyframe_chain_text(10, 4));
}

}  // namespace
}  // namespace snapplan::bench
