#include "dsp/thresholds/error_list.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <optional>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "dsp/thresholds/thresholds.hpp"

namespace dspbench::thresholds {
namespace {

std::string_view trim(std::string_view s) {
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && space(s.front())) s.remove_prefix(1);
  while (!s.empty() && space(s.back())) s.remove_suffix(1);
  return s;
}

std::string_view unquote(std::string_view s) {
  s = trim(s);
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return trim(s);
}

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(unquote(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

std::optional<double> parse_finite(std::string_view token) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);  // from_chars rejects '+'
  double value = 0.0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size() || !std::isfinite(value))
    return std::nullopt;
  return value;
}

}  // namespace

ErrorList read_error_list_with_lines(const std::string& path) {
  // Regular files only, checked before opening: a FIFO would block the open, /dev/zero never ends.
  DSP_DEMAND(file_exists(path), "cannot open error list '" << path << "' (missing or not a regular file)");
  std::ifstream file(path);
  DSP_DEMAND(file.good(), "cannot open error list '" << path << "' (unreadable file)");
  std::ostringstream buffer;
  buffer << file.rdbuf();
  return parse_error_list(buffer.str(), path);
}

ErrorList parse_error_list(const std::string& file_text, const std::string& path) {
  // A list the suite wrote carries a dspbench header line (checked, then skipped); a user's need not.
  std::size_t line_number = 0;
  std::string text = file_text;
  if (file_format::looks_sealed(file_text)) {
    text = file_format::unseal(file_text, path, "");
    line_number = 1;
  }
  std::istringstream in(text);
  ErrorList list;
  list.path = path;

  // Column to read: unset until the first non-blank line decides between plain and CSV.
  std::optional<std::size_t> column;
  std::size_t header_columns = 1;
  std::string raw;
  while (std::getline(in, raw)) {
    ++line_number;
    const std::string_view line = trim(raw);
    if (line.empty()) continue;
    const std::vector<std::string_view> fields = split_commas(line);
    if (!column) {
      for (std::size_t i = 0; i < fields.size(); ++i)
        if (fields[i] == "error") column = i;
      if (column) {
        header_columns = fields.size();
        continue;  // a header line carries no value
      }
      DSP_DEMAND(fields.size() == 1,
                 path << ":" << line_number << ": " << fields.size()
                      << " comma-separated columns but no header column named 'error'");
      column = 0;
    }
    DSP_DEMAND(fields.size() > *column,
               path << ":" << line_number << ": expected " << header_columns
                    << " columns (the header's), got " << fields.size());
    const std::string_view token = fields[*column];
    const std::optional<double> value = parse_finite(token);
    DSP_DEMAND(value.has_value(),
               path << ":" << line_number << ": '" << token << "' is not a finite number");
    list.values.push_back(*value);
    list.lines.push_back(line_number);
  }
  DSP_DEMAND(!list.values.empty(), "error list '" << path << "' is empty (no values)");
  return list;
}

std::vector<double> read_error_list(const std::string& path) {
  return read_error_list_with_lines(path).values;
}

void validate_for_threshold(const ErrorList& list, std::string_view method) {
  if (!find_threshold(method).log_space) return;
  for (std::size_t i = 0; i < list.values.size(); ++i) {
    DSP_DEMAND(list.values[i] > 0.0, list.path << ":" << list.lines[i] << ": error "
                                               << list.values[i] << " is not > 0; threshold '"
                                               << method << "' works on log(error)");
  }
}

}  // namespace dspbench::thresholds
