#include "benchmark/demo_cache.hpp"

#include <algorithm>
#include <exception>

namespace dspbench {

namespace {

std::string clean_key(const CellConfig& c) { return "clean|" + c.task + "|" + std::to_string(c.seed); }
std::string perturbed_key(const CellConfig& c) {
  return "perturbed|" + c.task + "|" + c.noise + "|" + std::to_string(c.seed);
}

size_t bytes_of(const Dataset& d) {
  return static_cast<size_t>(d.inputs.size() + d.actions.size()) * sizeof(float) + d.perturbed.size() +
         d.from_perturbed.size() + d.episode.size() * sizeof(int32_t) + d.expert_event.size();
}
size_t bytes_of(const DemoSet& s) {
  return bytes_of(s.clean) + bytes_of(s.perturbed) +
         (s.clean_attempt_ends.size() + s.clean_non_finite_ends.size() + s.perturbed_attempt_ends.size() +
          s.perturbed_non_finite_ends.size()) * sizeof(int) + s.perturbed_final_success.size();
}

}  // namespace

DemoCache::DemoCache(const Profile& profile, size_t max_bytes) : profile_(profile), max_bytes_(max_bytes) {}

void DemoCache::expect(const CellConfig& config) {
  std::lock_guard<std::mutex> guard(lock_);
  // The clean set alone (no D̃), and D̃ alone (no D): each is the part of generate_demonstrations
  // that does not depend on the other's count.
  auto add = [&](const std::string& key, int clean, int perturbed) {
    std::unique_ptr<Entry>& entry = entries_[key];
    if (!entry) {
      entry = std::make_unique<Entry>();
      entry->options = demo_options_for(config, profile_, 1);
      entry->options.clean_episodes = 0;
      entry->options.perturbed_episodes = 0;
      if (clean == 0) entry->options.noise = config.noise;
      else entry->options.noise = "none";
    }
    entry->options.clean_episodes = std::max(entry->options.clean_episodes, clean);
    entry->options.perturbed_episodes = std::max(entry->options.perturbed_episodes, perturbed);
    ++entry->users;
  };
  if (config.clean > 0) add(clean_key(config), config.clean, 0);
  if (config.perturbed > 0) add(perturbed_key(config), 0, config.perturbed);
}

std::shared_ptr<const DemoSet> DemoCache::acquire(Entry& entry, int threads) {
  std::lock_guard<std::mutex> making(entry.making);  // one generation; the others wait for it
  {
    std::lock_guard<std::mutex> guard(lock_);
    if (entry.set) {
      entry.last_use = ++clock_;
      return entry.set;
    }
    if (entry.failed) return nullptr;
  }
  DemoOptions options = entry.options;
  options.threads = threads;  // the set is the same for any count
  std::shared_ptr<const DemoSet> set;
  try {
    set = std::make_shared<const DemoSet>(generate_demonstrations(options));
  } catch (const std::exception&) {
    // The largest count cannot be collected, though smaller ones may: each cell tries its own.
    std::lock_guard<std::mutex> guard(lock_);
    entry.failed = true;
    return nullptr;
  }
  std::lock_guard<std::mutex> guard(lock_);
  entry.set = set;
  entry.bytes = bytes_of(*set);
  entry.last_use = ++clock_;
  bytes_ += entry.bytes;
  ++counts_.generated;
  release_unused(entry);
  return set;
}

void DemoCache::release_unused(const Entry& keep) {
  while (bytes_ > max_bytes_) {
    Entry* oldest = nullptr;
    for (auto& [key, e] : entries_)
      if (e.get() != &keep && e->set && e->set.use_count() == 1 && (!oldest || e->last_use < oldest->last_use))
        oldest = e.get();
    if (!oldest) return;
    bytes_ -= oldest->bytes;
    oldest->set.reset();
    if (oldest->users > 0) ++counts_.evicted;
  }
}

DemoSet DemoCache::demos(const CellConfig& config, int threads) {
  config.validate();  // the error run_cell gives first
  // The set that a count of 0 takes its (empty) prefix from: nothing is rolled out.
  auto none = [&] {
    DemoOptions o = demo_options_for(config, profile_, threads);
    o.clean_episodes = o.perturbed_episodes = 0;
    return std::make_shared<const DemoSet>(generate_demonstrations(o));
  };
  auto source = [&](const std::string& key, int count, bool clean) -> std::shared_ptr<const DemoSet> {
    Entry* entry = nullptr;
    {
      std::lock_guard<std::mutex> guard(lock_);
      auto it = entries_.find(key);
      if (it != entries_.end()) entry = it->second.get();
    }
    const int has = !entry ? 0 : clean ? entry->options.clean_episodes : entry->options.perturbed_episodes;
    std::shared_ptr<const DemoSet> set = count <= has ? acquire(*entry, threads) : nullptr;
    // A cell expected after its set was made may ask more than it holds.
    if (set && count > (clean ? set->clean.episodes : set->perturbed.episodes)) return nullptr;
    return set;
  };
  const std::shared_ptr<const DemoSet> c = config.clean > 0 ? source(clean_key(config), config.clean, true) : none();
  const std::shared_ptr<const DemoSet> p =
      config.perturbed > 0 ? source(perturbed_key(config), config.perturbed, false) : none();
  if (c && p) {
    std::optional<DemoSet> prefix =
        demo_prefix(*c, *p, config.clean, config.perturbed, demo_options_for(config, profile_, threads).max_attempts_per_episode);
    if (prefix) {
      std::lock_guard<std::mutex> guard(lock_);
      ++counts_.served;
      return std::move(*prefix);
    }
  }
  {
    std::lock_guard<std::mutex> guard(lock_);
    ++counts_.own;
  }
  return generate_demonstrations(demo_options_for(config, profile_, threads));
}

void DemoCache::done(const CellConfig& config) {
  std::lock_guard<std::mutex> guard(lock_);
  for (const std::string& key : {config.clean > 0 ? clean_key(config) : "", config.perturbed > 0 ? perturbed_key(config) : ""}) {
    auto it = key.empty() ? entries_.end() : entries_.find(key);
    if (it == entries_.end()) continue;
    Entry& e = *it->second;
    if (e.users > 0 && --e.users == 0 && e.set) {
      bytes_ -= e.bytes;
      e.set.reset();
    }
  }
}

DemoCache::Counts DemoCache::counts() const {
  std::lock_guard<std::mutex> guard(lock_);
  return counts_;
}

size_t DemoCache::bytes() const {
  std::lock_guard<std::mutex> guard(lock_);
  return bytes_;
}

}  // namespace dspbench
