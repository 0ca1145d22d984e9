// The one way a string reaches a gnuplot script: as a single-quoted literal. Names and labels come
// from results directories and grids, which may be someone else's, so nothing in them may end the
// literal (a quote), end the command (a newline) or be read as markup.
#pragma once

#include <string>

namespace dspbench::report {

// `s` as a gnuplot single-quoted string, quotes included. Inside one, gnuplot only treats '' (a
// quote); the enhanced-text markup characters are escaped with a backslash so they print as
// themselves, and control characters (a newline would end the command) become spaces.
inline std::string gnuplot_string(const std::string& s) {
  std::string out = "'";
  for (const char c : s) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '\'') out += "''";
    else if (byte < 0x20 || byte == 0x7f) out += ' ';
    else if (c == '_' || c == '^' || c == '@' || c == '&' || c == '~' || c == '{' || c == '}' || c == '\\') out += std::string("\\") + c;
    else out += c;
  }
  return out + "'";
}

// A file name for a gnuplot script (`set output`, `plot`): the stem is already a plain name
// (figure_stem), so only the quoting is needed; no markup is read in file names.
inline std::string gnuplot_file(const std::string& name) {
  std::string out = "'";
  for (const char c : name) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

}  // namespace dspbench::report
