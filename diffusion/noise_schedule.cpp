#include "diffusion/noise_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.hpp"

namespace dspbench::diffusion {

namespace {
constexpr double kLinearBeta0 = 0.1;
constexpr double kLinearBeta1 = 20.0;
constexpr double kCosineS = 0.008;
constexpr double kCosineTMax = 0.9946;
}  // namespace

ScheduleKind parse_schedule(std::string_view name) {
  if (name == "linear") return ScheduleKind::kLinear;
  if (name == "cosine") return ScheduleKind::kCosine;
  DSP_FAIL("unknown noise schedule '" << name << "' (expected linear or cosine)");
}

std::string schedule_name(ScheduleKind kind) { return kind == ScheduleKind::kLinear ? "linear" : "cosine"; }

NoiseSchedule::NoiseSchedule(ScheduleKind kind) : kind_(kind) {
  // Beyond 0.9946 the cosine α collapses to ~0 and σ/α explodes, hence the shorter range.
  t_max_ = kind == ScheduleKind::kLinear ? 1.0 : kCosineTMax;
}

double NoiseSchedule::alpha(double t) const {
  if (kind_ == ScheduleKind::kLinear) {
    const double log_alpha = -(kLinearBeta1 - kLinearBeta0) / 4.0 * t * t - kLinearBeta0 / 2.0 * t;
    return std::exp(log_alpha);
  }
  const double half_pi = std::numbers::pi / 2.0;
  const double tc = std::clamp(t, 0.0, kCosineTMax);
  return std::cos(half_pi * (tc + kCosineS) / (1.0 + kCosineS)) / std::cos(half_pi * kCosineS / (1.0 + kCosineS));
}

double NoiseSchedule::sigma(double t) const {
  const double a = alpha(t);
  return std::sqrt(std::max(0.0, 1.0 - a * a));
}

DdpmCoefficients ddpm_coefficients(const NoiseSchedule& schedule, int steps) {
  DSP_DEMAND(steps >= 1, "sample_steps must be >= 1, got " << steps);
  DdpmCoefficients c;
  const std::size_t n = static_cast<std::size_t>(steps) + 1;
  c.t.resize(n);
  c.alpha.resize(n);
  c.sigma.resize(n);
  c.std.assign(n, 0.0);
  c.ratio.assign(n, 0.0);
  c.eps_coeff.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    c.t[i] = schedule.t_min() + (schedule.t_max() - schedule.t_min()) * static_cast<double>(i) / steps;
    c.alpha[i] = schedule.alpha(c.t[i]);
    c.sigma[i] = schedule.sigma(c.t[i]);
  }
  for (std::size_t i = 1; i < n; ++i) {
    const double r = c.alpha[i] / c.alpha[i - 1];
    c.std[i] = c.sigma[i - 1] / c.sigma[i] * std::sqrt(1.0 - r * r);
    c.ratio[i] = c.alpha[i - 1] / c.alpha[i];
    c.eps_coeff[i] = std::sqrt(c.sigma[i - 1] * c.sigma[i - 1] - c.std[i] * c.std[i] + 1e-8);
  }
  return c;
}

}  // namespace dspbench::diffusion
