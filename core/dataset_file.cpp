#include "core/dataset_file.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <vector>

#include "core/error.hpp"
#include "core/file_format.hpp"
#include "core/number_text.hpp"
#include "core/provenance.hpp"

namespace dspbench {

namespace {
constexpr int kMaxDim = 4096;

std::string float_text(float x) { return text::float_text(x); }

std::string double_text(double x) { return text::shortest(x); }

void append_set(std::string& out, const Dataset& d, const char* name) {
  for (int i = 0; i < d.size(); ++i) {
    out += name;
    out += "," + std::to_string(d.episode[i]) + "," + std::to_string(int(d.perturbed[i]));
    for (int j = 0; j < d.input_dim(); ++j) out += "," + float_text(d.inputs(i, j));
    for (int j = 0; j < d.act_dim(); ++j) out += "," + float_text(d.actions(i, j));
    out += "\n";
  }
}

template <class T>
std::string join(const std::vector<T>& values) {
  std::string out;
  for (size_t i = 0; i < values.size(); ++i) out += (i ? "," : "") + std::to_string(int(values[i]));
  return out;
}

template <class T>
bool parse_int(const std::string& text, T& out) {
  const auto r = std::from_chars(text.data(), text.data() + text.size(), out);
  return r.ec == std::errc() && r.ptr == text.data() + text.size() && !text.empty();
}

bool parse_float(const std::string& text, float& out) {
  if (text.empty()) return false;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), out);
  return r.ec == std::errc() && r.ptr == text.data() + text.size() && std::isfinite(out);
}

bool parse_double(const std::string& text, double& out) {
  if (text.empty()) return false;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), out);
  return r.ec == std::errc() && r.ptr == text.data() + text.size() && std::isfinite(out);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    out.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

struct SetBuilder {
  std::vector<float> inputs, actions;
  std::vector<uint8_t> perturbed;
  std::vector<int32_t> episode;
  int episodes = 0;

  Dataset build(int input_dim, int act_dim, bool from_perturbed) const {
    Dataset d;
    const int n = static_cast<int>(perturbed.size());
    d.inputs.resize(n, input_dim);
    d.actions.resize(n, act_dim);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < input_dim; ++j) d.inputs(i, j) = inputs[size_t(i) * input_dim + j];
      for (int j = 0; j < act_dim; ++j) d.actions(i, j) = actions[size_t(i) * act_dim + j];
    }
    d.perturbed = perturbed;
    d.from_perturbed.assign(n, from_perturbed ? 1 : 0);
    d.episode = episode;
    d.episodes = episodes;
    return d;
  }
};
}  // namespace

std::string dataset_file_body(const DatasetFile& data) {
  const int input_dim = data.clean.size() ? data.clean.input_dim() : data.perturbed.input_dim();
  const int act_dim = data.clean.size() ? data.clean.act_dim() : data.perturbed.act_dim();
  std::string out;
  out += "# task=" + data.task + "\n";
  out += "# noise=" + (data.perturbed.episodes > 0 ? data.noise : std::string("none")) + "\n";
  out += "# seed=" + std::to_string(data.seed) + "\n";
  out += "# perturb_share=" + double_text(data.perturb_share) + "\n";
  out += "# clean_episodes=" + std::to_string(data.clean.episodes) + "\n";
  out += "# perturbed_episodes=" + std::to_string(data.perturbed.episodes) + "\n";
  out += "# clean_attempts=" + std::to_string(data.clean_attempts) + "\n";
  out += "# perturbed_success_rate=" + double_text(data.perturbed_success_rate) + "\n";
  if (data.non_finite_episodes >= 0) out += "# non_finite_episodes=" + std::to_string(data.non_finite_episodes) + "\n";
  if (!data.clean_attempt_ends.empty()) out += "# clean_attempt_ends=" + join(data.clean_attempt_ends) + "\n";
  if (!data.perturbed_final_success.empty())
    out += "# perturbed_final_success=" + join(data.perturbed_final_success) + "\n";
  out += "# input_dim=" + std::to_string(input_dim) + "\n";
  out += "# act_dim=" + std::to_string(act_dim) + "\n";
  out += "set,episode,perturbed";
  for (int j = 0; j < input_dim; ++j) out += ",in" + std::to_string(j);
  for (int j = 0; j < act_dim; ++j) out += ",act" + std::to_string(j);
  out += "\n";
  append_set(out, data.clean, "clean");
  append_set(out, data.perturbed, "perturbed");
  return out;
}

