// The suite's number formats in one place, so result files, tables and recorded options agree.
#pragma once

#include <charconv>
#include <cstdio>
#include <string>

namespace dspbench::text {

// printf's "%.*f": `digits` after the point (NaN prints as printf prints it).
inline std::string fixed(double x, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, x);
  return buffer;
}

// The tables' and curves' two digits: fixed(x, 2), except that a value which rounds to zero from
// below prints "0.00", not "-0.00" (a CI bound of -0.001 is no negative score).
inline std::string two_digits(double x) {
  std::string s = fixed(x, 2);
  if (s == "-0.00") s = "0.00";
  return s;
}

// "%.9g": enough digits for a float to read back exactly.
inline std::string float_text(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", x);
  return buffer;
}

// The shortest text that reads back to the same double ("0.2" stays "0.2").
inline std::string shortest(double x) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, result.ptr);
}

}  // namespace dspbench::text
