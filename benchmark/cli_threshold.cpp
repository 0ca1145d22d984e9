// dspbench threshold: a filter threshold over a list of errors.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "benchmark/cli.hpp"
#include "core/error.hpp"
#include "dsp/thresholds/error_list.hpp"
#include "dsp/thresholds/thresholds.hpp"

namespace dspbench::cli {

Subcommand add_threshold(CLI::App& app) {
  struct Args {
    std::string method, errors;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("threshold", "Compute a filter threshold over a list of errors");
  sub->add_option("--method", a->method, "mean, strict (mu - sigma), strict_var (mu - sigma^2), loose, otsu, gmm or kmeans")->required();
  sub->add_option("--errors", a->errors, "One error per line, or a CSV with an 'error' column")->required();
  sub->add_flag("--json", a->json, "Print {\"method\", \"threshold\", \"n\"}");
  return {sub, [a] {
            const auto& entry = thresholds::find_threshold(a->method);
            const thresholds::ErrorList errors = thresholds::read_error_list_with_lines(a->errors);
            thresholds::validate_for_threshold(errors, entry.name);
            const double value = thresholds::compute_threshold(entry.name, errors.values);
            // Errors near 1e308 overflow the sums behind a threshold: an error, never inf or nan with exit 0.
            DSP_DEMAND(std::isfinite(value), "the " << entry.name << " threshold of '" << a->errors
                                                    << "' overflows double precision (its errors are too large); "
                                                    << "rescale them");
            if (a->json)
              std::cout << nlohmann::json{{"method", std::string(entry.name)}, {"threshold", value},
                                          {"n", errors.values.size()}}.dump()
                        << "\n";
            else
              std::printf("%.17g\n", value);
            return 0;
          }};
}

}  // namespace dspbench::cli
