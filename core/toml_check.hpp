// Shared by the TOML readers (profiles, grids): where a value is and what type it has, for
// errors that name the file, the line and the key.
#pragma once

#include <toml++/toml.h>

#include <sstream>
#include <string>

namespace dspbench {

// "file:line" of a node.
inline std::string toml_line(const std::string& source, const toml::node& node) {
  std::ostringstream out;
  out << source << ":" << node.source().begin.line;
  return out.str();
}

// "an integer", "a string", ...: what the file holds where another type belongs.
inline std::string toml_type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::string: return "a string";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date or time";
  }
}

}  // namespace dspbench
