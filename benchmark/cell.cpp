#include "benchmark/cell.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/flat_rule.hpp"
#include "core/fault.hpp"
#include "core/number_text.hpp"
#include "core/rng.hpp"
#include "core/snapshot.hpp"
#include "data/action_noise.hpp"
#include "data/demonstrations.hpp"
#include "benchmark/evaluator.hpp"
#include "baselines/diffusion_on.hpp"
#include "dsp/thresholds/thresholds.hpp"
#include "envs/env.hpp"
#include "nn/compute_threads.hpp"
#include "nn/gemm.hpp"

namespace dspbench {

namespace {
constexpr const char* kResultFormat = "dspbench-result-1";

// An undefined ratio is an empty field, not a made-up number.
std::string fixed(double x, int digits = 6) { return std::isnan(x) ? std::string() : text::fixed(x, digits); }

// What the cell.interrupt test hook ends the process with (a shell's code for SIGKILL).
constexpr int kInterruptedExit = 137;

void report_unusable(const SnapshotError& e) {
  std::fprintf(stderr, "dspbench: ignoring %s; the cell trains from step 0\n", e.what());
}

// A cell's snapshot holds the cell's key (one of another cell is refused), the step, the curve so
// far, and then the method's state. The snapshot at `path` for the cell `key`, read up to the
// method's part, with its step and curve; nullopt when there is none or it cannot be used (then
// stderr says why).
std::optional<SnapshotReader> open_snapshot(const std::string& path, const std::string& key, int& step,
                                            std::vector<CurvePoint>& curve) {
  if (path.empty() || !file_exists(path)) return std::nullopt;
  try {
    SnapshotReader in = read_snapshot(path);
    std::string written_for;
    in(written_for);
    if (written_for != key) in.fail("written for cell " + written_for + ", not " + key);
    in(step, curve);
    // Snapshots are written right after a checkpoint's evaluation.
    if (step <= 0 || curve.empty() || curve.back().step != step)
      in.fail("its step " + std::to_string(step) + " is not its curve's last checkpoint");
    std::fprintf(stderr, "dspbench: resuming from snapshot '%s' after training step %d\n", path.c_str(), step);
    return in;
  } catch (const SnapshotError& e) {
    report_unusable(e);
    step = 0;
    curve.clear();
    return std::nullopt;
  }
}

// Writes the snapshot at `step` (the method's state through `method_state`). A snapshot that
// cannot be written costs only the resume: the cell trains on.
void save_snapshot(const std::string& path, const std::string& key, int step, const std::vector<CurvePoint>& curve,
                   const StateWriter& method_state) {
  SnapshotWriter out;
  out(key, step, curve);
  method_state(out);
  try {
    write_snapshot(path, out);
  } catch (const Error& e) {
    std::fprintf(stderr, "dspbench: warning: no snapshot at training step %d: %s\n", step, e.what());
    return;
  }
  if (step == fault_step("cell.interrupt")) {  // test hook (core/fault.hpp): as if killed right now
    std::fprintf(stderr, "dspbench: cell.interrupt@%d: ending the process after its snapshot\n", step);
    std::fflush(stderr);
    std::_Exit(kInterruptedExit);
  }
}

}  // namespace

void CellConfig::validate() const {
  task_spec(task);  // throws with a suggestion
  make_method(method);
  DSP_DEMAND(clean >= 0, "--clean must not be negative, got " << clean);
  DSP_DEMAND(perturbed >= 0, "--perturbed must not be negative, got " << perturbed);
  // Before any allocation: a count near INT_MAX would only fail later as std::bad_alloc.
  DSP_DEMAND(clean <= kMaxEpisodes, "--clean must be at most " << kMaxEpisodes << " episodes, got " << clean);
  DSP_DEMAND(perturbed <= kMaxEpisodes, "--perturbed must be at most " << kMaxEpisodes << " episodes, got " << perturbed);
  DSP_DEMAND(clean + perturbed > 0, "--clean and --perturbed are both 0: there is nothing to train on");
  // Names are checked even where this cell does not use them (a noise with Ñ = 0, a mode for bc):
  // a typo is never silently the default.
  if (noise != "none") {
    bool known = false;
    for (const auto& n : noise_names()) known = known || n == noise;
    DSP_DEMAND(known, unknown_name_message("noise", noise, noise_names()));
  }
  if (perturbed > 0)
    DSP_DEMAND(noise != "none", "--perturbed " << perturbed << " needs --noise (one of gaussian, uniform, poisson, type1, type2, type3)");
  if (method_filters(method) || threshold != "none") thresholds::find_threshold(threshold);
  if (method_filters(method) || mode != "none")
    DSP_DEMAND(mode == "online" || mode == "offline", "unknown mode '" << mode << "' (known: online, offline)");
  if (method_filters(method))
    DSP_DEMAND(clean > 0, method << " needs clean demonstrations for stage 1: --clean must be positive");
}

KeyValues CellConfig::identity() const {
  const bool filtered = method_filters(method);
  return {{"task", task},
          {"method", method},
          {"clean", std::to_string(clean)},
          {"perturbed", std::to_string(perturbed)},
          {"noise", perturbed > 0 ? noise : "none"},
          {"threshold", filtered ? threshold : "none"},
          {"mode", filtered ? mode : "none"},
          {"seed", std::to_string(seed)}};
}

std::string ResultRow::get(const std::string& name) const {
  for (const auto& [k, v] : columns)
    if (k == name) return v;
  DSP_FAIL("result row has no column '" << name << "'");
}

std::string cell_key(const CellConfig& config, const Profile& profile) {
  KeyValues all = config.identity();
  all.emplace_back("filter_clean", config.filter_clean ? "true" : "false");
  for (const auto& kv : describe_profile(profile)) all.push_back(kv);
  // The code enters through its source digest, not the commit: a commit that changes no
  // source of a cell (documentation, the report) keeps every cached cell.
  for (const auto& kv : build_provenance()) {
    if (kv.first != "git_commit") all.push_back(kv);
  }
  // Only in test builds: a cell computed under an injected fault is never a real run's cache.
  const std::string hooks = active_test_hooks();
  if (!hooks.empty()) all.emplace_back("test_hooks", hooks);
  return hex_digest(canonical_text(all));
}

void demand_profile_runs_here(const Profile& profile, const std::string& where) {
  const std::string why = nn::precision_unavailable(nn::parse_precision(profile.precision), nn::bf16_available());
  DSP_DEMAND(why.empty(), "profile '" << where << "': " << why);
}

DemoOptions demo_options_for(const CellConfig& config, const Profile& profile, int threads) {
  DemoOptions demo;
  demo.task = config.task;
  demo.clean_episodes = config.clean;
  demo.perturbed_episodes = config.perturbed;
  demo.noise = config.perturbed > 0 ? config.noise : "none";
  demo.perturb_share = profile.perturb_share;
  demo.action_noise = profile.action_noise;
  demo.perturbed_kept = profile.perturbed_kept;
  demo.seed = config.seed;
  demo.threads = threads;
  return demo;
}

std::string stage1_key(const CellConfig& config, const Profile& profile) {
  const MethodEntry& method = find_method(config.method);
  if (!method.stage1) return "";
  // A name no method has: the identity then drops the threshold and the mode.
  CellConfig stage = config;
  stage.method = "stage1:" + method.stage1->name;
  return cell_key(stage, profile);
}

bool gives_row_of(const CellConfig& run, const CellConfig& twin, const Profile& profile) {
  if (run.method != "dsp" || twin.method != "dp") return false;
  if (run.perturbed != 0 || twin.perturbed != 0 || run.filter_clean) return false;
  if (run.task != twin.task || run.clean != twin.clean || run.seed != twin.seed) return false;
  if (find_method("dsp").planned_steps(profile) != find_method("dp").planned_steps(profile)) return false;
  return fault_step("dp.weights") < 0;  // test hook (core/fault.hpp): a fault in dp's own run
}

namespace {

// The result row of `config` (under `key`) for a run that ended in `outcome` and `eval`.
CellRun cell_run_of(const CellConfig& config, const std::string& key, const Profile& profile,
                    const TrainOutcome& outcome, const EvalResult& eval, const DemoSet& demos, double wall,
                    int resumed_from_step, std::vector<CurvePoint> curve) {
  CellRun run;
  KeyValues& c = run.row.columns;
  c = config.identity();
  const bool eval_failed = !outcome.diverged && eval.non_finite_action_step > 0;
  const bool failed = outcome.diverged || eval_failed;
  std::string failure;
  if (outcome.diverged)
    failure = outcome.divergence_cause + " at training step " + std::to_string(outcome.diverged_at_step);
  else if (eval_failed)
    failure = "non-finite policy actions at evaluation step " + std::to_string(eval.non_finite_action_step);
  c.emplace_back("success_rate", fixed(failed ? 0.0 : eval.success_rate(), 4));
  c.emplace_back("status", failed ? "failed" : "ok");
  c.emplace_back("failure", failure);
  c.emplace_back("eval_episodes", std::to_string(profile.eval_episodes));
  c.emplace_back("successes", std::to_string(failed ? 0 : eval.successes));
  c.emplace_back("non_finite_episodes", std::to_string(eval.non_finite_episodes));
  c.emplace_back("mean_return", fixed(eval.mean_return, 4));
  c.emplace_back("final_loss", fixed(outcome.final_loss, 6));
  c.emplace_back("train_steps", std::to_string(outcome.steps));
  c.emplace_back("stopped_early", outcome.stopped_early ? "flat curve" : "");
  const bool filtered = outcome.has_filter && !outcome.filter_log.empty();
  const FilterMetrics& f = outcome.final_filter;
  c.emplace_back("filter_recall", filtered ? fixed(f.recall, 4) : "");
  c.emplace_back("filter_accuracy", filtered ? fixed(f.accuracy, 4) : "");
  c.emplace_back("filter_precision", filtered ? fixed(f.precision, 4) : "");
  c.emplace_back("filter_kept_fraction", filtered ? fixed(f.kept_fraction, 4) : "");
  c.emplace_back("filter_threshold", filtered ? fixed(f.threshold, 6) : "");
  // The whole of stage 2: what share of its samples the loss saw, of D̃'s samples, and mean γ.
  const Stage2Summary& s2 = outcome.stage2;
  const bool dsp_stage2 = outcome.has_filter && s2.samples > 0;
  c.emplace_back("stage2_kept_fraction", dsp_stage2 ? fixed(double(s2.kept) / double(s2.samples), 4) : "");
  c.emplace_back("stage2_perturbed_kept_fraction",
                 dsp_stage2 && s2.perturbed_set ? fixed(double(s2.perturbed_set_kept) / double(s2.perturbed_set), 4) : "");
  c.emplace_back("stage2_threshold_mean", s2.threshold_count ? fixed(s2.threshold_sum / double(s2.threshold_count), 6) : "");
  c.emplace_back("demo_clean_transitions", std::to_string(demos.clean.size()));
  // Unknown statistics of a dataset-file subset (DemoSet) stay empty rather than wrong.
  c.emplace_back("demo_clean_attempts", demos.clean_attempts >= 0 ? std::to_string(demos.clean_attempts) : "");
  c.emplace_back("demo_perturbed_transitions", std::to_string(demos.perturbed.size()));
  c.emplace_back("demo_perturbed_labelled", std::to_string(demos.perturbed.perturbed_count()));
  c.emplace_back("demo_perturbed_episode_success",
                 std::isnan(demos.perturbed_success_rate) ? "" : fixed(demos.perturbed_success_rate, 4));
  c.emplace_back("demo_non_finite_episodes",
                 demos.non_finite_episodes >= 0 ? std::to_string(demos.non_finite_episodes) : "");
  c.emplace_back("demo_source", demos.source);
  c.emplace_back("demo_perturbed_attempts", demos.perturbed_attempts >= 0 ? std::to_string(demos.perturbed_attempts) : "");
  c.emplace_back("demo_perturbed_selection", demos.perturbed.size() > 0 ? demos.perturbed_selection : "");
  c.emplace_back("filter_clean", config.filter_clean ? "true" : "false");
  std::string logs;
  for (const auto& log : outcome.logs) logs += (logs.empty() ? "" : " ") + log.suffix + "=" + log.kind;
  c.emplace_back("method_logs", logs);
  c.emplace_back("wall_seconds", fixed(wall, 2));
  c.emplace_back("config_hash", key);
  for (const auto& kv : describe_profile(profile)) c.push_back(kv);
  std::string options;
  for (const auto& [k, v] : outcome.options) options += k + "=" + v + ";";
  if (resumed_from_step > 0) options += "resumed_from_step=" + std::to_string(resumed_from_step) + ";";
  if (!active_test_hooks().empty()) options += "test_hooks=" + active_test_hooks() + ";";
  c.emplace_back("method_options", options);
  for (const auto& kv : build_provenance()) c.push_back(kv);
  c.emplace_back("format", kResultFormat);
  run.filter_log = outcome.filter_log;
  run.logs = outcome.logs;
  run.curve = std::move(curve);
  return run;
}

}  // namespace

CellRun run_cell(const CellConfig& config, const Profile& profile, int threads, const DemoSet* given,
                 const std::string& snapshot_path) {
  CellSharing sharing;
  sharing.demos = given;
  return std::move(run_cells(config, profile, threads, snapshot_path, sharing).front());
}

std::vector<CellRun> run_cells(const CellConfig& config, const Profile& profile, int threads,
                               const std::string& snapshot_path, const CellSharing& sharing) {
  config.validate();
  for (const CellConfig& twin : sharing.twins) {
    twin.validate();
    DSP_ASSERT(gives_row_of(config, twin, profile), "a run of " << config.method << " does not give the row of " << twin.method);
  }
  const std::string key = cell_key(config, profile);
  const auto started = std::chrono::steady_clock::now();
  Eigen::setNbThreads(1);
  // Training and sampling use up to two of the cell's threads (nn/compute_threads.hpp); every
  // number is bit-identical for any count.
  const nn::ScopedComputeThreads compute_threads(threads);

  std::optional<DemoSet> generated;
  const DemoSet& demos =
      sharing.demos ? *sharing.demos : generated.emplace(generate_demonstrations(demo_options_for(config, profile, threads)));

  TrainOptions train_options;
  train_options.threshold = config.threshold;
  train_options.mode = config.mode;
  train_options.filter_clean = config.filter_clean;
  const TaskSpec spec = task_spec(config.task);
  train_options.jaw_dims = spec.jaw_dims();
  train_options.horizon = spec.horizon;
  // Success along training: the same scenes and the same policy stream as the final evaluation,
  // so a checkpoint at the last step is the final evaluation.
  const MethodEntry& method = find_method(config.method);
  std::vector<CurvePoint> curve;
  train_options.checkpoints.every = profile.eval_every;
  train_options.checkpoints.at = [&](int step, Policy& current) {
    Rng policy_rng(derive_seed(config.seed, "eval.policy"));
    curve.push_back({step, evaluate_policy(config.task, current, profile.eval_episodes, config.seed, threads, policy_rng)});
    return !(profile.curve_stop_flat > 0 && curve_is_flat(curve, profile.curve_stop_flat, method.planned_steps(profile)));
  };
  // Mid-cell resume: a snapshot at every checkpoint, and the last one of a killed run continued.
  std::optional<SnapshotReader> snapshot;
  if (!snapshot_path.empty() && profile.eval_every > 0) {
    train_options.checkpoints.snapshot = [&](int step, const StateWriter& method_state) {
      save_snapshot(snapshot_path, key, step, curve, method_state);
    };
    snapshot = open_snapshot(snapshot_path, key, train_options.resume.step, curve);
    if (snapshot) train_options.resume.state = &*snapshot;
  }
  // A shared stage 1 instead, unless the cell's own snapshot has got as far.
  const Stage1State* shared = sharing.stage1 && sharing.stage1->step > 0 ? sharing.stage1 : nullptr;
  if (shared && snapshot && train_options.resume.step >= shared->step) shared = nullptr;
  if (shared) {
    snapshot.emplace(shared->method_state, "the stage 1 shared with cell " + key);
    train_options.resume.step = shared->step;
    train_options.resume.state = &*snapshot;
    curve = shared->curve;
  }
  if (sharing.keep_stage1) {
    train_options.stage1_done = [&](int step, const StateWriter& method_state) {
      SnapshotWriter out;
      method_state(out);
      *sharing.keep_stage1 = Stage1State{step, curve, out.bytes()};
    };
  }
  TrainOutcome outcome;
  auto train = [&] {
    Rng method_rng(derive_seed(config.seed, "method"));
    outcome = TrainOutcome{};
    return method.factory()->train(demos.clean, demos.perturbed, profile, train_options, method_rng, outcome);
  };
  std::unique_ptr<Policy> policy;
  try {
    policy = train();
  } catch (const SnapshotError& e) {
    // The method refused its part of the snapshot, which it reads before its first step.
    report_unusable(e);
    train_options.resume = Resume{};
    curve.clear();
    policy = train();
  }

  EvalResult eval;
  if (!outcome.diverged && !curve.empty() && curve.back().step == outcome.steps) {
    eval = curve.back().eval;
  } else if (!outcome.diverged) {
    Rng policy_rng(derive_seed(config.seed, "eval.policy"));
    eval = evaluate_policy(config.task, *policy, profile.eval_episodes, config.seed, threads, policy_rng);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  // Only a cell's own snapshot marks its row: a shared stage 1 is the same state as its own.
  const int resumed_from_step = shared ? 0 : train_options.resume.step;
  std::vector<CellRun> runs;
  for (const CellConfig& twin : sharing.twins)
    runs.push_back(cell_run_of(twin, cell_key(twin, profile), profile,
                               baselines::dp_outcome_of(outcome, demos.clean.concatenated(demos.perturbed), profile), eval,
                               demos, wall, 0, curve));
  runs.insert(runs.begin(), cell_run_of(config, key, profile, outcome, eval, demos, wall, resumed_from_step, std::move(curve)));
  runs.front().from_shared_stage1 = shared && train_options.resume.step > 0;
  return runs;
}

bool curve_is_flat(const std::vector<CurvePoint>& curve, double tolerance, int planned_steps) {
  if (curve.empty() || 2L * curve.back().step <= planned_steps) return false;
  std::vector<double> rates;
  for (const CurvePoint& p : curve) rates.push_back(p.success_rate());
  return last_values_within(rates, tolerance);
}

std::string curve_csv(const std::vector<CurvePoint>& curve) {
  std::ostringstream out;
  out << "step,episodes,successes,success_rate,mean_return,non_finite_episodes,non_finite_action_step\n";
  for (const auto& p : curve)
    out << p.step << "," << p.eval.episodes << "," << p.eval.successes << "," << fixed(p.success_rate(), 4) << ","
        << fixed(p.eval.mean_return, 4) << "," << p.eval.non_finite_episodes << ","
        << (p.eval.non_finite_action_step > 0 ? std::to_string(p.eval.non_finite_action_step) : "") << "\n";
  return out.str();
}

std::string csv_escape(const std::string& field) {
  // A bare CR is a line end to RFC 4180 readers (csv.DictReader) too.
  if (field.find_first_of(",\"\n\r") == std::string::npos) return field;
  std::string out = "\"";
  for (char ch : field) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

std::string to_csv(const std::vector<ResultRow>& rows) {
  DSP_DEMAND(!rows.empty(), "no result rows to write");
  // One header for all rows: a row with other columns would be written misaligned.
  for (size_t r = 1; r < rows.size(); ++r) {
    bool same = rows[r].columns.size() == rows[0].columns.size();
    for (size_t i = 0; same && i < rows[r].columns.size(); ++i)
      same = rows[r].columns[i].first == rows[0].columns[i].first;
    DSP_DEMAND(same, "result row " << r << " has other columns than row 0 (rows of different dspbench versions?)");
  }
  std::string out;
  for (size_t i = 0; i < rows[0].columns.size(); ++i) out += (i ? "," : "") + csv_escape(rows[0].columns[i].first);
  out += "\n";
  for (const auto& row : rows) {
    for (size_t i = 0; i < row.columns.size(); ++i) out += (i ? "," : "") + csv_escape(row.columns[i].second);
    out += "\n";
  }
  return out;
}

std::string filter_log_csv(const std::vector<FilterMetrics>& log) {
  std::ostringstream out;
  out << "step,seen,perturbed_seen,dropped,perturbed_dropped,recall,accuracy,precision,kept_fraction,threshold,"
         "clean_set_scored\n";
  for (const auto& m : log)
    out << m.step << "," << m.seen << "," << m.perturbed_seen << "," << m.dropped << "," << m.perturbed_dropped << ","
        << fixed(m.recall, 4) << "," << fixed(m.accuracy, 4) << "," << fixed(m.precision, 4) << ","
        << fixed(m.kept_fraction, 4) << "," << fixed(m.threshold, 6) << "," << m.clean_set_scored << "\n";
  return out.str();
}

}  // namespace dspbench
