#pragma once
// Topic<T>: a typed topic of one domain message type (see MessageTraits in convert.hpp).
#include <string>
#include <string_view>

#include "aben/dds/convert.hpp"
#include "aben/dds/entity.hpp"
#include "aben/dds/error.hpp"
#include "aben/dds/participant.hpp"
#include "aben/dds/qos.hpp"

namespace aben::dds {

template <typename T>
class Topic {
 public:
  using Raw = typename MessageTraits<T>::Raw;

  explicit Topic(const Participant& participant, std::string_view name = MessageTraits<T>::kTopicName,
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
