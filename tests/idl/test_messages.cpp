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
    std::string why;
    EXPECT_TRUE(plan_answers(*request, *plan, why)) << file << ": " << why;
  }
}

// A client takes a final reply only when its plan answers the request: another problem's
// plan (two segments for the seven of three_hoops), another vehicle's, or one vehicle for
// two are not; a reply without vehicles (an error, a timeout) answers any request.
TEST(Messages, APlanAnswersOnlyItsOwnRequest) {
  const planner::Problem hoops =
      *planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_hoops.json").problem;
  const planner::Problem two =
      *planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/two_vehicles.json").problem;
  Request request(&snapplan_msg_PlanRequest_desc);
  fill_request(hoops, *request);
  planner::Problem short_hoops = hoops;
  short_hoops.vehicles[0].keyframes.resize(3);
  short_hoops.vehicles[0].corridors.clear();  // they name later segments
  short_hoops.vehicles[0].polytopes.clear();
  short_hoops.vehicles[0].bounds.clear();
  std::string why;
  planner::Plan plan = planner::plan_keyframes(short_hoops);
  ASSERT_TRUE(plan.ok()) << plan.message;
  EXPECT_FALSE(plan_answers(*request, plan, why));
  EXPECT_NE(why.find("2 segment(s) in the plan, 7 in the request"), std::string::npos) << why;
  plan = planner::plan_keyframes(hoops);
  EXPECT_TRUE(plan_answers(*request, plan, why)) << why;
  plan.vehicles[0].id = "other";
  EXPECT_FALSE(plan_answers(*request, plan, why));
  EXPECT_NE(why.find("\"other\" in the plan"), std::string::npos) << why;
  Request two_vehicles(&snapplan_msg_PlanRequest_desc);
  fill_request(two, *two_vehicles);
  EXPECT_FALSE(plan_answers(*two_vehicles, plan, why));
  EXPECT_NE(why.find("1 vehicle(s), the request 2"), std::string::npos) << why;
  plan.vehicles.clear();
  EXPECT_TRUE(plan_answers(*two_vehicles, plan, why));
}

