// dspbench: one executable, one subcommand per step of the pipeline.
#include <cxxabi.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <new>
#include <string>
#include <typeinfo>
#include <vector>

#include "benchmark/cli.hpp"
#include "core/error.hpp"

namespace {
// "std::length_error" rather than "St12length_error": the message names what went wrong.
std::string type_name_of(const std::exception& e) {
  int status = 0;
  char* demangled = abi::__cxa_demangle(typeid(e).name(), nullptr, nullptr, &status);
  std::string name = status == 0 && demangled ? demangled : typeid(e).name();
  std::free(demangled);
  return name;
}

int run(int argc, char** argv) {
  using namespace dspbench::cli;
  CLI::App app{"dspbench: reproducibility suite for the Diffusion Stabilizer Policy paper"};
  app.require_subcommand(1);
  const std::vector<Subcommand> subcommands = {
      add_tasks(app), add_methods(app), add_expert(app), add_train(app), add_threshold(app), add_sweep(app), add_report(app),
      add_run(app),
      add_stats(app),
      add_compare(app),
      add_page(app),
      add_ab(app),
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  for (const auto& sub : subcommands)
    if (sub.app->parsed()) return sub.run();
  return 0;
}
}  // namespace

// The one place an exception ends the program: whatever escapes a subcommand (our Error, or a
// standard exception from a size nothing refused up front) is a message and exit status 2, never
// std::terminate's abort.
int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const dspbench::Error& e) {
    std::fprintf(stderr, "dspbench: error: %s\n", e.what());
  } catch (const std::bad_alloc& e) {
    std::fprintf(stderr, "dspbench: error: out of memory (%s: %s)\n", type_name_of(e).c_str(), e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dspbench: error: %s: %s\n", type_name_of(e).c_str(), e.what());
  } catch (...) {
    std::fprintf(stderr, "dspbench: error: an exception of unknown type\n");
  }
  return 2;
}
