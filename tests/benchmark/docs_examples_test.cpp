// The TOML examples of the reference docs parse: docs/reference/grid.md's grids and
// docs/reference/profiles.md's profiles, as a user would paste them into a file.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "benchmark/grid.hpp"
#include "core/atomic_file.hpp"
#include "core/method.hpp"
#include "dsp/dsp_section.hpp"

namespace dspbench {
namespace {

// The bodies of the ```toml blocks of a Markdown file.
std::vector<std::string> toml_blocks(const std::string& path) {
  const std::string text = read_file(path);
  std::vector<std::string> out;
  const std::string open = "```toml\n", close = "```";
  for (size_t at = text.find(open); at != std::string::npos; at = text.find(open, at)) {
    const size_t begin = at + open.size();
    const size_t end = text.find(close, begin);
    EXPECT_NE(end, std::string::npos) << path << ": an unclosed ```toml block";
    if (end == std::string::npos) break;
    out.push_back(text.substr(begin, end - begin));
    at = end + close.size();
  }
  return out;
}

const std::string kDocs = std::string(DSPBENCH_SOURCE_DIR) + "/docs/reference/";

TEST(DocsExamples, EveryGridExampleParses) {
  const auto blocks = toml_blocks(kDocs + "grid.md");
  ASSERT_EQ(blocks.size(), 2u);
  const Grid first = parse_grid(blocks[0], "docs/reference/grid.md example 1");
  EXPECT_EQ(first.artefact("needle_pick_mix").cells.size(), 2u);  // 2 methods; the seeds come from the profile
  const Grid second = parse_grid(blocks[1], "docs/reference/grid.md example 2");
  // 2 tasks × 2 noises × 3 thresholds × 2 modes, and the clean-too block's 2 tasks.
  EXPECT_EQ(second.artefact("grasp_thresholds").cells.size(), 2u * 2 * 3 * 2 + 2);
}

TEST(DocsExamples, EveryProfileExampleParses) {
  const auto blocks = toml_blocks(kDocs + "profiles.md");
  ASSERT_EQ(blocks.size(), 2u);
  for (size_t i = 0; i < blocks.size(); ++i)
    EXPECT_NO_THROW(parse_profile(blocks[i], "docs/reference/profiles.md example " + std::to_string(i + 1))) << blocks[i];
  const Profile readings = parse_profile(blocks[1], "example");
  EXPECT_EQ(readings.perturbed_kept, "successful");
  EXPECT_EQ(readings.choice_option(dsp::dsp_section(), "error"), "no_jaw");
  EXPECT_EQ(readings.integer_option(dsp::dsp_section(), "error_samples"), 3);
}

}  // namespace
}  // namespace dspbench
