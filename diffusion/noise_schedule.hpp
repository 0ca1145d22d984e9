// Variance-preserving noise schedules of the continuous-time diffusion SDE (spec §5):
// x_t = α(t)·x_0 + σ(t)·ε with α² + σ² = 1.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace dspbench::diffusion {

enum class ScheduleKind { kLinear, kCosine };

ScheduleKind parse_schedule(std::string_view name);  // "linear" | "cosine"
std::string schedule_name(ScheduleKind kind);

class NoiseSchedule {
 public:
  explicit NoiseSchedule(ScheduleKind kind);

  double alpha(double t) const;
  double sigma(double t) const;
  double t_min() const { return t_min_; }
  double t_max() const { return t_max_; }
  ScheduleKind kind() const { return kind_; }

 private:
  ScheduleKind kind_;
  double t_min_ = 1e-3;
  double t_max_ = 1.0;
};

// Coefficients of the N-step DDPM sampler on the uniform grid t_i = linspace(t_min, t_max, N+1)
// (spec §6). Entries i = 1..N are used; index 0 holds t_0, α_0, σ_0 and zeros elsewhere.
struct DdpmCoefficients {
  std::vector<double> t;
  std::vector<double> alpha;
  std::vector<double> sigma;
  std::vector<double> std;         // (σ_{i−1}/σ_i)·sqrt(1 − (α_i/α_{i−1})²)
  std::vector<double> ratio;       // α_{i−1}/α_i
  std::vector<double> eps_coeff;   // sqrt(σ_{i−1}² − std_i² + 1e-8)
};

DdpmCoefficients ddpm_coefficients(const NoiseSchedule& schedule, int steps);

}  // namespace dspbench::diffusion