DatasetFile parse_dataset_body(const std::string& body, const std::string& path) {
  DatasetFile d;
  std::map<std::string, std::string> meta;
  size_t at = 0;
  int line_number = 1;  // the header line
  std::string line;
  auto next_line = [&]() {
    if (at >= body.size()) return false;
    const size_t eol = body.find('\n', at);
    DSP_DEMAND(eol != std::string::npos, path << ":" << line_number + 1 << ": the last line has no end (truncated?)");
    line = body.substr(at, eol - at);
    at = eol + 1;
    ++line_number;
    return true;
  };
  // Metadata lines, then the column header.
  bool have_header = false;
  while (next_line()) {
    if (line.rfind("# ", 0) == 0) {
      const size_t eq = line.find('=');
      DSP_DEMAND(eq != std::string::npos, path << ":" << line_number << ": expected '# key=value', got '" << line << "'");
      const std::string key = line.substr(2, eq - 2);
      DSP_DEMAND(meta.emplace(key, line.substr(eq + 1)).second, path << ":" << line_number << ": '" << key << "' repeats");
      continue;
    }
    have_header = true;
    break;
  }
  auto get = [&](const char* key) {
    const auto it = meta.find(key);
    DSP_DEMAND(it != meta.end(), "dataset '" << path << "' has no '" << key << "' line");
    return it->second;
  };
  d.task = get("task");
  d.noise = get("noise");
  DSP_DEMAND(!d.task.empty(), "dataset '" << path << "': empty task");
  DSP_DEMAND(parse_int(get("seed"), d.seed), "dataset '" << path << "': seed '" << get("seed") << "' is not an integer");
  DSP_DEMAND(parse_double(get("perturb_share"), d.perturb_share) && d.perturb_share >= 0 && d.perturb_share <= 1,
             "dataset '" << path << "': perturb_share '" << get("perturb_share") << "' is not in [0, 1]");
  int clean_episodes = 0, perturbed_episodes = 0, input_dim = 0, act_dim = 0;
  DSP_DEMAND(parse_int(get("clean_episodes"), clean_episodes) && clean_episodes >= 0,
             "dataset '" << path << "': clean_episodes '" << get("clean_episodes") << "' is not a count");
  DSP_DEMAND(parse_int(get("perturbed_episodes"), perturbed_episodes) && perturbed_episodes >= 0,
             "dataset '" << path << "': perturbed_episodes '" << get("perturbed_episodes") << "' is not a count");
  DSP_DEMAND(parse_int(get("clean_attempts"), d.clean_attempts) && d.clean_attempts >= 0,
             "dataset '" << path << "': clean_attempts '" << get("clean_attempts") << "' is not a count");
  DSP_DEMAND(parse_double(get("perturbed_success_rate"), d.perturbed_success_rate) &&
                 d.perturbed_success_rate >= 0 && d.perturbed_success_rate <= 1,
             "dataset '" << path << "': perturbed_success_rate '" << get("perturbed_success_rate")
                         << "' is not in [0, 1]");
  DSP_DEMAND(parse_int(get("input_dim"), input_dim) && input_dim > 0 && input_dim <= kMaxDim,
             "dataset '" << path << "': input_dim '" << get("input_dim") << "' is not in [1, " << kMaxDim << "]");
  DSP_DEMAND(parse_int(get("act_dim"), act_dim) && act_dim > 0 && act_dim <= kMaxDim,
             "dataset '" << path << "': act_dim '" << get("act_dim") << "' is not in [1, " << kMaxDim << "]");
  DSP_DEMAND(clean_episodes + perturbed_episodes > 0, "dataset '" << path << "' declares no episodes");
  // The per-episode lines are optional (older files lack them); present, they must add up.
  if (meta.count("non_finite_episodes"))
    DSP_DEMAND(parse_int(get("non_finite_episodes"), d.non_finite_episodes) && d.non_finite_episodes >= 0,
               "dataset '" << path << "': non_finite_episodes '" << get("non_finite_episodes") << "' is not a count");
  if (meta.count("clean_attempt_ends")) {
    const auto f = split(get("clean_attempt_ends"));
    int previous = 0;
    for (const auto& text : f) {
      int end = 0;
      DSP_DEMAND(parse_int(text, end) && end > previous && end <= d.clean_attempts,
                 "dataset '" << path << "': clean_attempt_ends entry '" << text << "' does not rise from "
                             << previous << " and stay within clean_attempts " << d.clean_attempts);
      d.clean_attempt_ends.push_back(end);
      previous = end;
    }
    DSP_DEMAND(int(d.clean_attempt_ends.size()) == clean_episodes,
               "dataset '" << path << "': clean_attempt_ends has " << d.clean_attempt_ends.size() << " entries for "
                           << clean_episodes << " clean episodes");
  }
  if (meta.count("perturbed_final_success")) {
    int successes = 0;
    for (const auto& text : split(get("perturbed_final_success"))) {
      int flag = 0;
      DSP_DEMAND(parse_int(text, flag) && (flag == 0 || flag == 1),
                 "dataset '" << path << "': perturbed_final_success entry '" << text << "' is not 0 or 1");
      d.perturbed_final_success.push_back(static_cast<uint8_t>(flag));
      successes += flag;
    }
    DSP_DEMAND(int(d.perturbed_final_success.size()) == perturbed_episodes,
               "dataset '" << path << "': perturbed_final_success has " << d.perturbed_final_success.size()
                           << " entries for " << perturbed_episodes << " perturbed episodes");
    DSP_DEMAND(std::abs(double(successes) / perturbed_episodes - d.perturbed_success_rate) < 1e-9,
               "dataset '" << path << "': perturbed_final_success has " << successes << " of " << perturbed_episodes
                           << " successful, but perturbed_success_rate is " << get("perturbed_success_rate"));
  }
  DSP_DEMAND(have_header, "dataset '" << path << "' has no column header line (truncated?)");
  std::string expected = "set,episode,perturbed";
  for (int j = 0; j < input_dim; ++j) expected += ",in" + std::to_string(j);
  for (int j = 0; j < act_dim; ++j) expected += ",act" + std::to_string(j);
  DSP_DEMAND(line == expected, path << ":" << line_number << ": the column header does not match input_dim "
                                    << input_dim << " and act_dim " << act_dim);

  SetBuilder sets[2];
  const int declared[2] = {clean_episodes, perturbed_episodes};
  const size_t fields = 3 + size_t(input_dim) + size_t(act_dim);
  int current_set = 0;
  while (next_line()) {
    const auto f = split(line);
    DSP_DEMAND(f.size() == fields, path << ":" << line_number << ": " << f.size() << " fields, expected " << fields);
    int s = -1;
    if (f[0] == "clean") s = 0;
    if (f[0] == "perturbed") s = 1;
    DSP_DEMAND(s >= 0, path << ":" << line_number << ": set '" << f[0] << "' is neither clean nor perturbed");
    DSP_DEMAND(s >= current_set, path << ":" << line_number << ": a clean row after the perturbed rows");
    current_set = s;
    SetBuilder& b = sets[s];
    int32_t episode = 0;
    DSP_DEMAND(parse_int(f[1], episode) && episode >= 0 && episode < declared[s],
               path << ":" << line_number << ": episode '" << f[1] << "' is not in [0, " << declared[s] << ")");
    const int32_t last = b.episode.empty() ? -1 : b.episode.back();
    DSP_DEMAND(episode == last || episode == last + 1,
               path << ":" << line_number << ": episode " << episode << " follows episode " << last);
    b.episodes = episode + 1;
    int label = 0;
    DSP_DEMAND(parse_int(f[2], label) && (label == 0 || label == 1),
               path << ":" << line_number << ": perturbed label '" << f[2] << "' is not 0 or 1");
    for (size_t j = 3; j < fields; ++j) {
      float v = 0;
      DSP_DEMAND(parse_float(f[j], v), path << ":" << line_number << ": '" << f[j] << "' is not a finite number");
      (j < 3 + size_t(input_dim) ? b.inputs : b.actions).push_back(v);
    }
    b.perturbed.push_back(static_cast<uint8_t>(label));
    b.episode.push_back(episode);
  }
  for (int s = 0; s < 2; ++s)
    DSP_DEMAND(sets[s].episodes == declared[s], "dataset '" << path << "' declares " << declared[s] << " "
                                                            << (s ? "perturbed" : "clean") << " episodes but holds "
                                                            << sets[s].episodes << " (truncated?)");
  d.clean = sets[0].build(input_dim, act_dim, false);
  d.perturbed = sets[1].build(input_dim, act_dim, true);
  DSP_DEMAND(perturbed_episodes == 0 || d.noise != "none",
             "dataset '" << path << "' has perturbed episodes but noise 'none'");
  return d;
}

void write_dataset_file(const std::string& path, const DatasetFile& data) {
  file_format::write_sealed(path, "dataset", dataset_file_body(data));
}

DatasetFile read_dataset_file(const std::string& path) {
  const std::string body = file_format::read_sealed(path, "dataset");
  DatasetFile file = parse_dataset_body(body, path);
  file.digest = hex_digest(body);
  return file;
}

Dataset first_episodes(const Dataset& data, int episodes, const std::string& flag, const std::string& path) {
  DSP_DEMAND(episodes >= 0, flag << " must not be negative, got " << episodes);
  DSP_DEMAND(episodes <= data.episodes, flag << " " << episodes << " asks more episodes than dataset '" << path
                                             << "' holds (" << data.episodes << ")");
  if (episodes == data.episodes) return data;
  std::vector<uint8_t> keep(data.size());
  for (int i = 0; i < data.size(); ++i) keep[i] = data.episode[i] < episodes ? 1 : 0;
  Dataset out = data.select(keep);
  out.episodes = episodes;
  return out;
}

}  // namespace dspbench
