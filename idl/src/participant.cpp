#include "snapplan/idl/participant.h"

#include <cstdlib>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace snapplan::idl {

const char* const kLoopbackConfig =
    "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain id=\"any\"><General>"
    "<Interfaces><NetworkInterface name=\"lo\"/></Interfaces><AllowMulticast>false</AllowMulticast>"
    "</General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
    "<MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>"
    "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>";

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    reset();
    handle_ = other.handle_;
    other.handle_ = 0;
  }
  return *this;
}

void Entity::reset() {
  if (handle_ > 0) dds_delete(handle_);
  handle_ = 0;
}

dds_return_t check(dds_return_t code, const std::string& what) {
  if (code < 0) throw std::runtime_error(what + ": " + dds_strretcode(code));
  return code;
}

Participant::Participant(uint32_t domain) {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (!uri || !*uri) {
    // One loopback-only domain per id for the whole process: deleting a domain deletes every
    // participant in it, so no participant may own it (a client going away would take the
    // other clients' participants with it).
    static std::mutex mutex;
    static std::map<uint32_t, dds_entity_t> domains;
    std::lock_guard lock(mutex);
    if (!domains.count(domain)) {
      const dds_entity_t created = dds_create_domain(domain, kLoopbackConfig);
      if (created < 0 && created != DDS_RETCODE_PRECONDITION_NOT_MET)
        check(created, "cannot create the loopback-only DDS domain " + std::to_string(domain));
      domains[domain] = created;
    }
  }
  participant_ = Entity(check(dds_create_participant(domain, nullptr, nullptr),
                              "cannot create a DDS participant on domain " + std::to_string(domain)));
}

namespace {

dds_qos_t* service_qos(int depth, bool durable = false) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_durability(qos, durable ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  return qos;
}

}  // namespace

dds_entity_t create_topic(const Participant& participant, const dds_topic_descriptor_t* type,
                          const char* name) {
  dds_qos_t* qos = service_qos(256);
  const dds_entity_t topic = dds_create_topic(participant.get(), type, name, qos, nullptr);
  dds_delete_qos(qos);
  return check(topic, std::string("cannot create topic ") + name);
}

dds_entity_t create_reader(const Participant& participant, dds_entity_t topic, int depth, bool durable) {
  dds_qos_t* qos = service_qos(depth, durable);
  const dds_entity_t reader = dds_create_reader(participant.get(), topic, qos, nullptr);
  dds_delete_qos(qos);
  return check(reader, "cannot create a reader");
}

dds_entity_t create_writer(const Participant& participant, dds_entity_t topic, int depth, bool durable) {
  dds_qos_t* qos = service_qos(depth, durable);
  const dds_entity_t writer = dds_create_writer(participant.get(), topic, qos, nullptr);
  dds_delete_qos(qos);
  return check(writer, "cannot create a writer");
}

namespace {

// Polls `matched` every 5 ms until it holds or the timeout passes.
template <class Matched>
bool wait_until(Matched matched, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!matched()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace

bool wait_for_readers(dds_entity_t writer, uint32_t readers, std::chrono::milliseconds timeout) {
  return wait_until(
      [&] {
        dds_publication_matched_status_t status;
        return dds_get_publication_matched_status(writer, &status) == DDS_RETCODE_OK &&
               status.current_count >= readers;
      },
      timeout);
}

bool wait_for_writers(dds_entity_t reader, uint32_t writers, std::chrono::milliseconds timeout) {
  return wait_until(
      [&] {
        dds_subscription_matched_status_t status;
        return dds_get_subscription_matched_status(reader, &status) == DDS_RETCODE_OK &&
               status.current_count >= writers;
      },
      timeout);
}

}  // namespace snapplan::idl
