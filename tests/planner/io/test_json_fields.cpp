// The strict JSON reading shared by the file formats (io/src/json_fields.h, internal): paths,
// duplicate keys, unknown fields, type errors, and the vehicle parameters round trip.
#include "json_fields.h"

#include <gtest/gtest.h>

#include <cmath>

namespace snapplan::planner::json_fields {
namespace {

TEST(JsonFields, PathsJoinMembersAndIndices) {
  EXPECT_EQ(member_path("", "vehicles"), "vehicles");
  EXPECT_EQ(member_path("vehicles[0]", "id"), "vehicles[0].id");
  EXPECT_EQ(index_path("vehicles", 3), "vehicles[3]");
}

TEST(JsonFields, DuplicateKeysAndSyntaxErrorsAreNamed) {
  std::vector<ValidationError> errors;
  EXPECT_FALSE(parse_strict(R"({"a": {"b": 1, "b": 2}})", errors));  // no document with an error
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].path, "a.b");
  EXPECT_EQ(errors[0].reason, "duplicate key: each field may be given once");
  errors.clear();
  EXPECT_FALSE(parse_strict("{\"a\": [1, 2,]}", errors));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].reason.find("not valid JSON"), std::string::npos) << errors[0].reason;
}

TEST(JsonFields, ReaderNamesEveryTypeError) {
  std::vector<ValidationError> errors;
  Reader reader(errors);
  const json object = json::parse(R"({"n": "1", "i": 1.5, "b": 0, "s": 2, "extra": 1})");
  EXPECT_FALSE(reader.object(object, "o", {"n", "i", "b", "s"}));
  EXPECT_FALSE(reader.number(object["n"], "o.n"));
  EXPECT_FALSE(reader.integer(object["i"], "o.i"));
  EXPECT_FALSE(reader.boolean(object["b"], "o.b"));
  EXPECT_FALSE(reader.string(object["s"], "o.s"));
  EXPECT_FALSE(reader.array(object, "o"));
  ASSERT_EQ(errors.size(), 6u);
  const char* paths[] = {"o.extra", "o.n", "o.i", "o.b", "o.s", "o"};
  for (size_t k = 0; k < errors.size(); ++k) EXPECT_EQ(errors[k].path, paths[k]) << errors[k].reason;
  EXPECT_EQ(reader.error_count(), 6u);
  EXPECT_EQ(*reader.integer(json(7), "x"), 7);
  EXPECT_EQ(*reader.number(json(2.5), "x"), 2.5);
  bool ok = true;
  EXPECT_FALSE(reader.number_or_null(json(nullptr), "x", ok));
  EXPECT_TRUE(ok);
  EXPECT_EQ(reader.error_count(), 6u);
}

// Every parameter written is read back to the same value, bit for bit.
TEST(JsonFields, VehicleParametersRoundTrip) {
  VehicleParameters parameters;
  parameters.mass = 0.5;
  parameters.arm_length = 0.1 / 3.0;
  parameters.thrust_coefficient = 6.11e-8;
  parameters.moment_coefficient = 1.5e-9;
  parameters.motor_gain = 21.0;
  parameters.min_rotor_speed = 1000.0;
  parameters.max_rotor_speed = 8000.0;
  parameters.max_tilt = 1.0;
  parameters.max_body_rate_xy = 9.0;
  parameters.max_yaw_rate = 4.0;
  parameters.inertia = std::array<double, 9>{1e-3, 0, 0, 0, 2e-3, 0, 0, 0, 3e-3};
  parameters.collision_box = std::array<double, 3>{0.3, 0.3, 0.1};
  const json written = vehicle_parameters_json(parameters);
  std::vector<ValidationError> errors;
  Reader reader(errors);
  VehicleParameters read;
  read_vehicle_parameters(reader, json::parse(written.dump()), "parameters", read);
  EXPECT_TRUE(errors.empty());
  EXPECT_EQ(read.mass, parameters.mass);
  EXPECT_EQ(read.arm_length, parameters.arm_length);
  EXPECT_EQ(read.thrust_coefficient, parameters.thrust_coefficient);
  EXPECT_EQ(read.moment_coefficient, parameters.moment_coefficient);
  EXPECT_EQ(read.motor_gain, parameters.motor_gain);
  EXPECT_EQ(read.min_rotor_speed, parameters.min_rotor_speed);
  EXPECT_EQ(read.max_rotor_speed, parameters.max_rotor_speed);
  EXPECT_EQ(read.max_tilt, parameters.max_tilt);
  EXPECT_EQ(read.max_body_rate_xy, parameters.max_body_rate_xy);
  EXPECT_EQ(read.max_yaw_rate, parameters.max_yaw_rate);
  EXPECT_EQ(read.inertia, parameters.inertia);
  EXPECT_EQ(read.collision_box, parameters.collision_box);
}

}  // namespace
}  // namespace snapplan::planner::json_fields
