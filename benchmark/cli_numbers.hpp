// Numbers from the command line, read exactly. CLI11 2.1 converts integers with strtoull /
// strtoll in base 0 and floats with strtold: "-1" wraps to 2^64 - 1 for an unsigned option, an
// overflow saturates, "010" is octal and "nan" passes. add_number reads the whole text in base 10
// into the option's own type and checks a range, so a number is either what was typed or an error
// naming the flag.
#pragma once

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include "core/error.hpp"

namespace dspbench::cli {

// --threads and --jobs: each is an OS thread (or process) with its own buffers; beyond this a
// typo, not a machine.
constexpr int kMaxThreads = 256;

template <class T>
std::string number_text(T value) {
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, r.ptr);
}

// `text` as a T in [min, max]; throws Error naming `flag` otherwise.
template <class T>
T parse_number(const std::string& text, const std::string& flag, T min = std::numeric_limits<T>::lowest(),
               T max = std::numeric_limits<T>::max()) {
  static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
  constexpr bool integral = std::is_integral_v<T>;
  const std::string kind = integral ? "an integer" : "a finite number";
  const std::string range = "[" + number_text(min) + ", " + number_text(max) + "]";
  T value{};
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, value);
  if (r.ec == std::errc::result_out_of_range)
    DSP_FAIL(flag << " must be " << kind << " in " << range << ", got '" << text << "' (out of range)");
  DSP_DEMAND(r.ec == std::errc() && r.ptr == end && !text.empty(),
             flag << " must be " << kind << " in " << range << ", got '" << text << "'");
  if constexpr (!integral)
    DSP_DEMAND(std::isfinite(value), flag << " must be " << kind << " in " << range << ", got '" << text << "'");
  DSP_DEMAND(value >= min && value <= max, flag << " must be " << kind << " in " << range << ", got " << text);
  return value;
}

// A CLI11 option that stores parse_number's result in `target`; the default shown in --help is
// target's value when the option is added.
template <class T>
CLI::Option* add_number(CLI::App* app, const std::string& flag, T& target, const std::string& help,
                        T min = std::numeric_limits<T>::lowest(), T max = std::numeric_limits<T>::max()) {
  T* out = &target;
  auto* option = app->add_option_function<std::string>(
      flag, [out, flag, min, max](const std::string& text) { *out = parse_number<T>(text, flag, min, max); }, help);
  option->default_str(number_text(target));
  option->type_name(std::is_integral_v<T> ? (std::is_signed_v<T> ? "INT" : "UINT") : "FLOAT");
  return option;
}

// A boolean option that takes exactly true/false (or 1/0); CLI11 alone also reads "5" or "yes" as true.
inline CLI::Option* add_bool(CLI::App* app, const std::string& flag, bool& target, const std::string& help) {
  bool* out = &target;
  auto* option = app->add_option_function<std::string>(
      flag,
      [out, flag](const std::string& text) {
        DSP_DEMAND(text == "true" || text == "false" || text == "1" || text == "0",
                   flag << " must be true or false, got '" << text << "'");
        *out = text == "true" || text == "1";
      },
      help);
  option->default_str(target ? "true" : "false");
  option->type_name("BOOL");
  return option;
}

}  // namespace dspbench::cli
