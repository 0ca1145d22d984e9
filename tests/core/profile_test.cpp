#include "core/profile.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"

namespace dspbench {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_profile(text, "bad.toml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Profile, ShippedProfilesLoad) {
  for (const std::string name : {"smoke", "quick", "nightly", "paper"}) {
    const Profile p = load_profile(name);
    EXPECT_EQ(p.name, name);
    EXPECT_FALSE(p.seeds.empty());
  }
  const Profile paper = load_profile("paper");
  EXPECT_EQ(paper.dsp_stage1_steps + paper.dsp_stage2_steps, 100000);
  EXPECT_EQ(paper.batch_size, 256);
  EXPECT_EQ(paper.seeds.size(), 5u);
  EXPECT_EQ(paper.eval_episodes, 50);
}

TEST(Profile, UnknownKeyNamesFileAndLine) {
  EXPECT_EQ(error_of("name = \"x\"\nbatch_sise = 3\n"), "bad.toml:2: unknown profile key 'batch_sise'");
}

TEST(Profile, BadValuesAreNamed) {
  EXPECT_EQ(error_of("batch_size = 0\n"), "bad.toml: 'batch_size' must be positive, got 0");
  EXPECT_EQ(error_of("schedule = \"sigmoid\"\n"), "bad.toml: 'schedule' must be 'linear' or 'cosine', got 'sigmoid'");
  EXPECT_EQ(error_of("perturb_share = 1.5\n"), "bad.toml: 'perturb_share' must be in [0, 1], got 1.5");
  EXPECT_NE(error_of("seeds = [1, 2\n").find("bad.toml:"), std::string::npos);
  // A float where an integer belongs is refused, not converted (fuzz_profile found 3e22).
  EXPECT_EQ(error_of("emb_dim = 3e22\n"), "bad.toml: 'emb_dim' must be an integer");
  EXPECT_EQ(error_of("batch_size = 3000000000\n"), "bad.toml: 'batch_size' is too large, got 3000000000");
  EXPECT_EQ(error_of("seeds = [1.5]\n"), "bad.toml:1: seeds must be non-negative integers");
}

TEST(Profile, UnknownProfileSuggestsNearest) {
  try {
    load_profile("quik");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown profile 'quik'; did you mean 'quick'?"), std::string::npos) << e.what();
  }
}

TEST(Profile, DescribeIsStable) {
  const Profile p = load_profile("quick");
  EXPECT_EQ(canonical_text(p.describe()), canonical_text(load_profile("quick").describe()));
  EXPECT_EQ(p.describe().front().second, "quick");
}

}  // namespace
}  // namespace dspbench
