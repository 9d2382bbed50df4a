// Validation of in-memory problems (model/validation.h): the semantic rules, with every
// error named by its JSON path, as for a file.
#include "snapplan/planner/model/validation.h"

#include "snapplan/planner/io/problem_file.h"

#include "test_problems.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace snapplan::planner {
namespace {

using test_problems::kGood;
using test_problems::with_vehicles;

// In-memory problems get the same semantic checks, including non-finite numbers.
TEST(ProblemValidation, NonFiniteValuesInCode) {
  ProblemReadResult read = read_problem_text(kGood);
  ASSERT_TRUE(read.problem);
  Problem problem = *read.problem;
  problem.vehicles[0].keyframes[1].fixed[2][1] = std::nan("");
  problem.vehicles[0].keyframes[2].time = INFINITY;
  const auto errors = validate(problem);
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors[0].path, "vehicles[0].keyframes[1]");
  EXPECT_NE(errors[0].reason.find("not finite"), std::string::npos) << errors[0].reason;
  EXPECT_EQ(errors[1].path, "vehicles[0].keyframes[2].t");
}

// A segment just below the minimum duration (1 + 1e-6 − 1 is 9.99999999918e-07 in doubles)
// says by how much: at the stream's default 6 digits it read "lasts 1e-06 s, less than the
// minimum 1e-06 s".
TEST(ProblemValidation, ASegmentJustBelowTheMinimumShowsItsDuration) {
  ProblemReadResult read = read_problem_text(kGood);
  ASSERT_TRUE(read.problem);
  Problem problem = *read.problem;
  auto& keyframes = problem.vehicles[0].keyframes;
  keyframes[2].time = keyframes[1].time + (1.0 + kMinSegmentDuration - 1.0);
  const auto errors = validate(problem);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors[0].path, "vehicles[0].keyframes[2].t");
  EXPECT_NE(errors[0].reason.find("lasts 9.99999999"), std::string::npos) << errors[0].reason;
}

TEST(ProblemValidation, ReportsEveryErrorNotJustTheFirst) {
  const auto read = read_problem_text(with_vehicles(
      R"([{"id": "", "model": "nope", "keyframes": [{"t": 0, "position": [0,0,1]}]}, {"id": "b", "keyframes": []}])"));
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"vehicles[0].id", "must be a string of 1 to 256 characters, got 0"},
      {"vehicles[0].model", "unknown vehicle model \"nope\" (known: hummingbird, kquad65, kquad1000)"},
      {"vehicles[0].keyframes", "needs at least two keyframes, got 1"},
      {"vehicles[1].keyframes", "needs at least two keyframes, got 0"}};
  ASSERT_EQ(read.errors.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(read.errors[i].path, expected[i].first);
    EXPECT_EQ(read.errors[i].reason, expected[i].second);
  }
}

// Ids travel in every plan, reply and log line: one over kMaxIdLength is named (a 10 MB id was
// accepted before), one at it is valid.
TEST(ProblemValidation, IdsAreBoundedInLength) {
  ProblemReadResult read = read_problem_text(kGood);
  ASSERT_TRUE(read.problem);
  Problem problem = *read.problem;
  problem.vehicles[0].id = std::string(kMaxIdLength, 'q');
  EXPECT_TRUE(validate(problem).empty());
  problem.vehicles[0].id += 'q';
  const auto errors = validate(problem);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].path, "vehicles[0].id");
  EXPECT_EQ(errors[0].reason, "must be a string of 1 to 256 characters, got 257");
}

// A continuous constraint holds at the segment's keyframes too: a keyframe fixed outside its
// polytope, or fixing a velocity outside its bound, is named; with "samples" (strictly inside
// the segment) the same problem is valid.
TEST(ProblemValidation, ContinuousConstraintsExcludingTheirOwnKeyframes) {
  const std::string vehicle = R"([{"id": "q", "keyframes": [
      {"t": 0, "position": [0, 0, 1]},
      {"t": 1, "position": [1, 0, 1], "velocity": [2.5, null, null]},
      {"t": 2, "position": [2, 0, 1]}],
    "polytopes": [{"segment": 1, "A": [[1, 0, 0]], "b": [1.5], "guarantee": "GUARANTEE"}],
    "bounds": [{"derivative": "velocity", "max": [2, null, null], "segments": [0], "guarantee": "GUARANTEE"}]}])";
  auto with_guarantee = [&](const std::string& guarantee) {
    std::string text = vehicle;
    for (size_t at; (at = text.find("GUARANTEE")) != std::string::npos;) text.replace(at, 9, guarantee);
    return read_problem_text(with_vehicles(text));
  };
  const auto continuous = with_guarantee("continuous");
  ASSERT_EQ(continuous.errors.size(), 2u) << to_string(continuous.errors.front());
  EXPECT_EQ(continuous.errors[0].path, "vehicles[0].polytopes[0]");
  EXPECT_NE(continuous.errors[0].reason.find("keyframe 2 lies outside face 0 by 0.5"), std::string::npos)
      << continuous.errors[0].reason;
  EXPECT_EQ(continuous.errors[1].path, "vehicles[0].bounds[0]");
  EXPECT_NE(continuous.errors[1].reason.find("keyframe 1 fixes velocity x = 2.5"), std::string::npos)
      << continuous.errors[1].reason;
  EXPECT_TRUE(with_guarantee("samples").problem);
  const auto unknown = with_guarantee("always");
  ASSERT_FALSE(unknown.errors.empty());
  EXPECT_EQ(unknown.errors[0].path, "vehicles[0].polytopes[0].guarantee");
}

}  // namespace
}  // namespace snapplan::planner
