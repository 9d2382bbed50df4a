#pragma once
// The status of a PlanReply (idl/snapplan.idl `status`): the planner's PlanStatus values
// (0–9) and the service's own from 100. This is the one mapping from plan status to reply
// status; values travel, so they only grow (new plan statuses below 100, new service ones
// after 101).
#include "snapplan/planner/model/plan.h"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace snapplan::idl {

enum class ReplyStatus : int32_t {
  kNotRun = 0,
  kOptimal = 1,
  kInvalid = 2,
  kSolverFailed = 3,
  kInfeasible = 4,
  kUnsafe = 5,
  kFeasible = 6,
  kTimeout = 7,
  kCollision = 8,
  kUnflyable = 9,
  kOverloaded = 100,  // the server's queue was full: nothing was planned
  kCancelled = 101,   // a CancelRequest or the server's shutdown ended it
};

// The plan's status as the service reports it: the same value.
constexpr ReplyStatus reply_status(planner::PlanStatus status) {
  return static_cast<ReplyStatus>(static_cast<int32_t>(status));
}
// The plan status a reply status stands for; nullopt for the service's own statuses.
constexpr std::optional<planner::PlanStatus> plan_status(ReplyStatus status) {
  if (static_cast<int32_t>(status) >= 0 &&
      static_cast<int32_t>(status) <= static_cast<int32_t>(planner::PlanStatus::kUnflyable))
    return static_cast<planner::PlanStatus>(static_cast<int32_t>(status));
  return std::nullopt;
}
// "optimal", …, "overloaded", "cancelled"; "unknown (N)" for a value this version lacks.
inline std::string to_string(ReplyStatus status) {
  if (const auto plan = plan_status(status)) return std::string(planner::to_string(*plan));
  if (status == ReplyStatus::kOverloaded) return "overloaded";
  if (status == ReplyStatus::kCancelled) return "cancelled";
  return "unknown (" + std::to_string(static_cast<int32_t>(status)) + ")";
}

}  // namespace snapplan::idl
