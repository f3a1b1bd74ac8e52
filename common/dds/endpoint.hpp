#pragma once
// Non-template helpers of Writer<T> and Reader<T>.
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "aben/dds/entity.hpp"
#include "aben/dds/qos.hpp"

namespace aben::dds::detail {

// A publisher / subscriber carrying `partitions`, or an empty Entity (use the
// participant) when the list is empty.
Entity make_publisher(dds_entity_t participant, const std::vector<std::string>& partitions);
Entity make_subscriber(dds_entity_t participant, const std::vector<std::string>& partitions);

std::uint32_t matched_count(dds_entity_t endpoint, bool is_writer);
// Blocks on a waitset (publication/subscription-matched status) until at least `count`
// peers match or `timeout` passes; returns whether they matched.
bool wait_for_matched(dds_entity_t endpoint, bool is_writer, std::uint32_t count,
                      std::chrono::nanoseconds timeout);

}  // namespace aben::dds::detail
