// One CSV record split into its fields, for the readers whose columns are known only at run time
// (a cell file's header and row, the profile columns `compare` reads). Whole files with known
// columns go through io::CSVReader (core/csv_reader.hpp); both read RFC 4180 the same way.
#pragma once

#include <string>
#include <vector>

namespace dspbench {

// The fields of `line` (one record, without its line end): a double-quoted field may hold commas,
// and "" in it is one quote.
inline std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') field += '"', ++i;
      else if (c == '"') quoted = false;
      else field += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(field);
      field.clear();
    } else {
      field += c;
    }
  }
  fields.push_back(field);
  return fields;
}

}  // namespace dspbench
