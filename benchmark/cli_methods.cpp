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
                for (const auto& o : s.options) {
                  std::string range;
                  for (const auto& c : o.choices) range += (range.empty() ? "" : " | ") + c;
                  if (!o.is_choice()) range = o.text(o.min) + ", " + o.text(o.max);
                  options += (options.empty() ? "" : ", ") + o.key + " = " + o.text(profile.option(s, o.key)) + " [" + range + "]";
                }
              }
              const std::string label = m.label + (m.mix_label.empty() ? "" : " (" + m.mix_label + ")");
              std::printf("%-12s %-20s %-10s %-8s %s\n", m.name.c_str(), label.c_str(), m.filters ? "yes" : "no",
                          section.c_str(), options.c_str());
            }
            return 0;
          }};
}

}  // namespace dspbench::cli
