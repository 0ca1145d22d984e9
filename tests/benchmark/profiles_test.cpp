// The shipped profiles, read against the registered methods' [method.*] sections.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "baselines/sections.hpp"
#include "core/error.hpp"
#include "core/method.hpp"
#include "core/profile.hpp"
#include "dsp/dsp_section.hpp"
#include "tests/benchmark/command.hpp"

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
  for (const std::string& name : profile_names()) {
    const Profile p = load_profile(name);
    EXPECT_EQ(p.name, name);
    EXPECT_FALSE(p.seeds.empty());
  }
  const Profile paper = load_profile("paper");
  const auto& dsp = dsp::dsp_section();
  EXPECT_EQ(paper.integer_option(dsp, "stage1_steps") + paper.integer_option(dsp, "stage2_steps"), 100000);
  EXPECT_EQ(paper.integer_option(baselines::bc_section(), "steps"), 100000);
  EXPECT_EQ(paper.integer_option(baselines::dp_section(), "steps"), 100000);
  EXPECT_EQ(paper.batch_size, 256);
  EXPECT_EQ(paper.seeds.size(), 5u);
  EXPECT_EQ(paper.eval_episodes, 50);
  EXPECT_EQ(paper.eval_every, 10000);  // where a killed cell resumes from
  const Profile nightly = load_profile("nightly");
  EXPECT_EQ(nightly.integer_option(dsp, "filter_log_every"), 500);
  EXPECT_DOUBLE_EQ(nightly.option(baselines::bc_section(), "lr"), 1e-3);  // not set: BC's fallback
}

TEST(Profile, UnknownProfileSuggestsNearest) {
  try {
    load_profile("quik");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown profile 'quik'; did you mean 'quick'?"), std::string::npos) << e.what();
  }
}

// describe_profile is what a row's profile columns and its cache key hold: it must carry every
// value the profile sets (and nothing of how the file was written), so the same profile written
// another way keys the same cells and one changed value keys others.
TEST(Profile, DescribeIsStable) {
  const Profile quick = load_profile("quick");
  auto value = [](const KeyValues& d, const std::string& key) {
    for (const auto& [k, v] : d)
      if (k == key) return v;
    return std::string("(no column ") + key + ")";
  };
  const KeyValues d = describe_profile(quick);
  EXPECT_EQ(d.front(), (std::pair<std::string, std::string>{"profile", "quick"}));
  EXPECT_EQ(value(d, "profile.seeds"), "1 2 3");
  EXPECT_EQ(value(d, "profile.eval_episodes"), "20");
  EXPECT_EQ(value(d, "profile.batch_size"), "128");
  EXPECT_EQ(value(d, "profile.bc_steps"), "1500");
  EXPECT_EQ(value(d, "profile.dp_steps"), "1500");
  EXPECT_EQ(value(d, "profile.dsp_stage1_steps"), "750");
  EXPECT_EQ(value(d, "profile.dsp_stage2_steps"), "750");
  EXPECT_EQ(value(d, "profile.filter_log_every"), "100");
  EXPECT_EQ(value(d, "profile.ema_rate"), "0.995");  // not set: the default, shortest text
  EXPECT_EQ(value(d, "profile.temperature"), "1");

  // The same values in another order, sections first, under another file name: the same text.
  const std::string a = "name = \"x\"\nseeds = [1, 2]\nbatch_size = 64\ntemperature = 0.5\n"
                        "[method.bc]\nsteps = 30\n[method.dsp]\nstage1_steps = 10\nstage2_steps = 20\n";
  const std::string b = "temperature = 0.5\nbatch_size = 64\nseeds = [1, 2]\nname = \"x\"\n"
                        "[method.dsp]\nstage2_steps = 20\nstage1_steps = 10\n[method.bc]\nsteps = 30\n";
  const std::string text_a = canonical_text(describe_profile(parse_profile(a, "a.toml")));
  EXPECT_EQ(text_a, canonical_text(describe_profile(parse_profile(b, "elsewhere/b.toml"))));
  // One value changed, in the top level or in a method's section: another text.
  std::string other = a;
  other.replace(other.find("temperature = 0.5"), 17, "temperature = 0.25");
  EXPECT_NE(text_a, canonical_text(describe_profile(parse_profile(other, "a.toml"))));
  other = a;
  other.replace(other.find("stage2_steps = 20"), 17, "stage2_steps = 21");
  EXPECT_NE(text_a, canonical_text(describe_profile(parse_profile(other, "a.toml"))));
  // A value set to its default is the same profile as one that leaves it out.
  EXPECT_EQ(text_a, canonical_text(describe_profile(parse_profile(a + "[method.dp]\n", "a.toml"))));
  EXPECT_EQ(canonical_text(describe_profile(parse_profile("name = \"x\"\n", "c.toml"))),
            canonical_text(describe_profile(parse_profile("name = \"x\"\nema_rate = 0.995\n", "c.toml"))));
}

