#include "dsp/thresholds/error_list.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <optional>

// Synchronous reads: error lists are small, and a reader thread costs more than it saves.
#define CSV_IO_NO_THREAD
#include "core/csv_reader.hpp"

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

// The number of comma-separated fields of a CSV line, commas inside double quotes not counted.
std::size_t csv_field_count(std::string_view line) {
  std::size_t fields = 1;
  bool quoted = false;
  for (const char c : line) {
    if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) ++fields;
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
  ErrorList list;
  list.path = path;
  DSP_DEMAND(file_text.find_first_not_of(" \t\r\n") != std::string::npos, "error list '" << path << "' is empty (no values)");
  // The one sidecar and header-line check every input gets (`stats --scores` too): a list the
  // suite wrote is checked, a user's bare one read as it is.
  int header_lines = 0;
  const std::string text = file_format::unseal_input(file_text, path, &header_lines);

  // The first non-blank line decides: a CSV header with a column 'error', or one number per line.
  std::istringstream lines(text);
  std::string raw;
  std::size_t first_line = 0;
  while (std::getline(lines, raw) && trim(raw).empty()) ++first_line;
  ++first_line;
  const std::string_view first = trim(raw);
  const std::size_t columns = csv_field_count(first);
  bool has_error_column = false, quoted = false;
  for (std::size_t start = 0, i = 0; i <= first.size(); ++i) {
    if (i < first.size() && first[i] == '"') quoted = !quoted;
    if (i == first.size() || (first[i] == ',' && !quoted)) {
      has_error_column = has_error_column || unquote(first.substr(start, i - start)) == "error";
      start = i + 1;
    }
  }

  auto add = [&](std::string_view token, std::size_t line) {
    const std::optional<double> value = parse_finite(token);
    DSP_DEMAND(value.has_value(), path << ":" << line << ": '" << token << "' is not a finite number");
    list.values.push_back(*value);
    list.lines.push_back(line);
  };
  if (has_error_column) {
    // The CSV reader of every other input (results, scores): quoted fields may hold commas, and
    // every row must have the header's number of fields.
    try {
      io::CSVReader<1, io::trim_chars<' ', '\t'>, io::double_quote_escape<',', '"'>, io::throw_on_overflow,
                    io::empty_line_comment>
          in(path.c_str(), text.data(), text.data() + text.size());
      in.read_header(io::ignore_extra_column, "error");
      std::string token;
      while (in.read_row(token)) add(trim(token), in.get_file_line() + header_lines);
    } catch (const io::error::too_few_columns& e) {
      DSP_FAIL(path << ":" << e.file_line + header_lines << ": expected " << columns << " columns (the header's), got fewer");
    } catch (const io::error::too_many_columns& e) {
      DSP_FAIL(path << ":" << e.file_line + header_lines << ": expected " << columns << " columns (the header's), got more");
    } catch (const io::error::base& e) {
      DSP_FAIL("cannot read error list '" << path << "': " << e.what());
    }
  } else {
    DSP_DEMAND(columns == 1, path << ":" << first_line + header_lines << ": " << columns
                                  << " comma-separated columns but no header column named 'error'");
    std::istringstream in(text);
    for (std::size_t line_number = 1; std::getline(in, raw); ++line_number) {
      const std::string_view token = unquote(raw);
      if (!token.empty()) add(token, line_number + header_lines);
    }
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
