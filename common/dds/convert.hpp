#pragma once
// The edge between the generated C types of idl/ and the domain types of common/msg/.
// Nothing outside common/dds touches `_buffer` / `_length`.
//
//   to_msg(domain)  -> Sample<Raw>  validates the domain value, then deep-copies it into a
//                                   generated sample that frees itself (dds_sample_free).
//   from_msg(raw)   -> domain       validates the raw sample (lengths, encodings, enums,
//                                   boxes, NaN) and deep-copies it out.
// Both throw std::invalid_argument whose message starts with the offending field, e.g.
// "FetchQuery.image.data: 1000 bytes, expected 640*480*3 = 921600".
#include <dds/dds.h>

#include <cstring>
#include <string_view>
#include <utility>

#include "aben/dds/topics.hpp"
#include "aben/msg/messages.hpp"
#include "aben_msgs.h"
#include "component_status.h"
#include "diagnostic_msgs.h"
#include "encoded_features.h"
#include "fetch_query.h"
#include "instruction.h"
#include "metric_report.h"
#include "run_control.h"

namespace aben::dds {

// Generated type -> its topic descriptor.
template <typename Raw>
struct RawTraits;
// Domain type -> generated type and its row of the topic table (topics.hpp).
template <typename T>
struct MessageTraits;

#define ABEN_DDS_MESSAGE(Domain, RawType, TopicRow)                               \
  template <>                                                                     \
  struct RawTraits<RawType> {                                                     \
    static const dds_topic_descriptor_t* descriptor() { return &RawType##_desc; } \
  };                                                                              \
  template <>                                                                     \
  struct MessageTraits<Domain> {                                                  \
    using Raw = RawType;                                                          \
    static constexpr const TopicInfo& kTopic = TopicRow;                          \
    static constexpr std::string_view kTopicName = TopicRow.name;                 \
    static constexpr std::string_view kTypeName = #Domain;                        \
  };
ABEN_DDS_MESSAGE(msg::FetchQuery, aben_FetchQuery, topics::kFetchQuery)
ABEN_DDS_MESSAGE(msg::EncodedFeatures, aben_EncodedFeatures, topics::kEncodedFeatures)
ABEN_DDS_MESSAGE(msg::Instruction, aben_Instruction, topics::kInstruction)
ABEN_DDS_MESSAGE(msg::MetricReport, aben_MetricReport, topics::kMetricReport)
ABEN_DDS_MESSAGE(msg::ComponentStatus, aben_ComponentStatus, topics::kComponentStatus)
ABEN_DDS_MESSAGE(msg::RunControl, aben_RunControl, topics::kRunControl)
ABEN_DDS_MESSAGE(msg::ros::FetchQuery, aben_msgs_msg_dds__FetchQuery_, topics::kRosFetchQuery)
ABEN_DDS_MESSAGE(msg::ros::FetchInstruction, aben_msgs_msg_dds__FetchInstruction_,
                 topics::kRosFetchInstruction)
ABEN_DDS_MESSAGE(msg::ros::DiagnosticArray, diagnostic_msgs_msg_dds__DiagnosticArray_,
                 topics::kRosDiagnostics)
#undef ABEN_DDS_MESSAGE

// Owns one generated sample (zero-initialised); its contents are released with
// dds_sample_free(DDS_FREE_CONTENTS) on destruction. Move-only.
template <typename Raw>
class Sample {
 public:
  Sample() { std::memset(&raw_, 0, sizeof raw_); }
  ~Sample() { release(); }
  Sample(const Sample&) = delete;
  Sample& operator=(const Sample&) = delete;
  Sample(Sample&& other) noexcept {
    std::memcpy(&raw_, &other.raw_, sizeof raw_);
    std::memset(&other.raw_, 0, sizeof raw_);
  }
  Sample& operator=(Sample&& other) noexcept {
    if (this != &other) {
      release();
      std::memcpy(&raw_, &other.raw_, sizeof raw_);
      std::memset(&other.raw_, 0, sizeof raw_);
    }
    return *this;
  }

  Raw& operator*() { return raw_; }
  const Raw& operator*() const { return raw_; }
  Raw* operator->() { return &raw_; }
  const Raw* operator->() const { return &raw_; }
  Raw* get() { return &raw_; }
  const Raw* get() const { return &raw_; }

 private:
  void release() noexcept {
    dds_sample_free(&raw_, RawTraits<Raw>::descriptor(), DDS_FREE_CONTENTS);
    std::memset(&raw_, 0, sizeof raw_);
  }
  Raw raw_;
};

Sample<aben_FetchQuery> to_msg(const msg::FetchQuery& in);
Sample<aben_EncodedFeatures> to_msg(const msg::EncodedFeatures& in);
Sample<aben_Instruction> to_msg(const msg::Instruction& in);
Sample<aben_MetricReport> to_msg(const msg::MetricReport& in);
Sample<aben_ComponentStatus> to_msg(const msg::ComponentStatus& in);
Sample<aben_RunControl> to_msg(const msg::RunControl& in);
Sample<aben_msgs_msg_dds__FetchQuery_> to_msg(const msg::ros::FetchQuery& in);
Sample<aben_msgs_msg_dds__FetchInstruction_> to_msg(const msg::ros::FetchInstruction& in);
Sample<diagnostic_msgs_msg_dds__DiagnosticArray_> to_msg(const msg::ros::DiagnosticArray& in);

msg::FetchQuery from_msg(const aben_FetchQuery& in);
msg::EncodedFeatures from_msg(const aben_EncodedFeatures& in);
msg::Instruction from_msg(const aben_Instruction& in);
msg::MetricReport from_msg(const aben_MetricReport& in);
msg::ComponentStatus from_msg(const aben_ComponentStatus& in);
msg::RunControl from_msg(const aben_RunControl& in);
// The ROS face: structure and bounds only (strings, buffers); what the values mean (the image
// encoding, step x height, boxes inside the image) is the gateway's to check.
msg::ros::FetchQuery from_msg(const aben_msgs_msg_dds__FetchQuery_& in);
msg::ros::FetchInstruction from_msg(const aben_msgs_msg_dds__FetchInstruction_& in);
msg::ros::DiagnosticArray from_msg(const diagnostic_msgs_msg_dds__DiagnosticArray_& in);

// A short label of a raw sample for log lines about it ("request 'run/7'").
std::string describe(const aben_FetchQuery& in);
std::string describe(const aben_EncodedFeatures& in);
std::string describe(const aben_Instruction& in);
std::string describe(const aben_MetricReport& in);
std::string describe(const aben_ComponentStatus& in);
std::string describe(const aben_RunControl& in);
std::string describe(const aben_msgs_msg_dds__FetchQuery_& in);
std::string describe(const aben_msgs_msg_dds__FetchInstruction_& in);
std::string describe(const diagnostic_msgs_msg_dds__DiagnosticArray_& in);

// Test and tool helpers that write raw buffers, so nothing else needs `_buffer`.
void set_bytes(dds_sequence_octet& seq, const void* data, std::size_t size);
void set_string(char*& field, std::string_view value);

}  // namespace aben::dds
