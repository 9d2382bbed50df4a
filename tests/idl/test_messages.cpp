// The mapping between the service's DDS types and the planner (idl/messages.h), both ways:
// for every example problem, file → request → problem plans exactly as file → problem
// (coefficients bit for bit), and a plan → reply → plan keeps every coefficient; values the
// types cannot rule out (unknown enumerated values from a newer client, ragged sequences)
// and the file's semantic rules are named with the file's paths.
#include "snapplan/idl/messages.h"
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/keyframe_planner.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace snapplan::idl {
namespace {

using Request = Sample<snapplan_msg_PlanRequest>;
using Reply = Sample<snapplan_msg_PlanReply>;

std::vector<std::filesystem::path> example_problems() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(SNAPPLAN_EXAMPLES_DIR))
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

void expect_same_trajectories(const planner::Plan& a, const planner::Plan& b, const std::string& what) {
  ASSERT_EQ(a.status, b.status) << what;
  ASSERT_EQ(a.vehicles.size(), b.vehicles.size()) << what;
  EXPECT_EQ(a.cost, b.cost) << what;
  for (size_t v = 0; v < a.vehicles.size(); ++v)
    for (int axis = 0; axis < planner::kAxisCount; ++axis) {
      const auto& p = a.vehicles[v].axes[axis];
      const auto& q = b.vehicles[v].axes[axis];
      ASSERT_EQ(p.knots(), q.knots()) << what;
      for (int w = 0; w < p.segment_count(); ++w) EXPECT_EQ(p.coefficients(w), q.coefficients(w)) << what;
    }
}

TEST(Messages, RequestRoundTripPlansBitForBitForEveryExample) {
  const auto files = example_problems();
  ASSERT_GE(files.size(), 8u);
  for (const auto& file : files) {
    const planner::ProblemReadResult read = planner::read_problem_file(file);
    ASSERT_TRUE(read.problem) << file;
    Request request(&snapplan_msg_PlanRequest_desc);
    fill_request(*read.problem, *request);
    const RequestReadResult back = read_request(*request);
    ASSERT_TRUE(back.problem) << file << ": " << planner::to_string(back.errors.at(0));
    const planner::Plan direct = planner::plan_keyframes(*read.problem);
    const planner::Plan through = planner::plan_keyframes(*back.problem);
    expect_same_trajectories(direct, through, file.string());

    Reply reply(&snapplan_msg_PlanReply_desc);
    fill_reply(direct, *reply);
    std::string error;
    const auto plan = read_reply(*reply, error);
    ASSERT_TRUE(plan) << error;
    expect_same_trajectories(direct, *plan, file.string() + " (reply)");
  }
}

// A newer client's enumerated value, a ragged polytope and a semantic error (a keyframe
// time going backwards) are each named with the path a problem file would get.
TEST(Messages, BadRequestsAreNamedWithFilePaths) {
  const planner::ProblemReadResult read =
      planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/obstacles_wall_and_pillar.json");
  ASSERT_TRUE(read.problem);
  auto first_path = [](const RequestReadResult& r) {
    return r.errors.empty() ? std::string() : r.errors.front().path;
  };
  {
    Request request(&snapplan_msg_PlanRequest_desc);
    fill_request(*read.problem, *request);
    request->time.method = 9;
    EXPECT_EQ(first_path(read_request(*request)), "time.method");
  }
  {
    Request request(&snapplan_msg_PlanRequest_desc);
    fill_request(*read.problem, *request);
    request->obstacles._buffer[1].offsets._length = 5;
    EXPECT_EQ(first_path(read_request(*request)), "obstacles[1].polytope");
  }
  {
    Request request(&snapplan_msg_PlanRequest_desc);
    fill_request(*read.problem, *request);
    request->vehicles._buffer[0].keyframes._buffer[1].t = -1.0;
    const RequestReadResult result = read_request(*request);
    ASSERT_FALSE(result.problem);
    bool named = false;
    for (const auto& e : result.errors) named |= e.path == "vehicles[0].keyframes[1].t";
    EXPECT_TRUE(named) << planner::to_string(result.errors.front());
  }
}

}  // namespace
}  // namespace snapplan::idl
