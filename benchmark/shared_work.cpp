#include "benchmark/shared_work.hpp"

#include <algorithm>
#include <map>

#include "benchmark/cell.hpp"

namespace dspbench {

std::vector<SharedJob> plan_jobs(const std::vector<PlannedCell>& cells, const Profile& profile) {
  // The cells of each shared stage 1, in key order.
  std::vector<std::string> stage1(cells.size());
  std::map<std::string, std::vector<size_t>> groups;
  for (size_t i = 0; i < cells.size(); ++i) {
    stage1[i] = stage1_key(cells[i].config, profile);
    if (!stage1[i].empty()) groups[stage1[i]].push_back(i);
  }
  // A cell whose row another cell's run gives: dp(N, 0) beside dsp(N, 0), only D̃ filtered.
  std::vector<long> provider(cells.size(), -1);
  for (size_t i = 0; i < cells.size(); ++i) {
    if (!stage1[i].empty()) continue;
    CellConfig candidate = cells[i].config;
    candidate.method = "dsp";
    candidate.filter_clean = false;
    const auto group = groups.find(stage1_key(candidate, profile));
    if (group == groups.end()) continue;
    for (size_t m : group->second)
      if (gives_row_of(cells[m].config, cells[i].config, profile)) {
        provider[i] = static_cast<long>(m);
        break;
      }
  }
  std::vector<SharedJob> jobs;
  std::map<std::string, size_t> job_of_group;
  std::vector<size_t> job_of(cells.size(), 0);
  for (size_t i = 0; i < cells.size(); ++i) {
    if (provider[i] >= 0) continue;
    if (stage1[i].empty()) {
      job_of[i] = jobs.size();
      jobs.push_back({{i}, {}});
      continue;
    }
    const auto [it, first] = job_of_group.try_emplace(stage1[i], jobs.size());
    if (first) jobs.push_back({groups[stage1[i]], {}});
    job_of[i] = it->second;
  }
  for (size_t i = 0; i < cells.size(); ++i)
    if (provider[i] >= 0) jobs[job_of[static_cast<size_t>(provider[i])]].twins.emplace_back(provider[i], i);
  return jobs;
}

SharedCost shared_cost(const std::vector<PlannedCell>& cells, const Profile& profile) {
  SharedCost out;
  std::vector<CostParts> parts;
  for (const auto& c : cells) {
    parts.push_back(estimated_cost_parts(c.config, profile));
    out.cells_seconds += c.cost_seconds;
  }
  std::vector<uint8_t> twin(cells.size(), 0);
  for (const SharedJob& job : plan_jobs(cells, profile)) {
    if (job.cells.size() > 1) {
      ++out.stage1_groups;
      out.stage1_saved += static_cast<int>(job.cells.size()) - 1;
      for (size_t k = 1; k < job.cells.size(); ++k) out.stage1_seconds += parts[job.cells[k]].stage1;
    }
    for (const auto& [runs, gives] : job.twins) {
      ++out.twins;
      out.twin_seconds += parts[gives].train + parts[gives].evaluation;  // its overhead stays: its files are written
      twin[gives] = 1;
    }
  }
  // Each set once at its largest size, instead of every cell's own (a twin generates none).
  std::map<std::pair<std::string, std::string>, int> clean_sets, perturbed_sets;  // (task, seed|noise) → most episodes
  for (size_t i = 0; i < cells.size(); ++i) {
    const CellConfig& c = cells[i].config;
    out.demo_seconds += parts[i].demos;
    ++out.demo_cells;
    if (twin[i]) continue;
    const std::string seed = std::to_string(c.seed);
    if (c.clean > 0) {
      int& most = clean_sets[{c.task, seed}];
      most = std::max(most, c.clean);
    }
    if (c.perturbed > 0) {
      int& most = perturbed_sets[{c.task, c.noise + "|" + seed}];
      most = std::max(most, c.perturbed);
    }
  }
  for (const auto& [set, clean] : clean_sets) out.demo_seconds -= estimated_demo_seconds(set.first, clean, 0);
  for (const auto& [set, perturbed] : perturbed_sets) out.demo_seconds -= estimated_demo_seconds(set.first, 0, perturbed);
  out.demo_sets = static_cast<int>(clean_sets.size() + perturbed_sets.size());
  return out;
}

}  // namespace dspbench
