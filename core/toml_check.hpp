// Shared by the TOML readers (profiles, grids): where a value is and what type it has, for
// errors that name the file, the line and the key.
#pragma once

#include <toml++/toml.h>

#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"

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

// A string value of `table` (or `fallback` when the key is absent); another type is an error at its line.
inline std::string toml_string(const toml::table& table, const char* key, const std::string& source, std::string fallback) {
  const toml::node* node = table.get(key);
  if (!node) return fallback;
  DSP_DEMAND(node->is_string(), toml_line(source, *node) << ": '" << key << "' must be a string, got " << toml_type_name(*node));
  return *node->value<std::string>();
}

// A string or a non-empty list of strings (or `fallback` when the key is absent).
inline std::vector<std::string> toml_strings(const toml::table& table, const char* key, const std::string& source,
                                             std::vector<std::string> fallback) {
  const toml::node* node = table.get(key);
  if (!node) return fallback;
  if (auto s = node->value_exact<std::string>()) return {*s};
  const auto* array = node->as_array();
  DSP_DEMAND(array, toml_line(source, *node) << ": '" << key << "' must be a string or a list of strings");
  std::vector<std::string> out;
  for (const auto& item : *array) {
    auto s = item.value_exact<std::string>();
    DSP_DEMAND(s, toml_line(source, item) << ": '" << key << "' must list strings");
    out.push_back(*s);
  }
  DSP_DEMAND(!out.empty(), toml_line(source, *node) << ": '" << key << "' must not be empty");
  return out;
}

// A boolean value (or `fallback` when the key is absent).
inline bool toml_bool(const toml::table& table, const char* key, const std::string& source, bool fallback) {
  const toml::node* node = table.get(key);
  if (!node) return fallback;
  DSP_DEMAND(node->is_boolean(), toml_line(source, *node) << ": '" << key << "' must be true or false, got " << toml_type_name(*node));
  return *node->value<bool>();
}

}  // namespace dspbench
