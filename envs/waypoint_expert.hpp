// What the scripted experts of the PSM grasping tasks (envs/psm_grasp_env.cpp) and the Bi-PSM
// tasks (envs/bipsm_env.cpp) share: SurRoL's §3.7 position law toward a waypoint, and the expert
// of a perturbed variant, which labels its own deviation with a shadow clean expert.
#pragma once

#include <memory>
#include <optional>
#include <tuple>
#include <utility>

#include "envs/env.hpp"
#include "envs/psm_kinematics.hpp"

namespace dspbench {

// The position part of the §3.7 law: the error to the waypoint in steps of 1 cm (scaled), scaled
// down so that its largest component is at most 1 (the direction kept), times `gain`.
inline Eigen::Vector3d waypoint_velocity(const Eigen::Vector3d& error, double gain) {
  Eigen::Vector3d d = error / (0.01 * psm::kScaling);
  const double largest = d.cwiseAbs().maxCoeff();
  if (largest > 1.0) d /= largest;
  return gain * d;
}

// A variant runs its own oracle; a shadow clean oracle fed the same states labels deviation, from
// the first step at which the two actions differ. `sense()` reads, once per step, what the
// oracles' act() takes, as a tuple of its arguments; an oracle also has next(), its waypoint.
template <class Oracle, class Sense>
class ShadowedExpert : public Expert {
 public:
  ShadowedExpert(Sense sense, Oracle variant, std::optional<Oracle> clean)
      : sense_(std::move(sense)), variant_(std::move(variant)), clean_(std::move(clean)) {}

  VecD act() override {
    const auto state = sense_();
    VecD a = std::apply([&](const auto&... s) { return variant_.act(s...); }, state);
    if (clean_ && !deviating_) {
      const VecD c = std::apply([&](const auto&... s) { return clean_->act(s...); }, state);
      if (c != a) deviating_ = true;
    }
    return a;
  }
  bool deviating() const override { return deviating_; }
  int waypoint() const override { return variant_.next(); }

 private:
  Sense sense_;
  Oracle variant_;
  std::optional<Oracle> clean_;
  bool deviating_ = false;
};

// Perturbation 0: the clean expert (`clean()` makes its oracle), with no shadow; otherwise the
// variant's (`variant()`), shadowed by a clean one.
template <class Oracle, class Sense, class Clean, class Variant>
std::unique_ptr<Expert> shadowed_expert(int perturbation, Sense sense, const Clean& clean, const Variant& variant) {
  if (perturbation == 0) return std::make_unique<ShadowedExpert<Oracle, Sense>>(std::move(sense), clean(), std::nullopt);
  return std::make_unique<ShadowedExpert<Oracle, Sense>>(std::move(sense), variant(), clean());
}

}  // namespace dspbench
