// Text helpers shared by the grid readers and the report: template filling and name casing.
#pragma once

#include <cctype>
#include <string>

namespace dspbench::text {

// Every occurrence of `from` in `text` replaced by `to`, left to right; a replacement is not
// searched again (so `to` may contain `from`).
inline std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  if (from.empty()) return text;
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

// The first letter in upper case ("gaussian" → "Gaussian").
inline std::string capitalised(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

}  // namespace dspbench::text
