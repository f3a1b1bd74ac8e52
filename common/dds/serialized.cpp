#include "aben/dds/serialized.hpp"

#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "aben/dds/endpoint.hpp"
#include "aben/dds/error.hpp"

namespace aben::dds {

SerializedReader::SerializedReader(const Participant& participant, const dds_topic_descriptor_t* descriptor,
                                   const std::string& topic_name, const Qos& qos,
                                   const std::vector<std::string>& partitions)
    : topic_name_(topic_name),
      topic_(check(dds_create_topic(participant.handle(), descriptor, topic_name.c_str(),
                                    qos_reliable_keep_all().get(), nullptr),
                   "dds_create_topic '" + topic_name + "'")),
      subscriber_(detail::make_subscriber(participant.handle(), partitions)),
      reader_(check(dds_create_reader(subscriber_ ? subscriber_.handle() : participant.handle(),
                                      topic_.handle(), qos.get(), nullptr),
                    "dds_create_reader '" + topic_name + "'")),
      condition_(check(dds_create_readcondition(reader_.handle(), DDS_ANY_STATE),
                       "dds_create_readcondition '" + topic_name + "'")) {}

std::vector<SerializedSample> SerializedReader::take(std::uint32_t max_samples) {
  constexpr std::uint32_t kMax = 64;
  max_samples = std::clamp<std::uint32_t>(max_samples, 1, kMax);
  ddsi_serdata* data[kMax] = {nullptr};
  dds_sample_info_t infos[kMax];
  const dds_return_t n = check(dds_takecdr(reader_.handle(), data, max_samples, infos, DDS_ANY_STATE),
                               "dds_takecdr '" + topic_name_ + "'");
  std::vector<SerializedSample> out;
  for (dds_return_t i = 0; i < n; ++i) {
    if (infos[i].valid_data) {
      // ddsi_serdata_size counts the 4-byte encapsulation header, and to_ser copies from it on.
      SerializedSample s;
      s.cdr.resize(ddsi_serdata_size(data[i]));
      ddsi_serdata_to_ser(data[i], 0, s.cdr.size(), s.cdr.data());
      s.source_time_ns = infos[i].source_timestamp;
      out.push_back(std::move(s));
    }
    ddsi_serdata_unref(data[i]);
  }
  return out;
}

int xcdr_version_of(std::span<const std::uint8_t> cdr) {
  if (cdr.size() < 4)
    throw std::invalid_argument("serialized sample of " + std::to_string(cdr.size()) +
                                " byte(s) has no 4-byte encapsulation header");
  const unsigned id = (static_cast<unsigned>(cdr[0]) << 8) | cdr[1];  // big-endian on the wire
  if (id <= 0x0003) return 1;                                         // CDR_BE/LE, PL_CDR_BE/LE
  if (id >= 0x0006 && id <= 0x000b) return 2;                         // CDR2, D_CDR2, PL_CDR2 (BE/LE)
  char text[8];
  std::snprintf(text, sizeof text, "0x%04x", id);
  throw std::invalid_argument(std::string("unknown CDR representation identifier ") + text);
}

DecodedSample::DecodedSample(const dds_topic_descriptor_t* descriptor, std::span<const std::uint8_t> cdr)
    : descriptor_(descriptor) {
  const int version = xcdr_version_of(cdr);
  const bool little_endian = (cdr[1] & 1u) != 0;  // odd identifiers are little-endian
  const bool swap = little_endian != (DDSRT_ENDIAN == DDSRT_LITTLE_ENDIAN);
  const std::uint32_t padding = cdr[3] & 3u;  // options: bytes of padding at the end
  if (cdr.size() - 4 < padding) throw std::invalid_argument("serialized sample shorter than its padding");
  const auto size = static_cast<std::uint32_t>(cdr.size() - 4 - padding);
  // Normalisation works in place (byte swapping) on 8-byte aligned data, as a reader's buffer is.
  std::vector<std::uint64_t> buffer((size + 7) / 8);
  std::memcpy(buffer.data(), cdr.data() + 4, size);
  char* payload = reinterpret_cast<char*>(buffer.data());
  std::uint32_t end = 0;
  if (!dds_stream_normalize_data(payload, &end, size, swap, static_cast<std::uint32_t>(version),
                                 descriptor->m_ops))
    throw std::invalid_argument(std::string("serialized sample is not a valid ") + descriptor->m_typename +
                                " (XCDR" + std::to_string(version) + ", " + std::to_string(cdr.size()) +
                                " bytes)");
  sample_ = dds_alloc(descriptor->m_size);  // zeroed, as dds_stream_read expects
  dds_istream_t is{reinterpret_cast<const unsigned char*>(payload), size, 0,
                   static_cast<std::uint32_t>(version)};
  (void)dds_stream_read(&is, static_cast<char*>(sample_), descriptor->m_ops);
}

DecodedSample::~DecodedSample() {
  if (sample_) dds_sample_free(sample_, descriptor_, DDS_FREE_ALL);
}

}  // namespace aben::dds