// A problem in which every field the request carries differs from its default and from the
// fields it could be swapped with (margin, check resolution, time limit and gap are four
// different numbers; overlap false and the shape a cylinder), so that a member mapped to the
// wrong place, or not at all, fails the comparison below.
planner::Problem every_field_problem() {
  planner::Problem problem;
  problem.basis = {.coefficients = 12, .minimize_derivative = 3, .yaw_minimize_derivative = 1};
  problem.time = {
      .optimize = true, .total = 7.5, .time_penalty = 0.0, .method = planner::SegmentTimeMethod::kNlopt};
  planner::Vehicle vehicle;
  vehicle.id = "first";
  vehicle.model = "kquad65";
  vehicle.parameters = {.mass = 0.07,
                        .arm_length = 0.066,
                        .thrust_coefficient = 2.1e-8,
                        .moment_coefficient = 5.2e-10,
                        .motor_gain = 19.0,
                        .min_rotor_speed = 1100.0,
                        .max_rotor_speed = 9000.0,
                        .max_tilt = 0.9,
                        .max_body_rate_xy = 8.5,
                        .max_yaw_rate = 4.5,
                        .inertia = std::array<double, 9>{2e-5, 1e-7, 0, 1e-7, 3e-5, 0, 0, 0, 4e-5},
                        .collision_box = std::array<double, 3>{0.22, 0.23, 0.05}};
  vehicle.safety = {.velocity = 4.0, .acceleration = 11.0, .jerk = 60.0, .snap = 900.0};
  for (int k = 0; k < 3; ++k) {
    planner::Keyframe keyframe;
    keyframe.time = 1.0 + 2.0 * k;
    keyframe.time_fixed = k == 1;
    for (int axis = 0; axis < 3; ++axis) keyframe.fixed[axis][0] = 0.5 * k + axis;
    keyframe.fixed[3][0] = 0.1 * k;
    if (k != 1) {
      for (int axis = 0; axis < 3; ++axis) keyframe.fixed[axis][1] = 0.0;
      keyframe.fixed[1][2] = 0.0;  // (k_r = 3: rest fixes orders 1..2 at the ends)
      keyframe.fixed[0][2] = 0.0;
      keyframe.fixed[2][2] = 0.0;
    } else {
      keyframe.fixed[2][1] = -0.25;  // an interior velocity
    }
    vehicle.keyframes.push_back(keyframe);
  }
  vehicle.corridors = {
      {.segment = 1, .half_width = 0.35, .samples = 7, .guarantee = planner::Guarantee::kSamples}};
  vehicle.polytopes = {
      {.segment = 0, .normals = {{0, 0, 1}, {0, 0, -1}}, .offsets = {5.0, 5.0}, .samples = 9}};  // continuous
  vehicle.bounds = {{.derivative = 2,
                     .min = {std::nullopt, -30.0, std::nullopt},
                     .max = {40.0, std::nullopt, 50.0},
                     .segments = {1},
                     .samples = 11,
                     .guarantee = planner::Guarantee::kSamples}};
  vehicle.weight = 3.5;
  problem.vehicles.push_back(vehicle);
  // A second vehicle, 100 m away in y, so that the team's rule has a pair to name.
  vehicle.id = "second";
  vehicle.weight = 0.25;
  for (planner::Keyframe& keyframe : vehicle.keyframes)
    if (keyframe.fixed[1][0]) *keyframe.fixed[1][0] += 100.0;
  problem.vehicles.push_back(vehicle);
  problem.team = {.joint = true,
                  .downwash = 2.5,
                  .separations = {{{"first", "second"}, 1.25, std::nullopt, 0.75}},
                  .max_pair_steps = 99999};
  planner::Obstacle wall;
  wall.id = "wall";
  wall.shape = geometry::ConvexPolytope::from_box({{10, -1, 0}, {10.5, 1, 3}});
  wall.velocity = {0.01, 0.02, 0.0};
  problem.obstacles.push_back(wall);
  planner::Obstacle drifting;
  drifting.id = "drifting";
  drifting.shape = geometry::ConvexPolytope::from_box({{-10, 5, 0}, {-9, 6, 1}});
  drifting.path = {{0.0, {0, 0, 0}}, {4.0, {0.5, 0, 0}}};
  problem.obstacles.push_back(drifting);
  problem.collision = {.steps_per_segment = 20,
                       .overlap = false,
                       .refine_points = 5,
                       .per_interval = false,
                       .guarantee = planner::Guarantee::kSamples,
                       .margin = 0.1,
                       .shape = geometry::VehicleShape::kCylinder,
                       .check_resolution = 2e-3,
                       .time_limit_s = 3.5,
                       .node_limit = 1234,
                       .relative_gap = 1e-4};
  return problem;
}

