// What produced a number: code version, compiler and flags, library versions, machine.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace dspbench {

using KeyValues = std::vector<std::pair<std::string, std::string>>;

// git commit, digest of the cell sources (cmake/build_info.cmake), compiler, build type and
// flags, Bullet and Eigen versions.
KeyValues build_provenance();
// Host name and UTC date, for context blocks (never part of a result's identity).
KeyValues run_context();

// Stable 64-bit FNV-1a digest, as 16 hex digits.
std::string hex_digest(const std::string& text);
uint64_t fnv1a64(const void* data, size_t size, uint64_t seed = 0xcbf29ce484222325ull);
// Canonical "key=value;" text of a config, in the given order.
std::string canonical_text(const KeyValues& config);

// Levenshtein distance; used to suggest the nearest known name for a typo.
size_t edit_distance(std::string_view a, std::string_view b);
// "unknown <what> 'x'; did you mean 'y'? (known: a, b, c)"
std::string unknown_name_message(const std::string& what, const std::string& given,
                                 const std::vector<std::string>& known);

}  // namespace dspbench
