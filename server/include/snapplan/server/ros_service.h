#pragma once
// The planning service on ROS 2's wire (docs/ros2.md): the ROS 2 service
// snapplan_msgs/srv/PlanTrajectory (idl/ros/snapplan_msgs/srv/PlanTrajectory.srv) as
// rmw_cyclonedds puts a service on DDS — the topics rq/<service>Request and
// rr/<service>Reply in the default partition, the types of idl/snapplan_ros.idl, each
// sample led by rmw's request header (the client's writer id and a sequence number), which
// the response echoes so that the ROS client takes it.
//
// A request carries a problem file's text. It is read and validated exactly as the file is,
// held to the service's limits, booked under the client id "ros/<writer id, 16 hex
// digits>" and the request id "<sequence number>", and planned like any other request; its
// one response carries the plan file's text (no intermediate replies: a ROS service has
// none).
#include "snapplan/server/request_book.h"
#include "snapplan_ros.h"  // generated

#include <cstdint>
#include <memory>
#include <string>

namespace snapplan::server {

inline constexpr const char* kDefaultRosService = "snapplan/plan";
// The longest problem text a ROS request may carry (its limits are checked after reading).
inline constexpr size_t kMaxRosProblemBytes = size_t{16} << 20;

// "rq/<service>Request" and "rr/<service>Reply": rmw_cyclonedds's names for the service's
// fully qualified name without its leading "/" ("snapplan/plan").
std::string ros_request_topic(const std::string& service);
std::string ros_reply_topic(const std::string& service);
// Why `service` cannot name a ROS 2 service here ("" when it can): ROS 2's name rules
// (letters, digits, _ and / between tokens, no token starting with a digit), without the
// leading "/".
std::string ros_service_problem(const std::string& service);
std::string ros_client_id(uint64_t client_guid);

// Intake of a ROS request received at `received`: the job (with the header to echo), or why
// it is refused (too long a text, the problem's own errors, the service's limits).
Intake take_in_ros(const snapplan_msgs_srv_dds__PlanTrajectory_Request_& request, Clock::time_point received,
                   const ServiceLimits& limits);
// What the intake thread does with a ROS request: the length of its text checked at once, its
// reading and validation (take_in_ros) left to the worker that takes the job (Job::read).
Intake defer_take_in_ros(std::shared_ptr<const snapplan_msgs_srv_dds__PlanTrajectory_Request_> request,
                         Clock::time_point received, const ServiceLimits& limits);
// The response to a final reply of a ROS request (reply.ros set), into an empty sample.
void fill_ros_response(const FinalReply& reply, snapplan_msgs_srv_dds__PlanTrajectory_Response_& response);

}  // namespace snapplan::server
