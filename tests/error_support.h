#pragma once
// For tests that assert an argument error's message.
#include <gtest/gtest.h>

#include <string>

#include "dasray/error.h"

namespace dasray::test {

// The message of the dasray::Error of kind argument that `fn` throws ("no error" when it
// throws none).
std::string argument_error_of(auto&& fn) {
  try {
    fn();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::argument);
    return e.what();
  }
  return "no error";
}

}  // namespace dasray::test
