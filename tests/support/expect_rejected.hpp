#pragma once
// Expects a call to fail with std::invalid_argument whose message starts with the field it
// names ("FetchQuery.target: ..."): the contract of every validator in aben.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace aben::test {

template <typename Fn>
void expect_rejected(Fn fn, const std::string& field) {
  try {
    fn();
    ADD_FAILURE() << "expected std::invalid_argument naming " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind(field, 0), 0u) << "message was: " << e.what();
  }
}

}  // namespace aben::test
