// Profile files (core/profile.cpp), also through the optional dspbench header line.
#include "core/file_format.hpp"
#include "core/method.hpp"
#include "fuzz/fuzz.hpp"

DSPBENCH_FUZZ_TARGET({
  const dspbench::Profile p = dspbench::parse_profile(dspbench::file_format::unseal_input(text, "fuzz.toml"), "fuzz.toml");
  (void)dspbench::describe_profile(p);
})
