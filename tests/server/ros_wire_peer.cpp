// A peer on the ROS 2 service's wire (server/ros_service.h), for tests/server/test_ros_wire.py:
// the test encodes requests itself and decodes the responses itself, and this program only
// moves bytes.
//   ros_wire_peer DOMAIN SERVICE COUNT
// Reads COUNT lines of hex from stdin, each a serialized request (its 4-byte encapsulation
// header first). Each is read with the generated type (plain CDR, XCDR1) and written on
// rq/<SERVICE>Request. Prints:
//  * "request-topic TOPIC TYPE" and "reply-topic TOPIC TYPE", the topic and type names of
//    the server's matched reader and writer, as discovery carries them;
//  * "sent HEX", the bytes Cyclone serialized for the sample, taken back by a reader of our
//    own (what went on the wire);
//  * "reply HEX", each response received on rr/<SERVICE>Reply, as it came;
// then exits 0 once COUNT responses came; 1 on a timeout (30 s) or an input it cannot read.
#include "snapplan/idl/participant.h"
#include "snapplan_ros.h"  // generated

#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace snapplan;
using Clock = std::chrono::steady_clock;

std::vector<uint8_t> from_hex(const std::string& hex) {
  std::vector<uint8_t> bytes;
  for (size_t i = 0; i + 1 < hex.size(); i += 2)
    bytes.push_back(static_cast<uint8_t>(std::stoul(hex.substr(i, 2), nullptr, 16)));
  return bytes;
}

std::string to_hex(const std::vector<uint8_t>& bytes) {
  std::string hex;
  char two[3];
  for (const uint8_t b : bytes) std::snprintf(two, sizeof two, "%02x", b), hex += two;
  return hex;
}

// Every sample a reader has, as the serialized bytes it arrived in (header included).
std::vector<std::vector<uint8_t>> take_serialized(dds_entity_t reader) {
  std::vector<std::vector<uint8_t>> taken;
  ddsi_serdata* data[16];
  dds_sample_info_t infos[16];
  const int count = dds_takecdr(reader, data, 16, infos, DDS_ANY_STATE);
  for (int i = 0; i < count; ++i) {
    if (infos[i].valid_data) {
      std::vector<uint8_t> bytes(ddsi_serdata_size(data[i]));
      ddsi_serdata_to_ser(data[i], 0, bytes.size(), bytes.data());
      taken.push_back(std::move(bytes));
    }
    ddsi_serdata_unref(data[i]);
  }
  return taken;
}

// "TOPIC TYPE" of the first endpoint matched by `entity` (a reader's writers or a writer's readers).
std::string matched_names(dds_entity_t entity, bool of_writers) {
  dds_instance_handle_t handle = 0;
  const int32_t count = of_writers ? dds_get_matched_publications(entity, &handle, 1)
                                   : dds_get_matched_subscriptions(entity, &handle, 1);
  if (count < 1) return "? ?";
  dds_builtintopic_endpoint_t* endpoint = of_writers ? dds_get_matched_publication_data(entity, handle)
                                                     : dds_get_matched_subscription_data(entity, handle);
  if (!endpoint) return "? ?";
  const std::string names = std::string(endpoint->topic_name) + " " + endpoint->type_name;
  dds_builtintopic_free_endpoint(endpoint);
  return names;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: ros_wire_peer DOMAIN SERVICE COUNT\n";
    return 2;
  }
  using Request = snapplan_msgs_srv_dds__PlanTrajectory_Request_;
  const std::string service = argv[2];
  const int expected = std::stoi(argv[3]);
  idl::Participant participant(static_cast<uint32_t>(std::stoul(argv[1])));
  const idl::Entity request_topic(idl::create_topic(participant,
                                                    &snapplan_msgs_srv_dds__PlanTrajectory_Request__desc,
                                                    ("rq/" + service + "Request").c_str()));
  const idl::Entity reply_topic(idl::create_topic(participant,
                                                  &snapplan_msgs_srv_dds__PlanTrajectory_Response__desc,
                                                  ("rr/" + service + "Reply").c_str()));
  const idl::Entity writer(idl::create_writer(participant, request_topic.get()));
  const idl::Entity replies(idl::create_reader(participant, reply_topic.get()));
  if (!idl::wait_for_readers(writer.get(), 1, std::chrono::seconds(20)) ||
      !idl::wait_for_writers(replies.get(), 1, std::chrono::seconds(20))) {
    std::cerr << "ros_wire_peer: no server on " << service << "\n";
    return 1;
  }
  std::cout << "request-topic " << matched_names(writer.get(), false) << "\n";  // the server's reader
  std::cout << "reply-topic " << matched_names(replies.get(), true) << "\n";
  // Then a reader of our own, to see what the writer sent.
  const idl::Entity own(idl::create_reader(participant, request_topic.get()));
  if (!idl::wait_for_readers(writer.get(), 2, std::chrono::seconds(20))) return 1;
  for (int i = 0; i < expected; ++i) {
    std::string line;
    if (!std::getline(std::cin, line)) return 1;
    std::vector<uint8_t> bytes = from_hex(line);
    if (bytes.size() < 4 || bytes[0] != 0x00 || bytes[1] != 0x01) {
      std::cerr << "ros_wire_peer: line " << i + 1 << " is not little-endian plain CDR (00 01 ...)\n";
      return 1;
    }
    // Normalised and read as the receive path does (aligned copy: the normaliser reads words).
    std::vector<uint64_t> aligned((bytes.size() - 4 + 7) / 8);
    std::memcpy(aligned.data(), bytes.data() + 4, bytes.size() - 4);
    uint32_t offset = 0;
    const auto size = static_cast<uint32_t>(bytes.size() - 4);
    if (!dds_stream_normalize_data(reinterpret_cast<char*>(aligned.data()), &offset, size, false,
                                   CDR_ENC_VERSION_1,
                                   snapplan_msgs_srv_dds__PlanTrajectory_Request__desc.m_ops)) {
      std::cerr << "ros_wire_peer: line " << i + 1 << " is not a PlanTrajectory request\n";
      return 1;
    }
    Request request{};
    dds_istream_t stream;
    dds_istream_init(&stream, size, reinterpret_cast<char*>(aligned.data()), CDR_ENC_VERSION_1);
    dds_stream_read(&stream, reinterpret_cast<char*>(&request),
                    snapplan_msgs_srv_dds__PlanTrajectory_Request__desc.m_ops);
    dds_istream_fini(&stream);
    idl::check(dds_write(writer.get(), &request), "cannot write the request");
    dds_sample_free(&request, &snapplan_msgs_srv_dds__PlanTrajectory_Request__desc, DDS_FREE_CONTENTS);
  }
  int sent = 0, received = 0;
  for (const auto end = Clock::now() + std::chrono::seconds(30);
       (sent < expected || received < expected) && Clock::now() < end;) {
    for (const auto& bytes : take_serialized(own.get()))
      std::cout << "sent " << to_hex(bytes) << "\n", ++sent;
    for (const auto& bytes : take_serialized(replies.get()))
      std::cout << "reply " << to_hex(bytes) << "\n", ++received;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::cout << std::flush;
  return sent == expected && received == expected ? 0 : 1;
}
