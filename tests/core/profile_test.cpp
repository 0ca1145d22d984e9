#include "core/profile.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"

#include <algorithm>
#include <map>
#include <string>
#include <vector>

namespace dspbench {
namespace {

// Two sections as methods declare them (the real ones: tests/benchmark/profiles_test.cpp).
std::string at_most_ten_rows(const std::map<std::string, double>& v) {
  return v.at("steps") / v.at("log_every") <= 10 ? "" : "'steps' / 'log_every' over 10";
}
const MethodSection kFast{"fast",
                          {{"steps", "fast_steps", true, 100, 1, 1000},
                           {"log_every", "fast_log_every", true, 10, 1, 1000},
                           {"lr", "fast_lr", false, 1e-3, 0, 1, MethodOption::Group::optimiser}},
                          &at_most_ten_rows};
const MethodSection kSlow{"slow",
                          {{"steps", "slow_steps", true, 5, 1, 50},
                           {"error", "slow_error", true, 0, 0, 0, MethodOption::Group::reading, {"all", "no_jaw"}}}};
const MethodSections kSections = {&kFast, &kSlow};

Profile parse(const std::string& text, const std::string& source) { return parse_profile(text, source, kSections); }

std::string error_of(const std::string& text) {
  try {
    parse(text, "bad.toml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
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
  EXPECT_EQ(error_of("[method.fast]\nlr = \"fast\"\n"), "bad.toml:2: [method.fast] 'lr' must be a number, got a string");
  // An integer is a number: lr = 0 is 0.0.
  EXPECT_EQ(error_of("[method.fast]\nlr = 0\n"), "");
  EXPECT_EQ(error_of("\n[method.fast]\nlr = inf\n"), "bad.toml:3: [method.fast] 'lr' must be in [0, 1], got inf");
  EXPECT_EQ(error_of("[method.fast]\nsteps = 2.5\n"), "bad.toml:2: [method.fast] 'steps' must be an integer, got a float");
  EXPECT_EQ(error_of("perturb_share = nan\n"), "bad.toml:1: 'perturb_share' must be in [0, 1], got nan");
  EXPECT_EQ(error_of("ema_rate = 1\n"), "bad.toml:1: 'ema_rate' must be below 1, got 1");
}

TEST(Profile, RepeatedSeedsAreRefused) {
  EXPECT_EQ(error_of("seeds = [1, 1]\n"), "bad.toml:1: seed 1 is listed twice in 'seeds'");
  EXPECT_EQ(error_of("seeds = [\n  3,\n  4,\n  3,\n]\n"), "bad.toml:4: seed 3 is listed twice in 'seeds'");
  EXPECT_EQ(parse("seeds = [0, 9223372036854775807]\n", "ok.toml").seeds.back(), 9223372036854775807u);
}

// Sizes that allocate up front are bounded, so a typo is an error here and not std::bad_alloc later.
TEST(Profile, AbsurdSizesAreRefusedWithTheirBound) {
  EXPECT_EQ(error_of("hidden_dim = 100000\n"), "bad.toml:1: 'hidden_dim' must be an integer in [1, 2048], got 100000");
  EXPECT_EQ(error_of("batch_size = 2147483647\n"), "bad.toml:1: 'batch_size' must be an integer in [1, 16384], got 2147483647");
  EXPECT_EQ(error_of("emb_dim = 4096\n"), "bad.toml:1: 'emb_dim' must be an integer in [1, 2048], got 4096");
  EXPECT_EQ(error_of("eval_episodes = 1000000\n"), "bad.toml:1: 'eval_episodes' must be an integer in [1, 10000], got 1000000");
  EXPECT_EQ(error_of("[method.slow]\nsteps = 2147483647\n"),
            "bad.toml:2: [method.slow] 'steps' must be an integer in [1, 50], got 2147483647");
  const Profile p = parse("hidden_dim = 2048\nbatch_size = 16384\neval_episodes = 10000\n", "ok.toml");
  EXPECT_EQ(p.hidden_dim, 2048);
  EXPECT_EQ(p.batch_size, 16384);
}

}  // namespace
}  // namespace dspbench

namespace dspbench {
namespace {

TEST(Profile, CurveAndNormaliserKeys) {
  const Profile p = parse("eval_every = 0\ninput_range_floor = 0\ninput_clip = 0\n", "ok.toml");
  EXPECT_EQ(p.eval_every, 0);
  EXPECT_EQ(p.normalization().input_range_floor, 0.0);
  const Profile d = parse("", "default.toml");
  EXPECT_EQ(d.input_range_floor, 0.01);
  EXPECT_EQ(d.input_clip, 1.5);
  EXPECT_EQ(error_of("input_clip = 0.5\n"),
            "bad.toml:1: 'input_clip' must be 0 (no clip) or at least 1 (the data's own range), got 0.5");
  EXPECT_EQ(error_of("eval_every = -1\n"), "bad.toml:1: 'eval_every' must be an integer in [0, 100000000], got -1");
  EXPECT_EQ(error_of("name = \"x\"\ncurve_stop_flat = 0.05\n"),
            "bad.toml:2: 'curve_stop_flat' needs 'eval_every' (the checkpoints it reads)");
  EXPECT_EQ(error_of("input_range_floor = -0.1\n"), "bad.toml:1: 'input_range_floor' must be in [0, 1000], got -0.1");
}

// [method.<name>] sections: read against the sections methods declare, every name checked.
TEST(ProfileMethodSections, ValuesAndFallbacks) {
  const Profile p = parse("[method.fast]\nsteps = 40\n", "ok.toml");
  EXPECT_EQ(p.integer_option(kFast, "steps"), 40);
  EXPECT_EQ(p.integer_option(kFast, "log_every"), 10);  // not set: the option's fallback
  EXPECT_EQ(p.integer_option(kSlow, "steps"), 5);       // a section the profile leaves out
  EXPECT_DOUBLE_EQ(p.option(kFast, "lr"), 1e-3);
  Profile q = p;
  q.set_option(kSlow, "steps", 7);
  EXPECT_EQ(q.integer_option(kSlow, "steps"), 7);
}

TEST(ProfileMethodSections, UnknownSectionsAndKeysAreNamed) {
  EXPECT_EQ(error_of("name = \"x\"\n[method.fats]\nsteps = 3\n"),
            "bad.toml:2: [method.fats]: unknown method section 'fats'; did you mean 'fast'? (known: fast, slow)");
  EXPECT_EQ(error_of("[method.slow]\nsteps = 3\nstpes = 4\n"),
            "bad.toml:3: unknown key 'stpes' in [method.slow] (known: steps, error)");
  EXPECT_EQ(error_of("method = 3\n"), "bad.toml:1: 'method' must hold tables such as [method.dsp], got an integer");
  EXPECT_EQ(error_of("[method]\nfast = 3\n"), "bad.toml:2: 'method.fast' must be a table, got an integer");
  // A key that is an option's results column is a profile from before the sections: say where it went.
  EXPECT_EQ(error_of("seeds = [1]\nslow_steps = 4\n"), "bad.toml:2: 'slow_steps' is now 'steps' in [method.slow]");
  EXPECT_EQ(error_of("[method.fast]\nsteps = 1000\nlog_every = 1\n"), "bad.toml:1: [method.fast] 'steps' / 'log_every' over 10");
  // The same method-section names under other readers' sections fail where they are.
  EXPECT_THROW(parse_profile("[method.fast]\n", "x.toml", {}), Error);
}

// A choice option (a reading the paper leaves open): a string among its names, shown by name.
TEST(ProfileMethodSections, ChoiceOptionsAreNamesCheckedWhereTheyAre) {
  const Profile d = parse("", "default.toml");
  EXPECT_EQ(d.choice_option(kSlow, "error"), "all");  // the first name is the default
  const Profile p = parse("[method.slow]\nerror = \"no_jaw\"\n", "ok.toml");
  EXPECT_EQ(p.choice_option(kSlow, "error"), "no_jaw");
  bool shown = false;
  for (const auto& kv : p.describe(kSections)) shown = shown || (kv.first == "profile.slow_error" && kv.second == "no_jaw");
  EXPECT_TRUE(shown);
  EXPECT_EQ(error_of("[method.slow]\nerror = \"jawless\"\n"),
            "bad.toml:2: [method.slow] 'error' must be one of all, no_jaw, got 'jawless'");
  EXPECT_EQ(error_of("[method.slow]\nerror = 1\n"),
            "bad.toml:2: [method.slow] 'error' must be one of all, no_jaw (a string), got an integer");
  Profile q = d;
  q.set_choice(kSlow, "error", "no_jaw");
  EXPECT_EQ(q.choice_option(kSlow, "error"), "no_jaw");
  EXPECT_THROW(q.set_choice(kSlow, "error", "spread"), Error);
  EXPECT_THROW(q.choice_option(kSlow, "steps"), Error);  // not a choice
}

// The readings of the data and the sampler: which D̃ episodes are kept, the sampling temperature.
TEST(Profile, ReadingsOfDataAndSampler) {
  const Profile d = parse("", "default.toml");
  EXPECT_EQ(d.perturbed_kept, "all");
  EXPECT_EQ(d.temperature, 1.0);
  const Profile p = parse("perturbed_kept = \"successful\"\ntemperature = 0.5\n", "ok.toml");
  EXPECT_EQ(p.perturbed_kept, "successful");
  EXPECT_EQ(p.temperature, 0.5);
  EXPECT_EQ(error_of("perturbed_kept = \"succeeded\"\n"),
            "bad.toml:1: 'perturbed_kept' must be 'all' or 'successful', got 'succeeded'");
  EXPECT_EQ(error_of("temperature = -1\n"), "bad.toml:1: 'temperature' must be in [0, 10], got -1");
  // Reading columns come last, after every column results had before them (then the precision).
  const auto keys = p.describe(kSections);
  ASSERT_GE(keys.size(), 4u);
  EXPECT_EQ(keys[keys.size() - 4].first, "profile.perturbed_kept");
  EXPECT_EQ(keys[keys.size() - 3].first, "profile.temperature");
  EXPECT_EQ(keys[keys.size() - 2].first, "profile.slow_error");
}

// The products' precision (issue 32): fp32 by default, bf16 by name, anything else refused at
// its line; the last results column, so every row and cache key records it.
TEST(Profile, PrecisionRoundTripAndErrors) {
  const Profile d = parse("", "default.toml");
  EXPECT_EQ(d.precision, "fp32");
  EXPECT_EQ(d.describe(kSections).back(), (std::pair<std::string, std::string>{"profile.precision", "fp32"}));
  const Profile p = parse("name = \"half\"\nprecision = \"bf16\"\n", "ok.toml");
  EXPECT_EQ(p.precision, "bf16");
  EXPECT_EQ(p.describe(kSections).back(), (std::pair<std::string, std::string>{"profile.precision", "bf16"}));
  // Everything else about the two profiles' rows is the same.
  auto without_name_and_precision = [](KeyValues kv) {
    kv.erase(kv.begin());
    kv.pop_back();
    return kv;
  };
  EXPECT_EQ(without_name_and_precision(d.describe(kSections)), without_name_and_precision(p.describe(kSections)));
  EXPECT_EQ(parse("precision = \"fp32\"\n", "ok.toml").describe(kSections).back().second, "fp32");
  EXPECT_EQ(error_of("seeds = [1]\nprecision = \"fp16\"\n"), "bad.toml:2: 'precision' must be 'fp32' or 'bf16', got 'fp16'");
  EXPECT_EQ(error_of("precision = \"BF16\"\n"), "bad.toml:1: 'precision' must be 'fp32' or 'bf16', got 'BF16'");
  EXPECT_EQ(error_of("precision = 16\n").rfind("bad.toml:1: 'precision' must be", 0), 0u) << error_of("precision = 16\n");
}

// Options sit at their results columns: schedule ones after batch_size, optimiser ones after ema_rate.
TEST(ProfileMethodSections, DescribeGivesEveryOptionItsColumn) {
  const Profile p = parse("[method.slow]\nsteps = 9\n", "ok.toml");
  std::vector<std::string> keys;
  for (const auto& kv : p.describe(kSections)) keys.push_back(kv.first);
  const std::vector<std::string> head(keys.begin(), keys.begin() + 7);
  EXPECT_EQ(head, (std::vector<std::string>{"profile", "profile.seeds", "profile.eval_episodes", "profile.batch_size",
                                            "profile.fast_steps", "profile.fast_log_every", "profile.slow_steps"}));
  const auto lr = std::find(keys.begin(), keys.end(), "profile.fast_lr");
  ASSERT_NE(lr, keys.end());
  EXPECT_EQ(*(lr - 1), "profile.ema_rate");
  for (const auto& kv : p.describe(kSections)) {
    if (kv.first == "profile.slow_steps") {
      EXPECT_EQ(kv.second, "9");
    }
  }
  EXPECT_EQ(p.describe({}).size(), keys.size() - 5);
}

}  // namespace
}  // namespace dspbench
