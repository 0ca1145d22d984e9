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
  EXPECT_EQ(paper.eval_every, 10000);  // where a killed cell resumes from
}

TEST(Profile, UnknownKeyNamesFileAndLine) {
  EXPECT_EQ(error_of("name = \"x\"\nbatch_sise = 3\n"), "bad.toml:2: unknown profile key 'batch_sise'");
}

TEST(Profile, BadValuesAreNamed) {
  EXPECT_EQ(error_of("batch_size = 0\n"), "bad.toml:1: 'batch_size' must be an integer in [1, 16384], got 0");
  EXPECT_EQ(error_of("name = \"x\"\nschedule = \"sigmoid\"\n"),
            "bad.toml:2: 'schedule' must be 'linear' or 'cosine', got 'sigmoid'");
  EXPECT_EQ(error_of("perturb_share = 1.5\n"), "bad.toml:1: 'perturb_share' must be in [0, 1], got 1.5");
  EXPECT_NE(error_of("seeds = [1, 2\n").find("bad.toml:"), std::string::npos);
  // A float where an integer belongs is refused, not converted (fuzz_profile found 3e22).
  EXPECT_EQ(error_of("emb_dim = 3e22\n"), "bad.toml:1: 'emb_dim' must be an integer, got a float");
  EXPECT_EQ(error_of("batch_size = 3000000000\n"), "bad.toml:1: 'batch_size' must be an integer in [1, 16384], got 3000000000");
  EXPECT_EQ(error_of("seeds = [1.5]\n"), "bad.toml:1: 'seeds' must list integers, got a float");
  EXPECT_EQ(error_of("seeds = [1, -1]\n"), "bad.toml:1: 'seeds' must be non-negative, got -1");
}

// Each key has one type; another is an error at its line, never the default (issue 20).
TEST(Profile, AWrongTypeNamesTheFileKeyAndLine) {
  EXPECT_EQ(error_of("name = \"x\"\nseeds = 3\n"), "bad.toml:2: 'seeds' must be a list of integers such as [1, 2, 3], got an integer");
  EXPECT_EQ(error_of("schedule = 5\n"), "bad.toml:1: 'schedule' must be a string, got an integer");
  EXPECT_EQ(error_of("name = 7\n"), "bad.toml:1: 'name' must be a string, got an integer");
  EXPECT_EQ(error_of("description = [\"a\"]\n"), "bad.toml:1: 'description' must be a string, got an array");
  EXPECT_EQ(error_of("eval_episodes = true\n"), "bad.toml:1: 'eval_episodes' must be an integer, got a boolean");
  EXPECT_EQ(error_of("eval_episodes = \"4\"\n"), "bad.toml:1: 'eval_episodes' must be an integer, got a string");
  EXPECT_EQ(error_of("bc_lr = \"fast\"\n"), "bad.toml:1: 'bc_lr' must be a number, got a string");
  // An integer is a number: bc_lr = 0 is 0.0.
  EXPECT_EQ(error_of("bc_lr = 0\n"), "");
  EXPECT_EQ(error_of("\n\nbc_lr = inf\n"), "bad.toml:3: 'bc_lr' must be in [0, 1], got inf");
  EXPECT_EQ(error_of("perturb_share = nan\n"), "bad.toml:1: 'perturb_share' must be in [0, 1], got nan");
  EXPECT_EQ(error_of("ema_rate = 1\n"), "bad.toml:1: 'ema_rate' must be below 1, got 1");
}

TEST(Profile, RepeatedSeedsAreRefused) {
  EXPECT_EQ(error_of("seeds = [1, 1]\n"), "bad.toml:1: seed 1 is listed twice in 'seeds'");
  EXPECT_EQ(error_of("seeds = [\n  3,\n  4,\n  3,\n]\n"), "bad.toml:4: seed 3 is listed twice in 'seeds'");
  EXPECT_EQ(parse_profile("seeds = [0, 9223372036854775807]\n", "ok.toml").seeds.back(), 9223372036854775807u);
}

// Sizes that allocate up front are bounded, so a typo is an error here and not std::bad_alloc later.
TEST(Profile, AbsurdSizesAreRefusedWithTheirBound) {
  EXPECT_EQ(error_of("hidden_dim = 100000\n"), "bad.toml:1: 'hidden_dim' must be an integer in [1, 2048], got 100000");
  EXPECT_EQ(error_of("batch_size = 2147483647\n"), "bad.toml:1: 'batch_size' must be an integer in [1, 16384], got 2147483647");
  EXPECT_EQ(error_of("emb_dim = 4096\n"), "bad.toml:1: 'emb_dim' must be an integer in [1, 2048], got 4096");
  EXPECT_EQ(error_of("eval_episodes = 1000000\n"), "bad.toml:1: 'eval_episodes' must be an integer in [1, 10000], got 1000000");
  EXPECT_EQ(error_of("dp_steps = 2147483647\n"), "bad.toml:1: 'dp_steps' must be an integer in [1, 100000000], got 2147483647");
  EXPECT_EQ(error_of("dsp_stage2_steps = 100000000\nfilter_log_every = 1\n"),
            "bad.toml: 'dsp_stage2_steps' / 'filter_log_every' = 100000000 filter-log rows; at most 1000000");
  const Profile p = parse_profile("hidden_dim = 2048\nbatch_size = 16384\neval_episodes = 10000\n", "ok.toml");
  EXPECT_EQ(p.hidden_dim, 2048);
  EXPECT_EQ(p.batch_size, 16384);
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

namespace dspbench {
namespace {

TEST(Profile, CurveAndNormaliserKeys) {
  const Profile p = parse_profile("eval_every = 0\ninput_range_floor = 0\ninput_clip = 0\n", "ok.toml");
  EXPECT_EQ(p.eval_every, 0);
  EXPECT_EQ(p.normalization().input_range_floor, 0.0);
  const Profile d = parse_profile("", "default.toml");
  EXPECT_EQ(d.input_range_floor, 0.01);
  EXPECT_EQ(d.input_clip, 1.5);
  EXPECT_EQ(error_of("input_clip = 0.5\n"),
            "bad.toml:1: 'input_clip' must be 0 (no clip) or at least 1 (the data's own range), got 0.5");
  EXPECT_EQ(error_of("eval_every = -1\n"), "bad.toml:1: 'eval_every' must be an integer in [0, 100000000], got -1");
  EXPECT_EQ(error_of("name = \"x\"\ncurve_stop_flat = 0.05\n"),
            "bad.toml:2: 'curve_stop_flat' needs 'eval_every' (the checkpoints it reads)");
  EXPECT_EQ(error_of("input_range_floor = -0.1\n"), "bad.toml:1: 'input_range_floor' must be in [0, 1000], got -0.1");
}

}  // namespace
}  // namespace dspbench
