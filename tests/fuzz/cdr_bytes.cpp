#include "cdr_bytes.h"

#include <dds/ddsi/ddsi_cdrstream.h>

#include <cstring>

namespace snapplan::fuzz {

namespace {

// Encapsulation identifiers (DDS-XTypes 1.3, 7.6.3.1.2): the low bit is little-endian.
// Cyclone accepts for a type only the encoding of its extensibility; our topic types are
// appendable, so only delimited XCDR2 (D_CDR2) reaches deserialisation.
constexpr uint8_t kDelimitedCdr2BigEndian = 0x08, kDelimitedCdr2LittleEndian = 0x09;
constexpr uint32_t kXcdr2 = 2;  // Cyclone's CDR_ENC_VERSION_2

bool host_is_little_endian() {
  const uint16_t one = 1;
  uint8_t first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

}  // namespace

std::vector<uint8_t> encode(const void* sample, const dds_topic_descriptor_t& descriptor) {
  dds_ostreamLE_t stream;
  dds_ostreamLE_init(&stream, 0, kXcdr2);
  dds_stream_writeLE(&stream, static_cast<const char*>(sample), descriptor.m_ops);
  std::vector<uint8_t> bytes = {0x00, kDelimitedCdr2LittleEndian, 0x00, 0x00};
  bytes.insert(bytes.end(), stream.x.m_buffer, stream.x.m_buffer + stream.x.m_index);
  dds_ostreamLE_fini(&stream);
  return bytes;
}

bool decode(std::span<const uint8_t> bytes, const dds_topic_descriptor_t& descriptor, void* sample) {
  if (bytes.size() <= 4 || bytes[0] != 0x00) return false;
  if (bytes[1] != kDelimitedCdr2BigEndian && bytes[1] != kDelimitedCdr2LittleEndian) return false;
  const bool little = (bytes[1] & 1) != 0;
  // The normaliser swaps in place and reads aligned words: a copy on an 8-byte boundary.
  std::vector<uint64_t> aligned((bytes.size() - 4 + 7) / 8);
  std::memcpy(aligned.data(), bytes.data() + 4, bytes.size() - 4);
  const auto size = static_cast<uint32_t>(bytes.size() - 4);
  uint32_t offset = 0;
  char* data = reinterpret_cast<char*>(aligned.data());
  if (!dds_stream_normalize_data(data, &offset, size, little != host_is_little_endian(), kXcdr2,
                                 descriptor.m_ops))
    return false;
  dds_istream_t stream;
  dds_istream_init(&stream, size, data, kXcdr2);
  dds_stream_read(&stream, static_cast<char*>(sample), descriptor.m_ops);
  dds_istream_fini(&stream);
  return true;
}

}  // namespace snapplan::fuzz
