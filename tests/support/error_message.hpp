#pragma once
// The message of the error a call throws, for tests that check what an error names.
#include <string>

namespace aben::test {

// What `call()` throws as an `Error`, or "no error" when it returns (another exception passes).
template <typename Error, typename Call>
std::string error_message(Call&& call) {
  try {
    call();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace aben::test
