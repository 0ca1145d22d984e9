// results.csv as tests compare it: the rest of a row is a pure function of its cell's key.
#pragma once

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "core/file_format.hpp"

namespace dspbench::test_support {

// results.csv with the wall_seconds column blanked: the rest of a row is a pure function of its key.
inline std::string results_without_wall_time(const std::string& dir) {
  std::istringstream in(file_format::read_sealed(dir + "/results.csv", "results"));
  std::string line, out;
  std::getline(in, line);
  out += line + "\n";
  size_t wall = 0;
  {
    std::istringstream header(line);
    std::string name;
    for (size_t i = 0; std::getline(header, name, ','); ++i)
      if (name == "wall_seconds") wall = i;
  }
  EXPECT_GT(wall, 0u);
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false;
    for (char c : line) {
      if (c == '"') quoted = !quoted;
      if (c == ',' && !quoted) cells.push_back(cell), cell.clear();
      else cell += c;
    }
    cells.push_back(cell);
    cells[wall].clear();
    for (const auto& c : cells) out += c + ",";
    out += "\n";
  }
  return out;
}

}  // namespace dspbench::test_support
