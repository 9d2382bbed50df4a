#include "snapplan/idl/dds.h"

namespace snapplan::idl {

ServiceTopics::ServiceTopics(const Participant& participant)
    : request(create_topic(participant, &snapplan_msg_PlanRequest_desc, kRequestTopic)),
      reply(create_topic(participant, &snapplan_msg_PlanReply_desc, kReplyTopic)),
      cancel(create_topic(participant, &snapplan_msg_CancelRequest_desc, kCancelTopic)),
      status(create_topic(participant, &snapplan_msg_ServerStatus_desc, kStatusTopic)) {}

}  // namespace snapplan::idl
