// dspbench methods: every registered method, its columns and its profile section with the
// values a profile gives it (the defaults without --profile).
#include <cstdio>
#include <memory>
#include <string>

#include "benchmark/cli.hpp"
#include "core/method.hpp"
#include "core/number_text.hpp"
#include "core/profile.hpp"

namespace dspbench::cli {

Subcommand add_methods(CLI::App& app) {
  auto profile_name = std::make_shared<std::string>();
  auto* sub = app.add_subcommand("methods", "List every registered method and its profile options ([method.<name>])");
  sub->add_option("--profile", *profile_name, "Show this profile's values (name or .toml path) instead of the defaults");
  return {sub, [profile_name] {
            const Profile profile = profile_name->empty() ? Profile{} : load_profile(*profile_name);
            std::printf("%-12s %-20s %-10s %-8s %s\n", "method", "label (on a mix)", "filters", "section",
                        profile_name->empty() ? "options (defaults)" : ("options (profile " + profile.name + ")").c_str());
            for (const auto& m : method_registry()) {
              std::string options = "-", section = "-";
              if (m.section) {
                const MethodSection& s = m.section();
                section = s.name;
                options.clear();
                const auto number = [&](const MethodOption& o, double x) {
                  return o.integer ? std::to_string(static_cast<long long>(x)) : text::shortest(x);
                };
                for (const auto& o : s.options)
                  options += (options.empty() ? "" : ", ") + o.key + " = " + number(o, profile.option(s, o.key)) + " [" +
                             number(o, o.min) + ", " + number(o, o.max) + "]";
              }
              const std::string label = m.label + (m.mix_label.empty() ? "" : " (" + m.mix_label + ")");
              std::printf("%-12s %-20s %-10s %-8s %s\n", m.name.c_str(), label.c_str(), m.filters ? "yes" : "no",
                          section.c_str(), options.c_str());
            }
            return 0;
          }};
}

}  // namespace dspbench::cli
