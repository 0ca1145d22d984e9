// The grid's [[claim]] sections: which of the paper's claims the page checks, with the cells
// each reads (grids/paper.toml's header documents the keys; report/claims.hpp the claims).
#pragma once

#include <toml++/toml.h>

#include <string>
#include <vector>

#include "benchmark/grid_keys.hpp"
#include "report/declarations.hpp"

namespace dspbench {

// Every [[claim]], in order: each names an entry of report::claim_registry() and gives the
// selection keys its check reads. Errors name the file and line.
std::vector<report::ClaimSpec> parse_claims(const toml::table& root, const std::string& source, const grid_keys::Sets& sets,
                                            const std::vector<std::string>& known_tasks);

}  // namespace dspbench