void expect_same_problem(const planner::Problem& a, const planner::Problem& b) {
  EXPECT_EQ(a.basis.coefficients, b.basis.coefficients);
  EXPECT_EQ(a.basis.minimize_derivative, b.basis.minimize_derivative);
  EXPECT_EQ(a.basis.yaw_minimize_derivative, b.basis.yaw_minimize_derivative);
  EXPECT_EQ(a.time.optimize, b.time.optimize);
  EXPECT_EQ(a.time.total, b.time.total);
  EXPECT_EQ(a.time.time_penalty, b.time.time_penalty);
  EXPECT_EQ(a.time.method, b.time.method);
  ASSERT_EQ(a.vehicles.size(), b.vehicles.size());
  for (size_t v = 0; v < a.vehicles.size(); ++v) {
    const planner::Vehicle &p = a.vehicles[v], &q = b.vehicles[v];
    EXPECT_EQ(p.id, q.id);
    EXPECT_EQ(p.model, q.model);
    EXPECT_EQ(p.weight, q.weight);
    const planner::VehicleParameters &x = p.parameters, &y = q.parameters;
    EXPECT_EQ(x.mass, y.mass);
    EXPECT_EQ(x.arm_length, y.arm_length);
    EXPECT_EQ(x.thrust_coefficient, y.thrust_coefficient);
    EXPECT_EQ(x.moment_coefficient, y.moment_coefficient);
    EXPECT_EQ(x.motor_gain, y.motor_gain);
    EXPECT_EQ(x.min_rotor_speed, y.min_rotor_speed);
    EXPECT_EQ(x.max_rotor_speed, y.max_rotor_speed);
    EXPECT_EQ(x.max_tilt, y.max_tilt);
    EXPECT_EQ(x.max_body_rate_xy, y.max_body_rate_xy);
    EXPECT_EQ(x.max_yaw_rate, y.max_yaw_rate);
    EXPECT_EQ(x.inertia, y.inertia);
    EXPECT_EQ(x.collision_box, y.collision_box);
    EXPECT_EQ(p.safety.velocity, q.safety.velocity);
    EXPECT_EQ(p.safety.acceleration, q.safety.acceleration);
    EXPECT_EQ(p.safety.jerk, q.safety.jerk);
    EXPECT_EQ(p.safety.snap, q.safety.snap);
    ASSERT_EQ(p.keyframes.size(), q.keyframes.size());
    for (size_t k = 0; k < p.keyframes.size(); ++k) {
      EXPECT_EQ(p.keyframes[k].time, q.keyframes[k].time);
      EXPECT_EQ(p.keyframes[k].time_fixed, q.keyframes[k].time_fixed);
      EXPECT_EQ(p.keyframes[k].fixed, q.keyframes[k].fixed) << "keyframe " << k;
    }
    ASSERT_EQ(p.corridors.size(), q.corridors.size());
    for (size_t c = 0; c < p.corridors.size(); ++c) {
      EXPECT_EQ(p.corridors[c].segment, q.corridors[c].segment);
      EXPECT_EQ(p.corridors[c].half_width, q.corridors[c].half_width);
      EXPECT_EQ(p.corridors[c].samples, q.corridors[c].samples);
      EXPECT_EQ(p.corridors[c].guarantee, q.corridors[c].guarantee);
    }
    ASSERT_EQ(p.polytopes.size(), q.polytopes.size());
    for (size_t c = 0; c < p.polytopes.size(); ++c) {
      EXPECT_EQ(p.polytopes[c].segment, q.polytopes[c].segment);
      EXPECT_EQ(p.polytopes[c].normals, q.polytopes[c].normals);
      EXPECT_EQ(p.polytopes[c].offsets, q.polytopes[c].offsets);
      EXPECT_EQ(p.polytopes[c].samples, q.polytopes[c].samples);
      EXPECT_EQ(p.polytopes[c].guarantee, q.polytopes[c].guarantee);
    }
    ASSERT_EQ(p.bounds.size(), q.bounds.size());
    for (size_t c = 0; c < p.bounds.size(); ++c) {
      EXPECT_EQ(p.bounds[c].derivative, q.bounds[c].derivative);
      EXPECT_EQ(p.bounds[c].min, q.bounds[c].min);
      EXPECT_EQ(p.bounds[c].max, q.bounds[c].max);
      EXPECT_EQ(p.bounds[c].segments, q.bounds[c].segments);
      EXPECT_EQ(p.bounds[c].guarantee, q.bounds[c].guarantee);
      EXPECT_EQ(p.bounds[c].samples, q.bounds[c].samples);
    }
  }
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (size_t o = 0; o < a.obstacles.size(); ++o) {
    const planner::Obstacle &p = a.obstacles[o], &q = b.obstacles[o];
    EXPECT_EQ(p.id, q.id);
    EXPECT_EQ(p.shape.normals, q.shape.normals);
    EXPECT_EQ(p.shape.offsets, q.shape.offsets);
    EXPECT_EQ(p.velocity, q.velocity);
    EXPECT_EQ(p.path, q.path);
  }
  const planner::CollisionOptions &c = a.collision, &d = b.collision;
  EXPECT_EQ(c.steps_per_segment, d.steps_per_segment);
  EXPECT_EQ(c.overlap, d.overlap);
  EXPECT_EQ(c.refine_points, d.refine_points);
  EXPECT_EQ(c.per_interval, d.per_interval);
  EXPECT_EQ(c.guarantee, d.guarantee);
  EXPECT_EQ(c.margin, d.margin);
  EXPECT_EQ(c.shape, d.shape);
  EXPECT_EQ(c.check_resolution, d.check_resolution);
  EXPECT_EQ(c.time_limit_s, d.time_limit_s);
  EXPECT_EQ(c.node_limit, d.node_limit);
  EXPECT_EQ(c.relative_gap, d.relative_gap);
  EXPECT_EQ(a.team.joint, b.team.joint);
  EXPECT_EQ(a.team.downwash, b.team.downwash);
  EXPECT_EQ(a.team.max_pair_steps, b.team.max_pair_steps);
  ASSERT_EQ(a.team.separations.size(), b.team.separations.size());
  for (size_t r = 0; r < a.team.separations.size(); ++r) {
    const planner::SeparationRule &x = a.team.separations[r], &y = b.team.separations[r];
    EXPECT_EQ(x.vehicles, y.vehicles);
    EXPECT_EQ(x.horizontal, y.horizontal);
    EXPECT_EQ(x.a_below_b, y.a_below_b);
    EXPECT_EQ(x.b_below_a, y.b_below_a);
  }
}

