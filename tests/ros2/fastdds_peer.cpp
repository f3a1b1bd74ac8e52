#include "fastdds_peer.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <iostream>
#include <stdexcept>

#include "aben_msgs/msg/FetchInstruction_PubSubTypes.h"
#include "aben_msgs/msg/FetchQuery_PubSubTypes.h"

namespace aben::ros2 {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps;
using aben_msgs::msg::dds_::FetchInstruction_;
using aben_msgs::msg::dds_::FetchInstruction_PubSubType;
using aben_msgs::msg::dds_::FetchQuery_;
using aben_msgs::msg::dds_::FetchQuery_PubSubType;

// Cyclone participants on this host take participant indices 0..N; the initial peer covers the
// ports of the first 32.
constexpr uint32_t kInitialPeersRange = 32;

template <typename T>
T* created(T* entity, const char* what) {
  if (entity == nullptr) throw std::runtime_error(std::string("fastdds peer: cannot create the ") + what);
  return entity;
}

frtps::Duration_t to_duration(std::chrono::milliseconds ms) {
  return frtps::Duration_t(static_cast<int32_t>(ms.count() / 1000),
                           static_cast<uint32_t>(ms.count() % 1000) * 1000000u);
}

// 127.0.0.1 with port 0: Fast DDS fills in the port of the participant's id.
frtps::rtps::Locator_t loopback_locator() {
  frtps::rtps::Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  frtps::rtps::IPLocator::setIPv4(locator, 127, 0, 0, 1);
  return locator;
}

fdds::DomainParticipantQos loopback_participant_qos() {
  fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
  qos.name("aben_ros2_peer");
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back("127.0.0.1");
  udp->maxInitialPeersRange = kInitialPeersRange;
  qos.transport().use_builtin_transports = false;  // no shared memory: Cyclone does not speak it
  qos.transport().user_transports.push_back(udp);
  // Unicast locators given explicitly: Fast DDS then announces and listens on no multicast.
  qos.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(loopback_locator());
  qos.wire_protocol().default_unicast_locator_list.push_back(loopback_locator());
  qos.wire_protocol().builtin.initialPeersList.push_back(loopback_locator());
  return qos;
}

fdds::DataWriterQos query_writer_qos(QueryQos profile, HeartbeatPiggyback piggyback) {
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  const bool sensor = profile == QueryQos::kSensorData;
  qos.reliability().kind = sensor ? fdds::BEST_EFFORT_RELIABILITY_QOS : fdds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = sensor ? 5 : 10;
  qos.reliable_writer_qos().disable_heartbeat_piggyback = piggyback == HeartbeatPiggyback::kOff;
  // Unbounded sequences (the image): payloads sized per sample, as rmw_fastrtps does.
  qos.endpoint().history_memory_policy = frtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  return qos;
}

fdds::DataReaderQos instruction_reader_qos() {
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 10;
  qos.endpoint().history_memory_policy = frtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  return qos;
}

}  // namespace

void FetchPeer::ParticipantDeleter::operator()(fdds::DomainParticipant* participant) const {
  participant->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
}

FetchPeer::FetchPeer(int domain_id, QueryQos query_qos, HeartbeatPiggyback piggyback)
    : participant_(created(fdds::DomainParticipantFactory::get_instance()->create_participant(
                               static_cast<fdds::DomainId_t>(domain_id), loopback_participant_qos()),
                           "participant")) {
  fdds::TypeSupport query_type(new FetchQuery_PubSubType());
  fdds::TypeSupport instruction_type(new FetchInstruction_PubSubType());
  if (query_type.register_type(participant_.get()) != ReturnCode_t::RETCODE_OK ||
      instruction_type.register_type(participant_.get()) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("fastdds peer: cannot register the aben_msgs types");
  }
  query_topic_ = created(
      participant_->create_topic(kFetchQueryTopic, query_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT),
      "query topic");
  instruction_topic_ =
      created(participant_->create_topic(kFetchInstructionTopic, instruction_type.get_type_name(),
                                         fdds::TOPIC_QOS_DEFAULT),
              "instruction topic");
  publisher_ = created(participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT), "publisher");
  subscriber_ = created(participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT), "subscriber");
  writer_ = created(publisher_->create_datawriter(query_topic_, query_writer_qos(query_qos, piggyback)),
                    "query writer");
  reader_ = created(subscriber_->create_datareader(instruction_topic_, instruction_reader_qos()),
                    "instruction reader");
}

bool FetchPeer::wait_for_gateway(std::chrono::milliseconds timeout, int query_readers) {
  fdds::StatusCondition& written = writer_->get_statuscondition();
  fdds::StatusCondition& read = reader_->get_statuscondition();
  written.set_enabled_statuses(fdds::StatusMask::publication_matched());
  read.set_enabled_statuses(fdds::StatusMask::subscription_matched());
  fdds::WaitSet waitset;
  waitset.attach_condition(written);
  waitset.attach_condition(read);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    fdds::PublicationMatchedStatus publication;
    fdds::SubscriptionMatchedStatus subscription;
    writer_->get_publication_matched_status(publication);
    reader_->get_subscription_matched_status(subscription);
    if (publication.current_count >= query_readers && subscription.current_count > 0) return true;
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    fdds::ConditionSeq triggered;
    waitset.wait(triggered, to_duration(left));
  }
}

void FetchPeer::send(FetchQuery_& query) {
  if (!writer_->write(&query))
    throw std::runtime_error("fastdds peer: writing query " + query.query_id_() + " failed");
}

std::optional<FetchInstruction_> FetchPeer::wait_for_answer(const std::string& query_id,
                                                            std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    FetchInstruction_ answer;
    fdds::SampleInfo info;
    while (reader_->take_next_sample(&answer, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (answer.query_id_() == query_id) return answer;
      std::cerr << "fastdds peer: dropping an answer to " << answer.query_id_() << " while waiting for "
                << query_id << "\n";
    }
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0 || !reader_->wait_for_unread_message(to_duration(left))) return std::nullopt;
  }
}

}  // namespace aben::ros2
