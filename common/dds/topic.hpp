#pragma once
// Topic<T>: a typed topic of one domain message type (see MessageTraits in convert.hpp).
#include <string>
#include <string_view>

#include "dds/convert.hpp"
#include "dds/entity.hpp"
#include "dds/error.hpp"
#include "dds/participant.hpp"
#include "dds/qos.hpp"

namespace aben::dds {

template <typename T>
class Topic {
 public:
  using Raw = typename MessageTraits<T>::Raw;

  explicit Topic(const Participant& participant,
                 std::string_view name = MessageTraits<T>::kTopicName,
                 const Qos& qos = qos_reliable_keep_all())
      : name_(name),
        entity_(check(dds_create_topic(participant.handle(), RawTraits<Raw>::descriptor(), name_.c_str(),
                                       qos.get(), nullptr),
                      "dds_create_topic '" + name_ + "'")) {}

  dds_entity_t handle() const { return entity_.handle(); }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  Entity entity_;
};

}  // namespace aben::dds
