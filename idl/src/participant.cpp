#include "snapplan/idl/participant.h"

#include <dds/security/dds_security_api_defs.h>

#include <cctype>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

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

std::string client_partition(const std::string& client_id) { return kClientPartitionPrefix + client_id; }

std::string client_id_problem(const std::string& client_id) {
  if (client_id.empty()) return "is empty";
  if (client_id.size() > kMaxClientIdLength)
    return "is " + std::to_string(client_id.size()) + " characters long (at most " +
           std::to_string(kMaxClientIdLength) + ")";
  for (const char c : client_id)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-' || c == '/'))
      return "has a character other than letters, digits and _ . - /";
  if (client_id.front() == '/' || client_id.back() == '/' || client_id.find("//") != std::string::npos)
    return "begins or ends with /, or has // in it";
  return "";
}

Security Security::in_directory(const std::string& directory, const std::string& identity) {
  const std::string at = directory + "/";
  return {at + "ca.pem", at + identity + ".pem", at + identity + ".key",
          at + "ca.pem", at + "governance.p7s",  at + "permissions.p7s"};
}

namespace {

// The participant QoS that loads Cyclone's three security plugins with these files.
dds_qos_t* security_qos(const Security& security) {
  const std::pair<const char*, const std::string*> files[] = {
      {DDS_SEC_PROP_AUTH_IDENTITY_CA, &security.identity_ca},
      {DDS_SEC_PROP_AUTH_IDENTITY_CERT, &security.identity_certificate},
      {DDS_SEC_PROP_AUTH_PRIV_KEY, &security.private_key},
      {DDS_SEC_PROP_ACCESS_PERMISSIONS_CA, &security.permissions_ca},
      {DDS_SEC_PROP_ACCESS_GOVERNANCE, &security.governance},
      {DDS_SEC_PROP_ACCESS_PERMISSIONS, &security.permissions}};
  for (const auto& [property, path] : files)
    if (!std::ifstream(*path))
      throw std::runtime_error("DDS Security: cannot read " + *path + " (" + property + ")");
  dds_qos_t* qos = dds_create_qos();
  const char* const plugins[][4] = {
      {DDS_SEC_PROP_AUTH_LIBRARY_PATH, "dds_security_auth", DDS_SEC_PROP_AUTH_LIBRARY_INIT, "authentication"},
      {DDS_SEC_PROP_ACCESS_LIBRARY_PATH, "dds_security_ac", DDS_SEC_PROP_ACCESS_LIBRARY_INIT,
       "access_control"},
      {DDS_SEC_PROP_CRYPTO_LIBRARY_PATH, "dds_security_crypto", DDS_SEC_PROP_CRYPTO_LIBRARY_INIT, "crypto"}};
  for (const auto& plugin : plugins) {
    dds_qset_prop(qos, plugin[0], plugin[1]);
    dds_qset_prop(qos, plugin[2], (std::string("init_") + plugin[3]).c_str());
    std::string finalize(plugin[2]);  // "dds.sec.X.library.init" -> "dds.sec.X.library.finalize"
    finalize.replace(finalize.size() - 4, 4, "finalize");
    dds_qset_prop(qos, finalize.c_str(), (std::string("finalize_") + plugin[3]).c_str());
  }
  for (const auto& [property, path] : files) dds_qset_prop(qos, property, ("file:" + *path).c_str());
  return qos;
}

}  // namespace

Participant::Participant(uint32_t domain, const std::optional<Security>& security) {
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
  dds_qos_t* qos = security ? security_qos(*security) : nullptr;
  const dds_entity_t participant = dds_create_participant(domain, qos, nullptr);
  if (qos) dds_delete_qos(qos);
  // Cyclone's receive threads outlive the participants (the domains live as long as the
  // process) and decrypt with OpenSSL to the end, while OpenSSL frees its state in an exit
  // handler: 2 of 6 secured processes crashed at exit. Handlers run in reverse order, and
  // OpenSSL registers its own when the plugins first load, so this one, registered after the
  // first participant (a CYCLONEDDS_URI may hold security too) and again after the first
  // secured one, stops Cyclone first.
  const auto shut_down_cyclone = [] { return std::atexit([] { dds_delete(DDS_CYCLONEDDS_HANDLE); }) == 0; };
  static const bool after_first = shut_down_cyclone();
  (void)after_first;
  if (security) {
    static const bool after_first_secured = shut_down_cyclone();
    (void)after_first_secured;
  }
  participant_ = Entity(check(participant, std::string("cannot create a DDS participant on domain ") +
                                               std::to_string(domain) +
                                               (security ? " with DDS Security (see the log above)" : "")));
}

namespace {

dds_qos_t* service_qos(const EndpointQos& endpoint) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, endpoint.depth);
  dds_qset_durability(qos, endpoint.durable ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  if (!endpoint.partition.empty()) dds_qset_partition1(qos, endpoint.partition.c_str());
  return qos;
}

// The reason an endpoint of `topic` could not be created.
std::string endpoint_failure(const char* endpoint, dds_entity_t topic, const EndpointQos& qos,
                             dds_return_t code) {
  char name[256] = "";
  dds_get_name(topic, name, sizeof name);
  return std::string("cannot create a ") + endpoint + " of " + name +
         (qos.partition.empty() ? "" : " in partition " + qos.partition) +
         (code == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY ? " (the DDS Security permissions do not allow it)"
                                                      : "");
}

}  // namespace

dds_entity_t create_topic(const Participant& participant, const dds_topic_descriptor_t* type,
                          const char* name) {
  dds_qos_t* qos = service_qos({});
  const dds_entity_t topic = dds_create_topic(participant.get(), type, name, qos, nullptr);
  dds_delete_qos(qos);
  return check(topic, std::string("cannot create topic ") + name);
}

dds_entity_t create_reader(const Participant& participant, dds_entity_t topic, const EndpointQos& endpoint) {
  dds_qos_t* qos = service_qos(endpoint);
  const dds_entity_t reader = dds_create_reader(participant.get(), topic, qos, nullptr);
  dds_delete_qos(qos);
  return check(reader, endpoint_failure("reader", topic, endpoint, reader));
}

dds_entity_t create_writer(const Participant& participant, dds_entity_t topic, const EndpointQos& endpoint) {
  dds_qos_t* qos = service_qos(endpoint);
  const dds_entity_t writer = dds_create_writer(participant.get(), topic, qos, nullptr);
  dds_delete_qos(qos);
  return check(writer, endpoint_failure("writer", topic, endpoint, writer));
}

std::optional<std::vector<std::string>> writer_partitions(dds_entity_t reader,
                                                          dds_instance_handle_t publication) {
  dds_builtintopic_endpoint_t* endpoint = dds_get_matched_publication_data(reader, publication);
  if (!endpoint) return std::nullopt;
  std::vector<std::string> partitions;
  uint32_t count = 0;
  char** names = nullptr;
  if (endpoint->qos && dds_qget_partition(endpoint->qos, &count, &names)) {
    for (uint32_t i = 0; i < count; ++i) {
      partitions.emplace_back(names[i]);
      dds_free(names[i]);
    }
    dds_free(names);
  }
  dds_builtintopic_free_endpoint(endpoint);
  return partitions;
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
