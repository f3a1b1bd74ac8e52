#pragma once
// Writer<T>: writes domain values; each write validates and converts with to_msg.
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "aben/dds/convert.hpp"
#include "aben/dds/endpoint.hpp"
#include "aben/dds/entity.hpp"
#include "aben/dds/error.hpp"
#include "aben/dds/participant.hpp"
#include "aben/dds/qos.hpp"
#include "aben/dds/topic.hpp"

namespace aben::dds {

template <typename T>
class Writer {
 public:
  using Raw = typename MessageTraits<T>::Raw;

  // `partitions` puts the writer on its own publisher with those partitions; empty means
  // the default partition.
  Writer(const Participant& participant, const Topic<T>& topic, const Qos& qos = qos_reliable_keep_all(),
         const std::vector<std::string>& partitions = {})
      : topic_name_(topic.name()),
        publisher_(detail::make_publisher(participant.handle(), partitions)),
        writer_(check(dds_create_writer(publisher_ ? publisher_.handle() : participant.handle(),
                                        topic.handle(), qos.get(), nullptr),
                      "dds_create_writer '" + topic_name_ + "'")) {}

  // Validates and converts (std::invalid_argument naming the field), then writes. With a
  // reliable keep-all QoS this blocks while the readers are behind, for at most the QoS's
  // max_blocking_time, then throws Error (DDS_RETCODE_TIMEOUT).
  void write(const T& value) {
    auto sample = to_msg(value);
    write_raw(*sample);
  }

  // Writes, then unregisters the sample's instance. For topics keyed by a per-request id
  // (fetch queries, features, instructions): without it, writer and readers keep one
  // instance record per request ever written. Readers see the data sample as usual (the
  // unregister notification carries no data and Reader::take skips it).
  void write_and_unregister(const T& value) {
    auto sample = to_msg(value);
    write_raw(*sample);
    check(dds_unregister_instance(writer_.handle(), sample.get()),
          "dds_unregister_instance '" + topic_name_ + "'");
  }

  // Writes a generated sample as is, without validation (tests, replay tools).
  void write_raw(const Raw& raw) {
    check(dds_write(writer_.handle(), &raw), "dds_write '" + topic_name_ + "'");
  }

  // Blocks until every written sample is acknowledged by the matched reliable readers.
  bool wait_for_acks(std::chrono::nanoseconds timeout) {
    const dds_return_t rc = dds_wait_for_acks(writer_.handle(), timeout.count());
    if (rc == DDS_RETCODE_TIMEOUT) return false;
    check(rc, "dds_wait_for_acks '" + topic_name_ + "'");
    return true;
  }

  std::uint32_t matched_readers() const { return detail::matched_count(writer_.handle(), true); }
  bool wait_for_readers(std::uint32_t count, std::chrono::nanoseconds timeout) const {
    return detail::wait_for_matched(writer_.handle(), true, count, timeout);
  }

  dds_entity_t handle() const { return writer_.handle(); }
  const std::string& topic_name() const { return topic_name_; }

 private:
  std::string topic_name_;
  Entity publisher_;
  Entity writer_;
};

}  // namespace aben::dds
