#pragma once
// A ROS 2 client of aben-gateway on Fast DDS, set up as rmw_fastrtps would talk on a
// loopback-only host: UDPv4 on 127.0.0.1 only (no shared memory, no multicast), discovery by the
// initial peer 127.0.0.1, ROS 2 topic names ("rt/...") and the rosidl DDS type names.
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "aben_msgs/msg/FetchInstruction_.h"
#include "aben_msgs/msg/FetchQuery_.h"

namespace eprosima::fastdds::dds {
class DomainParticipant;
class Publisher;
class Subscriber;
class Topic;
class DataWriter;
class DataReader;
}  // namespace eprosima::fastdds::dds

namespace aben::ros2 {

inline constexpr const char* kFetchQueryTopic = "rt/aben/fetch_query";
inline constexpr const char* kFetchInstructionTopic = "rt/aben/fetch_instruction";

// The QoS the queries are published with: ROS 2's default profile (reliable, volatile, keep
// last 10) or its sensor-data profile (best effort, volatile, keep last 5). Answers are always
// read with the default profile.
enum class QueryQos { kDefault, kSensorData };

// Whether the reliable query writer piggybacks a HEARTBEAT on its DATA_FRAGs, as Fast DDS (and so
// rmw_fastrtps) does by default. Cyclone 0.10 takes the first HEARTBEAT it sees from a writer as
// where that writer's data starts: when Fast DDS's initial HEARTBEAT reaches the gateway before
// the gateway has processed the writer's discovery data, the next one, piggybacked after the
// first fragments of the first query, makes the gateway's readers skip that query and
// acknowledge it, so it is never resent (about one fresh peer in three here). Off, the first
// query's fragments all come before any HEARTBEAT and it is delivered.
enum class HeartbeatPiggyback { kOff, kOn };

class FetchPeer {
 public:
  // Throws std::runtime_error naming the entity Fast DDS refused to create.
  FetchPeer(int domain_id, QueryQos query_qos, HeartbeatPiggyback piggyback);

  // Blocks until this peer's writer matched the gateway's query reader and its reader the
  // gateway's instruction writer; false on timeout. (The gateway may match this reader a moment
  // later than this side sees it; its answer takes a decode, much longer.)
  // True once the query writer has matched `query_readers` readers (the gateway's, and any
  // recorder's that must see every query) and the instruction reader a writer.
  bool wait_for_gateway(std::chrono::milliseconds timeout, int query_readers = 1);

  void send(aben_msgs::msg::dds_::FetchQuery_& query);

  // The answer to `query_id`, or nothing when none came within `timeout`. Answers to other
  // queries (late ones of a query that timed out) are dropped.
  std::optional<aben_msgs::msg::dds_::FetchInstruction_> wait_for_answer(const std::string& query_id,
                                                                         std::chrono::milliseconds timeout);

 private:
  // Deletes the participant with everything it created (the pointers below).
  struct ParticipantDeleter {
    void operator()(eprosima::fastdds::dds::DomainParticipant* participant) const;
  };
  std::unique_ptr<eprosima::fastdds::dds::DomainParticipant, ParticipantDeleter> participant_;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  eprosima::fastdds::dds::Topic* query_topic_ = nullptr;
  eprosima::fastdds::dds::Topic* instruction_topic_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

}  // namespace aben::ros2