// results.csv keeps the columns it has always had, in their order, now filled from the sections;
// the paper's open readings (issue 29) follow them, then the products' precision (issue 32).
TEST(Profile, ResultsColumnsKeepTheirNamesAndOrder) {
  std::vector<std::string> keys;
  for (const auto& kv : describe_profile(load_profile("nightly")))
    if (kv.first != "profile.mean_action_shrink") keys.push_back(kv.first);  // registered_method_test's own method
  EXPECT_EQ(keys, (std::vector<std::string>{
                      "profile", "profile.seeds", "profile.eval_episodes", "profile.batch_size", "profile.bc_steps",
                      "profile.dp_steps", "profile.dsp_stage1_steps", "profile.dsp_stage2_steps",
                      "profile.filter_log_every", "profile.perturb_share", "profile.hidden_dim", "profile.emb_dim",
                      "profile.schedule", "profile.ema_rate", "profile.bc_lr", "profile.input_range_floor",
                      "profile.input_clip", "profile.eval_every", "profile.curve_stop_flat", "profile.action_noise",
                      "profile.perturbed_kept", "profile.temperature", "profile.dsp_error", "profile.dsp_error_samples",
                      "profile.dsp_score_sampler", "profile.dsp_normalizer", "profile.precision"}));
}

TEST(Profile, MethodSectionErrorsNameFileLineAndKey) {
  EXPECT_EQ(error_of("seeds = [1]\nbc_steps = 10\n"), "bad.toml:2: 'bc_steps' is now 'steps' in [method.bc]");
  EXPECT_EQ(error_of("dsp_stage1_steps = 10\n"), "bad.toml:1: 'dsp_stage1_steps' is now 'stage1_steps' in [method.dsp]");
  EXPECT_EQ(error_of("[method.dsp]\nstage2_steps = 100000000\nfilter_log_every = 1\n"),
            "bad.toml:1: [method.dsp] 'stage2_steps' / 'filter_log_every' = 100000000 filter-log rows; at most 1000000");
  // (known: …) also lists the sections of methods this test executable registers itself.
  EXPECT_EQ(error_of("[method.dsq]\nsteps = 4\n").rfind("bad.toml:1: [method.dsq]: unknown method section 'dsq'; did you mean "
                                                       "'dsp'? (known: bc, dp, dsp", 0),
            0u)
      << error_of("[method.dsq]\nsteps = 4\n");
  EXPECT_EQ(error_of("[method.bc]\nlr = 2\n"), "bad.toml:2: [method.bc] 'lr' must be in [0, 1], got 2");
}

TEST(Cli, MethodsListsEveryMethodWithItsSection) {
  const auto r = test_support::run_dspbench("methods --profile smoke");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const std::string name : {"bc", "dp", "dsp", "clean_only", "oracle", "dsp_oracle"})
    EXPECT_NE(r.out.find("\n" + name + " "), std::string::npos) << name << "\n" << r.out;
  EXPECT_NE(r.out.find("stage1_steps = 40 [1, 100000000]"), std::string::npos) << r.out;
  const auto defaults = test_support::run_dspbench("methods");
  EXPECT_NE(defaults.out.find("stage1_steps = 50000"), std::string::npos) << defaults.out;
  const auto bad = test_support::run_dspbench("methods --profile quik");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("unknown profile 'quik'"), std::string::npos) << bad.out;
}

}  // namespace
}  // namespace dspbench
