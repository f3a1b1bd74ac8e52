#include "aben/dds/endpoint.hpp"

#include "aben/dds/error.hpp"

namespace aben::dds::detail {
namespace {
Entity make_group(dds_entity_t participant, const std::vector<std::string>& partitions, bool publisher) {
  if (partitions.empty()) return Entity{};
  Qos qos;
  qos.partitions(partitions);
  if (publisher)
    return Entity{check(dds_create_publisher(participant, qos.get(), nullptr), "dds_create_publisher")};
  return Entity{check(dds_create_subscriber(participant, qos.get(), nullptr), "dds_create_subscriber")};
}
}  // namespace

Entity make_publisher(dds_entity_t participant, const std::vector<std::string>& partitions) {
  return make_group(participant, partitions, true);
}
Entity make_subscriber(dds_entity_t participant, const std::vector<std::string>& partitions) {
  return make_group(participant, partitions, false);
}

std::uint32_t matched_count(dds_entity_t endpoint, bool is_writer) {
  if (is_writer) {
    dds_publication_matched_status_t st;
    check(dds_get_publication_matched_status(endpoint, &st), "dds_get_publication_matched_status");
    return st.current_count;
  }
  dds_subscription_matched_status_t st;
  check(dds_get_subscription_matched_status(endpoint, &st), "dds_get_subscription_matched_status");
  return st.current_count;
}

bool wait_for_matched(dds_entity_t endpoint, bool is_writer, std::uint32_t count,
                      std::chrono::nanoseconds timeout) {
  const dds_time_t deadline = dds_time() + timeout.count();
  const dds_entity_t participant = check(dds_get_participant(endpoint), "dds_get_participant");
  Entity waitset{check(dds_create_waitset(participant), "dds_create_waitset")};
  check(dds_set_status_mask(endpoint,
                            is_writer ? DDS_PUBLICATION_MATCHED_STATUS : DDS_SUBSCRIPTION_MATCHED_STATUS),
        "dds_set_status_mask");
  check(dds_waitset_attach(waitset.handle(), endpoint, 0), "dds_waitset_attach");
  while (matched_count(endpoint, is_writer) < count) {
    if (dds_time() >= deadline) {
      (void)dds_waitset_detach(waitset.handle(), endpoint);
      return false;
    }
    check(dds_waitset_wait_until(waitset.handle(), nullptr, 0, deadline), "dds_waitset_wait_until");
  }
  (void)dds_waitset_detach(waitset.handle(), endpoint);
  return true;
}

}  // namespace aben::dds::detail
