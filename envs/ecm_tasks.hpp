// Factories of the four ECM camera tasks (envs/ecm_*.cpp); envs/registry.cpp lists them.
#pragma once

#include <memory>

#include "envs/env.hpp"

namespace dspbench {

std::unique_ptr<Env> make_ecm_reach();
std::unique_ptr<Env> make_mis_orient();
std::unique_ptr<Env> make_static_track();
std::unique_ptr<Env> make_active_track();

}  // namespace dspbench
