#pragma once
// Samples as the wire carries them: the CDR bytes with their 4-byte encapsulation header (the
// RTPS SerializedPayload: representation id, options), which is what rosbag2 stores and what
// MCAP's "cdr" message encoding means. For recorders and players that must not re-encode.
#include <dds/dds.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "aben/dds/entity.hpp"
#include "aben/dds/participant.hpp"
#include "aben/dds/qos.hpp"

namespace aben::dds {

struct SerializedSample {
  std::vector<std::uint8_t> cdr;    // encapsulation header + payload, as the writer sent it
  std::int64_t source_time_ns = 0;  // the writer's source timestamp (CLOCK_REALTIME at write)
};

// A reader of any topic whose type `descriptor` describes (an idlc-generated *_desc) that takes
// samples serialized (dds_takecdr), never converted.
class SerializedReader {
 public:
  SerializedReader(const Participant& participant, const dds_topic_descriptor_t* descriptor,
                   const std::string& topic_name, const Qos& qos, const std::vector<std::string>& partitions);
  // Up to `max_samples` valid samples (dispose / unregister notifications are skipped).
  std::vector<SerializedSample> take(std::uint32_t max_samples = 64);
  dds_entity_t data_condition() const { return condition_.handle(); }
  const std::string& topic_name() const { return topic_name_; }

 private:
  std::string topic_name_;
  Entity topic_, subscriber_, reader_, condition_;
};

// The CDR version of serialized bytes from their encapsulation header: 1 (XCDR1: CDR_LE/BE,
// PL_CDR_LE/BE) or 2 (XCDR2: CDR2, D_CDR2, PL_CDR2); throws std::invalid_argument for anything
// else or fewer than 4 bytes.
int xcdr_version_of(std::span<const std::uint8_t> cdr);

// A generated sample decoded from serialized bytes (either byte order, XCDR1 or XCDR2): the bytes
// are first checked against the type by Cyclone's own validation (dds_stream_normalize_data, what
// a reader does to received data), so malformed bytes throw std::invalid_argument instead of
// being read. Owns the sample (dds_sample_free).
class DecodedSample {
 public:
  DecodedSample(const dds_topic_descriptor_t* descriptor, std::span<const std::uint8_t> cdr);
  ~DecodedSample();
  DecodedSample(const DecodedSample&) = delete;
  DecodedSample& operator=(const DecodedSample&) = delete;
  const void* get() const { return sample_; }

 private:
  const dds_topic_descriptor_t* descriptor_;
  void* sample_ = nullptr;
};

}  // namespace aben::dds
