// dspbench: one executable, one subcommand per step of the pipeline.
#include <cstdio>
#include <vector>

#include "benchmark/cli.hpp"
#include "core/error.hpp"

int main(int argc, char** argv) {
  using namespace dspbench::cli;
  CLI::App app{"dspbench: reproducibility suite for the Diffusion Stabilizer Policy paper"};
  app.require_subcommand(1);
  const std::vector<Subcommand> subcommands = {
      add_tasks(app), add_expert(app), add_train(app), add_threshold(app), add_sweep(app), add_report(app),
      add_stats(app),
      add_compare(app),
      add_page(app),
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (const auto& sub : subcommands)
      if (sub.app->parsed()) return sub.run();
  } catch (const dspbench::Error& e) {
    std::fprintf(stderr, "dspbench: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
