#pragma once
// A DDS sample as the bytes on the wire (the serialized payload of an RTPS DATA message): a
// 4-byte encapsulation header, then the sample in CDR. Decoding checks the bytes with
// Cyclone DDS's own normaliser before reading them, as its receive path does, so the fuzz
// target for requests sees what a server would be handed for any bytes a peer sends.
#include <dds/dds.h>

#include <cstdint>
#include <span>
#include <vector>

namespace snapplan::fuzz {

// Little-endian XCDR2 (D_CDR2_LE), what Cyclone's writers send for our appendable types.
std::vector<uint8_t> encode(const void* sample, const dds_topic_descriptor_t& descriptor);

// The sample in `bytes` read into `sample` (zeroed, of descriptor.m_size bytes); false when
// the header is not D_CDR2 (all Cyclone takes for an appendable type) or the normaliser
// rejects the bytes (nothing read).
// A sample read must be freed with dds_sample_free(sample, &descriptor, DDS_FREE_CONTENTS).
bool decode(std::span<const uint8_t> bytes, const dds_topic_descriptor_t& descriptor, void* sample);

}  // namespace snapplan::fuzz
