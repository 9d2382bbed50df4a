// An older client of the service (older_request.idl): writes one PlanRequest, "older-1" from
// "older-client", with only the first five members, once a server's reader has matched it,
// and stays a second so that it is delivered. It writes in its client partition, as every
// client since partitions came (a client from before them is not seen at all).
//   older_client <domain>
// Exit 1 when no reader matched in 10 s (a server that does not take this older type).
#include "older_request.h"  // generated
#include "snapplan/idl/participant.h"

#include <chrono>
#include <iostream>
#include <string>
#include <thread>

int main(int argc, char** argv) {
  using namespace snapplan;
  if (argc != 2) {
    std::cerr << "usage: older_client <domain>\n";
    return 2;
  }
  idl::Participant participant(static_cast<uint32_t>(std::stoul(argv[1])));
  const idl::Entity topic(idl::create_topic(participant, &snapplan_msg_PlanRequest_desc, idl::kRequestTopic));
  const idl::Entity writer(
      idl::create_writer(participant, topic.get(), {.partition = idl::client_partition("older-client")}));
  if (!idl::wait_for_readers(writer.get(), 1, std::chrono::seconds(10))) {
    std::cerr << "older_client: no server's reader matched the older PlanRequest\n";
    return 1;
  }
  std::string id = "older-1", client = "older-client", server;
  snapplan_msg_PlanRequest request{id.data(), client.data(), server.data(), 0.0, 0};
  idl::check(dds_write(writer.get(), &request), "cannot write the request");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  return 0;
}
