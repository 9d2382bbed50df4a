// A participant that tries to read other clients' replies: a PlanReply reader in PARTITION
// (wildcards allowed), with DDS Security when a directory and identity are given. Prints
// "ready" once the reader exists, then, after SECONDS, "replies N" (every valid sample it
// read, the transient-local history included) and exits 0. Exits 4 with the reason when DDS
// refuses the participant or the reader (the permissions do not allow it).
//   reply_watcher DOMAIN PARTITION SECONDS [SECURITY_DIR IDENTITY]
#include "snapplan/idl/dds.h"

#include <chrono>
#include <iostream>
#include <optional>
#include <string>
#include <thread>

int main(int argc, char** argv) {
  using namespace snapplan;
  if (argc != 4 && argc != 6) {
    std::cerr << "usage: reply_watcher DOMAIN PARTITION SECONDS [SECURITY_DIR IDENTITY]\n";
    return 2;
  }
  const auto domain = static_cast<uint32_t>(std::stoul(argv[1]));
  const std::optional<idl::Security> security =
      argc == 6 ? std::optional(idl::Security::in_directory(argv[4], argv[5])) : std::nullopt;
  try {
    const idl::Participant participant(domain, security);
    const idl::ServiceTopics topics(participant);
    const idl::Entity replies(idl::create_reader(participant, topics.reply.get(),
                                                 {.depth = 1024, .durable = true, .partition = argv[2]}));
    std::cout << "ready" << std::endl;
    long count = 0;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(std::stod(argv[3]));
    while (std::chrono::steady_clock::now() < end) {
      idl::take_each<snapplan_msg_PlanReply>(replies.get(), [&](const snapplan_msg_PlanReply&) { ++count; });
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::cout << "replies " << count << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cout << "refused: " << e.what() << std::endl;
    return 4;
  }
}
