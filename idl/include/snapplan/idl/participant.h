#pragma once
// Small RAII types over Cyclone DDS 0.10's C API (Debian ships no C++ binding): entities, a
// loopback-only participant, readers and writers with the service's QoS. Apart from the
// service's types (dds.h), so that a program with types of its own uses them too (the
// older client of tests/server/older_client.cpp).
//
// Loopback only, always (docs/dependencies.md): unless the user set CYCLONEDDS_URI, every
// participant we open lives in a domain created with kLoopbackConfig — the `lo` interface,
// no multicast, 127.0.0.1 as the only peer.
#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace snapplan::idl {

extern const char* const kLoopbackConfig;

// The service's topic names (their types and topics: dds.h).
inline constexpr const char* kRequestTopic = "snapplan_PlanRequest";
inline constexpr const char* kReplyTopic = "snapplan_PlanReply";
inline constexpr const char* kCancelTopic = "snapplan_CancelRequest";
inline constexpr const char* kStatusTopic = "snapplan_ServerStatus";

// Each client's requests, cancels and replies travel in a partition of its own,
// "snapplan/client/<client id>"; servers read requests and cancels from every partition
// under "snapplan/client/" and write each reply into its client's. Under DDS Security the
// permissions document grants each identity only its own partitions, so that no other
// participant can read its replies or speak for it (docs/security.md).
inline constexpr const char* kClientPartitionPrefix = "snapplan/client/";
inline constexpr const char* kEveryClientPartition = "snapplan/client/*";  // a server's readers
inline constexpr size_t kMaxClientIdLength = 128;
std::string client_partition(const std::string& client_id);
// Why `client_id` cannot name a client ("" when it can): 1 to kMaxClientIdLength letters,
// digits and `_ . - /`, `/` neither first, last nor doubled (no partition wildcards).
std::string client_id_problem(const std::string& client_id);

// The files of a participant's DDS Security (Cyclone's authentication, access-control and
// cryptographic plugins, docs/security.md), as paths.
struct Security {
  std::string identity_ca, identity_certificate, private_key;  // authentication
  std::string permissions_ca, governance, permissions;         // access control (signed, .p7s)
  // The layout scripts/make-security.sh writes: DIR/ca.pem for both CAs, DIR/NAME.pem,
  // DIR/NAME.key, DIR/governance.p7s, DIR/permissions.p7s.
  static Security in_directory(const std::string& directory, const std::string& identity);
};

// An owned DDS entity, deleted (with its children) on destruction.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  ~Entity() { reset(); }
  Entity(Entity&& other) noexcept : handle_(other.handle_) { other.handle_ = 0; }
  Entity& operator=(Entity&& other) noexcept;
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  dds_entity_t get() const { return handle_; }
  void reset();

 private:
  dds_entity_t handle_ = 0;
};

// A participant on `domain` (0–232), loopback-only unless CYCLONEDDS_URI is set (the
// loopback domain is created once per process and lives as long as the process); with
// `security`, authenticated and access-controlled by those files (which are checked to be
// readable first). Throws std::runtime_error with the reason when it cannot be created.
class Participant {
 public:
  explicit Participant(uint32_t domain, const std::optional<Security>& security = std::nullopt);
  dds_entity_t get() const { return participant_.get(); }

 private:
  Entity participant_;
};

// A topic of `type` named `name`, with the QoS of every service reader and writer: reliable,
// keep-last, volatile.
dds_entity_t create_topic(const Participant& participant, const dds_topic_descriptor_t* type,
                          const char* name);
// A reader's or writer's QoS beyond reliability: history depth, transient-local (`durable`:
// a late reader gets the writer's last `depth` samples) and its partition ("" the default).
struct EndpointQos {
  int depth = 256;
  bool durable = false;
  std::string partition = {};
};
// Throw std::runtime_error naming the topic and partition (and "not allowed by security"
// when the permissions refuse them).
dds_entity_t create_reader(const Participant& participant, dds_entity_t topic, const EndpointQos& qos = {});
dds_entity_t create_writer(const Participant& participant, dds_entity_t topic, const EndpointQos& qos = {});

// Waits until `writer` has at least `readers` matched readers (a reply written before the
// peer's reader matched can be lost, docs/dependencies.md); false on timeout.
bool wait_for_readers(dds_entity_t writer, uint32_t readers, std::chrono::milliseconds timeout);
bool wait_for_writers(dds_entity_t reader, uint32_t writers, std::chrono::milliseconds timeout);

// Takes every available sample of a reader (up to 16 per call), calls `use(sample)` — or
// `use(sample, info)` — on the valid ones (a sample without data marks a writer gone) and
// returns the loan.
template <class T, class Use>
int take_each(dds_entity_t reader, Use use) {
  void* samples[16] = {};
  dds_sample_info_t infos[16];
  const int count = dds_take(reader, samples, infos, 16, 16);
  for (int i = 0; i < count; ++i) {
    if (!infos[i].valid_data) continue;
    if constexpr (std::is_invocable_v<Use, const T&, const dds_sample_info_t&>)
      use(*static_cast<const T*>(samples[i]), infos[i]);
    else
      use(*static_cast<const T*>(samples[i]));
  }
  if (count > 0) dds_return_loan(reader, samples, count);
  return count;
}

// Takes every available sample of a reader (up to 16 per call) into memory of our own rather
// than a loan, so that it may outlive the take and move to another thread:
// `use(std::shared_ptr<const T>, info)` on each valid one. A sample is freed, contents and all,
// with the type's descriptor when its last owner lets go.
template <class T, class Use>
int take_owned(dds_entity_t reader, const dds_topic_descriptor_t& descriptor, Use use) {
  void* samples[16];
  for (void*& sample : samples) sample = dds_alloc(descriptor.m_size);  // zeroed
  dds_sample_info_t infos[16];
  const int count = dds_take(reader, samples, infos, 16, 16);
  for (int i = 0; i < 16; ++i) {
    const std::shared_ptr<const T> owned(static_cast<T*>(samples[i]), [&descriptor](const T* sample) {
      dds_sample_free(const_cast<T*>(sample), &descriptor, DDS_FREE_ALL);
    });
    if (i < count && infos[i].valid_data) use(owned, infos[i]);
  }
  return count;
}

// The partitions of the remote writer of a sample `reader` took (its publication handle
// from the sample info); nullopt when the writer is no longer known.
std::optional<std::vector<std::string>> writer_partitions(dds_entity_t reader,
                                                          dds_instance_handle_t publication);

// Throws std::runtime_error(what + Cyclone's message) when `code` is an error.
dds_return_t check(dds_return_t code, const std::string& what);

}  // namespace snapplan::idl