// Problem → request → problem is the identity, field by field, with every field set. (Twice:
// segment-time optimisation does not take obstacles yet, so `optimize` is set without them.)
TEST(Messages, EveryProblemFieldSurvivesTheRequest) {
  planner::Problem with_obstacles = every_field_problem();
  with_obstacles.time = {};
  planner::Problem with_time_optimization = every_field_problem();
  with_time_optimization.obstacles.clear();
  for (const planner::Problem& problem : {with_obstacles, with_time_optimization}) {
    Request request(&snapplan_msg_PlanRequest_desc);
    fill_request(problem, *request);
    const RequestReadResult back = read_request(*request);
    for (const auto& error : back.errors) ADD_FAILURE() << planner::to_string(error);
    ASSERT_TRUE(back.problem);
    expect_same_problem(problem, *back.problem);
  }
}

// A request from a client older than teams (its new members zero-filled: no team, weight 0,
// no refinement, a face per step) is read with the defaults for what it lacks — weight 1 and
// the default team — and the refinement it asked for by omission: the servers before these
// members imposed the steps only, one face per step.
TEST(Messages, AnOlderClientsRequestGetsTheDefaults) {
  planner::Problem problem = every_field_problem();
  problem.time = {};
  Request request(&snapplan_msg_PlanRequest_desc);
  fill_request(problem, *request);
  request->team.given = false;
  request->team.max_pair_steps = 0;
  request->team.downwash = 0.0;
  for (uint32_t v = 0; v < request->vehicles._length; ++v) request->vehicles._buffer[v].weight = 0.0;
  request->collision.refine_points = 0;
  request->collision.per_interval = false;
  request->collision_guarantee = 0;
  const RequestReadResult back = read_request(*request);
  ASSERT_TRUE(back.problem) << planner::to_string(back.errors.at(0));
  for (const planner::Vehicle& vehicle : back.problem->vehicles) EXPECT_EQ(vehicle.weight, 1.0);
  EXPECT_EQ(back.problem->team.downwash, planner::TeamOptions{}.downwash);
  EXPECT_EQ(back.problem->team.max_pair_steps, planner::TeamOptions{}.max_pair_steps);
  EXPECT_TRUE(back.problem->team.separations.empty());
  EXPECT_EQ(back.problem->collision.refine_points, 0);
  EXPECT_FALSE(back.problem->collision.per_interval);
  EXPECT_EQ(back.problem->collision.guarantee, planner::Guarantee::kSamples);
  // An older client that kept a face per interval gets the continuous default.
  request->collision.per_interval = true;
  EXPECT_EQ(read_request(*request).problem->collision.guarantee, planner::Guarantee::kContinuous);
  // A value this server does not know is named.
  request->collision_guarantee = 3;
  const RequestReadResult unknown = read_request(*request);
  ASSERT_FALSE(unknown.errors.empty());
  EXPECT_EQ(unknown.errors.front().path, "collision.guarantee");
}

