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

// The rule for names that may become file names or reach a script (artefacts, figures, profiles,
// and every name a results row carries): 1-64 ASCII letters, digits, '_' or '-', not starting
// with '-'. No separator, dot, quote, space or control character.
inline bool is_plain_name(const std::string& s) {
  if (s.empty() || s.size() > 64 || s[0] == '-') return false;
  for (const char c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') return false;
  return true;
}
constexpr const char* kPlainNameRule = "1-64 letters, digits, '_' or '-' (not starting with '-')";

// What is wrong with `s` as display text that a grid gives (a label, a caption), or "": no
// control character (a newline included), and for a label (`quotes_allowed` false) no quote
// either, since labels are also legends, CSV fields and HTML attributes.
inline std::string display_text_problem(const std::string& s, bool quotes_allowed) {
  for (const char c : s) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) return "holds a control character (a newline, tab or the like)";
    if (!quotes_allowed && (c == '\'' || c == '"')) return "holds a quote";
  }
  return "";
}

// `s` with every byte outside printable ASCII as \xNN: a name quoted in a message stays one
// line of valid text whatever the file held.
inline std::string printable(const std::string& s) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (const char c : s) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte < 0x7f) out += c;
    else out += std::string("\\x") + hex[byte >> 4] + hex[byte & 15];
  }
  return out;
}

// Whether `s` is well-formed UTF-8 (what JSON output needs of every name in it).
inline bool is_utf8(const std::string& s) {
  for (size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    const size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xe ? 3 : (c >> 3) == 0x1e ? 4 : 0;
    if (n == 0 || i + n > s.size() || (n == 2 && c < 0xc2)) return false;
    for (size_t k = 1; k < n; ++k)
      if ((static_cast<unsigned char>(s[i + k]) >> 6) != 0x2) return false;
    if (n == 3) {  // no overlong form, no surrogate
      const auto c1 = static_cast<unsigned char>(s[i + 1]);
      if ((c == 0xe0 && c1 < 0xa0) || (c == 0xed && c1 >= 0xa0)) return false;
    }
    if (n == 4) {  // no overlong form, nothing above U+10FFFF
      const auto c1 = static_cast<unsigned char>(s[i + 1]);
      if ((c == 0xf0 && c1 < 0x90) || c > 0xf4 || (c == 0xf4 && c1 >= 0x90)) return false;
    }
    i += n;
  }
  return true;
}

// The first letter in upper case ("gaussian" → "Gaussian").
inline std::string capitalised(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

}  // namespace dspbench::text
