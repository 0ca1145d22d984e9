// Reading a batch of errors δ from a file (for the `threshold` tooling and offline checks).
//
// Accepted formats:
//  - one number per line;
//  - CSV whose header (first non-blank line) has a column named `error`; that column is used
//    and the others are ignored.
// Blank lines (and trailing '\r') are ignored. Every problem is a dspbench::Error whose text
// starts with `<path>:<line>:` when a line is to blame, e.g.
//   errors.txt:7: 'abc' is not a finite number
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace dspbench::thresholds {

struct ErrorList {
  std::string path;                // as given, used in messages
  std::vector<double> values;
  std::vector<std::size_t> lines;  // 1-based source line of each value
};

ErrorList read_error_list_with_lines(const std::string& path);
// The same from the file's text (`path` names it in messages).
ErrorList parse_error_list(const std::string& text, const std::string& path);
// Values only. Missing, unreadable or empty files are errors naming the file.
std::vector<double> read_error_list(const std::string& path);

// Checks the list against threshold `method` (unknown names are errors, see find_threshold).
// Log-space methods need every value > 0; the first offender is reported as
// `<path>:<line>: error 0 is not > 0; threshold 'otsu' works on log(error)`.
void validate_for_threshold(const ErrorList& list, std::string_view method);

}  // namespace dspbench::thresholds
