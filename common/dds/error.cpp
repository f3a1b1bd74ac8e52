#include "aben/dds/error.hpp"

namespace aben::dds {

Error::Error(dds_return_t code, std::string_view what)
    : std::runtime_error(std::string(what) + ": " + dds_strretcode(code)), code_(code) {}

}  // namespace aben::dds
