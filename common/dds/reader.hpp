#pragma once
// Reader<T>: takes samples and converts them with from_msg; malformed samples are not
// thrown but returned as rejection reasons, so one bad sample never stops a process.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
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
struct Taken {
  std::vector<T> samples;             // valid samples, in reception order
  std::vector<std::string> rejected;  // one reason per malformed sample, naming the field
};

template <typename T>
class Reader {
 public:
  using Raw = typename MessageTraits<T>::Raw;
  static constexpr std::uint32_t kMaxTake = 64;

  Reader(const Participant& participant, const Topic<T>& topic, const Qos& qos = qos_reliable_keep_all(),
         const std::vector<std::string>& partitions = {})
      : topic_name_(topic.name()),
        subscriber_(detail::make_subscriber(participant.handle(), partitions)),
        reader_(check(dds_create_reader(subscriber_ ? subscriber_.handle() : participant.handle(),
                                        topic.handle(), qos.get(), nullptr),
                      "dds_create_reader '" + topic_name_ + "'")),
        condition_(check(dds_create_readcondition(reader_.handle(), DDS_ANY_STATE),
                         "dds_create_readcondition '" + topic_name_ + "'")) {}

  // Takes up to `max_samples` (<= kMaxTake) waiting samples. Uses a reader loan, which is
  // returned before this function returns. With `keep`, samples whose info it refuses are
  // taken and dropped unconverted.
  Taken<T> take(std::uint32_t max_samples = kMaxTake,
                const std::function<bool(const dds_sample_info_t&)>& keep = {}) {
    max_samples = std::clamp<std::uint32_t>(max_samples, 1, kMaxTake);
    void* buffers[kMaxTake] = {nullptr};
    dds_sample_info_t infos[kMaxTake];
    const dds_return_t n = check(dds_take(reader_.handle(), buffers, infos, max_samples, max_samples),
                                 "dds_take '" + topic_name_ + "'");
    Loan loan{reader_.handle(), buffers, n};
    Taken<T> out;
    out.samples.reserve(static_cast<std::size_t>(n));
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;  // dispose / unregister notifications
      if (keep && !keep(infos[i])) continue;
      const Raw& raw = *static_cast<const Raw*>(buffers[i]);
      try {
        out.samples.push_back(from_msg(raw));
      } catch (const std::invalid_argument& e) {
        out.rejected.push_back(describe(raw) + " on '" + topic_name_ + "' rejected: " + e.what());
      }
    }
    return out;
  }

  // Takes until nothing is waiting: on_rejected(reason) for each malformed sample, then
  // on_sample(T&&) for each valid one, batch by batch.
  template <typename OnSample, typename OnRejected>
  void take_all(OnSample&& on_sample, OnRejected&& on_rejected) {
    for (;;) {
      Taken<T> got = take();
      if (got.samples.empty() && got.rejected.empty()) return;
      for (const auto& reason : got.rejected) on_rejected(reason);
      for (auto& value : got.samples) on_sample(std::move(value));
    }
  }

  // A read condition that is triggered while samples are waiting: attach it to a WaitSet.
  dds_entity_t data_condition() const { return condition_.handle(); }

  std::uint32_t matched_writers() const { return detail::matched_count(reader_.handle(), false); }
  bool wait_for_writers(std::uint32_t count, std::chrono::nanoseconds timeout) const {
    return detail::wait_for_matched(reader_.handle(), false, count, timeout);
  }

  dds_entity_t handle() const { return reader_.handle(); }
  const std::string& topic_name() const { return topic_name_; }

 private:
  struct Loan {
    dds_entity_t reader;
    void** buffers;
    dds_return_t count;
    ~Loan() {
      if (count > 0) (void)dds_return_loan(reader, buffers, count);
    }
  };

  std::string topic_name_;
  Entity subscriber_;
  Entity reader_;
  Entity condition_;
};

}  // namespace aben::dds
