// Factories of the registered tasks; envs/registry.cpp lists them. Adding a task is one
// source file defining its factory plus one declaration here and one registry line.
#pragma once

#include <memory>

#include "envs/env.hpp"

namespace dspbench {

std::unique_ptr<Env> make_needle_reach();
std::unique_ptr<Env> make_needle_pick();
std::unique_ptr<Env> make_gauze_retrieve();
std::unique_ptr<Env> make_peg_transfer();
std::unique_ptr<Env> make_needle_regrasp();
std::unique_ptr<Env> make_bi_peg_transfer();
// The ECM camera tasks (envs/ecm_reach.cpp, envs/ecm_track.cpp).
std::unique_ptr<Env> make_ecm_reach();
std::unique_ptr<Env> make_mis_orient();
std::unique_ptr<Env> make_static_track();
std::unique_ptr<Env> make_active_track();

}  // namespace dspbench
