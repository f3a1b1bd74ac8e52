#pragma once
// The one error type of the DDS layer and the one way to check a Cyclone return code.
#include <dds/dds.h>

#include <stdexcept>
#include <string>
#include <string_view>

namespace aben::dds {

// A failed Cyclone DDS call: what() is "<what>: <dds_strretcode(code)>".
class Error : public std::runtime_error {
 public:
  Error(dds_return_t code, std::string_view what);
  dds_return_t code() const noexcept { return code_; }

 private:
  dds_return_t code_;
};

// Returns rc unchanged when it is >= 0 (entity handles and counts are non-negative) and
// throws Error(rc, what) otherwise.
inline dds_return_t check(dds_return_t rc, std::string_view what) {
  if (rc < 0) throw Error(rc, what);
  return rc;
}

}  // namespace aben::dds
