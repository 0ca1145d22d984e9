// The message a call fails with, for tests that check error text rather than only that
// something threw.
#pragma once

#include <string>

#include "core/error.hpp"

namespace dspbench::testing {

// What `call()` throws as a dspbench::Error, or "(no error)".
inline std::string error_text(auto&& call) {
  try {
    call();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace dspbench::testing
