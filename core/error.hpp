// Error reporting shared by every layer.
//
// DSP_DEMAND is always checked (bad input, broken invariants a user can trigger);
// DSP_ASSERT is checked in debug builds only (internal invariants on hot paths).
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace dspbench {

// Every error the suite raises on purpose; its text is meant for the user.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

namespace detail {
[[noreturn]] inline void raise(const std::string& message) { throw Error(message); }
}  // namespace detail

}  // namespace dspbench

// Usage: DSP_DEMAND(n > 0, "--episodes must be positive, got " << n);
#define DSP_DEMAND(condition, message_stream)                 \
  do {                                                        \
    if (!(condition)) {                                       \
      std::ostringstream dsp_demand_oss_;                     \
      dsp_demand_oss_ << message_stream;                      \
      ::dspbench::detail::raise(dsp_demand_oss_.str());       \
    }                                                         \
  } while (false)

// Always throws; for a branch that only reports an error. The compiler knows it does not return,
// so no return statement follows it.
// Usage: DSP_FAIL("unknown mode '" << mode << "'");
#define DSP_FAIL(message_stream)                                 \
  ::dspbench::detail::raise([&] {                                \
    std::ostringstream dsp_fail_oss_;                            \
    dsp_fail_oss_ << message_stream;                             \
    return dsp_fail_oss_.str();                                  \
  }())

#ifdef NDEBUG
#define DSP_ASSERT(condition, message_stream) \
  do {                                        \
  } while (false)
#else
#define DSP_ASSERT(condition, message_stream) DSP_DEMAND(condition, "internal: " << message_stream)
#endif