// Plan → reply → plan keeps everything the reply carries (docs/service.md): status, message,
// reasons, cost, solve time, basis, and per vehicle id, model, costs and polynomials.
TEST(Messages, EveryPlanFieldTheReplyCarriesSurvives) {
  planner::Plan plan = planner::plan_keyframes(
      *planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/two_vehicles.json").problem);
  ASSERT_TRUE(plan.ok()) << plan.message;
  plan.status = planner::PlanStatus::kTimeout;
  plan.message = "a message";
  plan.errors = {{"a.path", "a reason"}, {"b.path", "b reason"}};
  plan.cost = 12.5;
  plan.solve_time_s = 0.75;
  plan.vehicles[0].model = "kquad1000";
  plan.vehicles[0].cost = 3.25;
  plan.vehicles[0].yaw_cost = 1.125;
  Reply reply(&snapplan_msg_PlanReply_desc);
  fill_reply(plan, *reply);
  std::string error;
  const std::optional<planner::Plan> back = read_reply(*reply, error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(back->status, plan.status);
  EXPECT_EQ(back->message, plan.message);
  ASSERT_EQ(back->errors.size(), 2u);
  EXPECT_EQ(back->errors[1].path, "b.path");
  EXPECT_EQ(back->errors[1].reason, "b reason");
  EXPECT_EQ(back->cost, plan.cost);
  EXPECT_EQ(back->solve_time_s, plan.solve_time_s);
  EXPECT_EQ(back->basis.coefficients, plan.basis.coefficients);
  EXPECT_EQ(back->basis.minimize_derivative, plan.basis.minimize_derivative);
  EXPECT_EQ(back->basis.yaw_minimize_derivative, plan.basis.yaw_minimize_derivative);
  ASSERT_EQ(back->vehicles.size(), plan.vehicles.size());
  for (size_t v = 0; v < plan.vehicles.size(); ++v) {
    EXPECT_EQ(back->vehicles[v].id, plan.vehicles[v].id);
    EXPECT_EQ(back->vehicles[v].model, plan.vehicles[v].model);
    EXPECT_EQ(back->vehicles[v].cost, plan.vehicles[v].cost);
    EXPECT_EQ(back->vehicles[v].yaw_cost, plan.vehicles[v].yaw_cost);
  }
  expect_same_trajectories(plan, *back, "reply");
}

// A newer client's enumerated value, a ragged polytope, a semantic error (a keyframe time
// going backwards) and an unknown guarantee are each named with the path a problem file
// would get.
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
  {  // a guarantee that is neither continuous (0) nor samples (1)
    const planner::ProblemReadResult hoops =
        planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_hoops.json");
    ASSERT_TRUE(hoops.problem);
    Request request(&snapplan_msg_PlanRequest_desc);
    fill_request(*hoops.problem, *request);
    request->vehicles._buffer[0].corridors._buffer[2].guarantee = 5;
    EXPECT_EQ(first_path(read_request(*request)), "vehicles[0].corridors[2].guarantee");
  }
}

}  // namespace
}  // namespace snapplan::idl
