// StaticTrack-v0 (§10D) and ActiveTrack-v0 (§10E): keep a red cube at the image centre with
// camera-velocity (cVc) control, among 18 distractor cubes.
#include <algorithm>
#include <cmath>


#include "core/error.hpp"
#include "core/rng.hpp"
#include "envs/ecm_env.hpp"
#include "envs/tasks.hpp"

namespace dspbench {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kCubeZ = 0.05;

// Image-based visual servoing oracle shared by both tracking tasks (§10D).
class TrackingExpert : public Expert {
 public:
  TrackingExpert(EcmEnv& env, double dead_band, double gain) : env_(env), dead_band_(dead_band), gain_(gain) {}
  VecD act() override {
    const Vector2d c = env_.current_image().centroid;
    const Vector2d h = 256.0 * c;  // SurRoL scales by 256 (not the 128 half-width)
    env_.set_pixel_error(h);
    if (h.norm() < dead_band_ && std::abs(env_.wz()) < 0.1) return VecD::Zero(3);
    const double f = 128.0 / ecm::kTanHalfFov;
    Eigen::Matrix<double, 2, 3> l;
    l << -f, 0, h.x(), 0, -f, h.y();
    Vector3d a = 0.5 * (ecm::pinv(l) * h) / 0.01;
    const double largest = a.cwiseAbs().maxCoeff();
    if (largest > 1.0) a /= largest;
    return VecD(gain_ * a);
  }
  bool deviating() const override { return false; }

 private:
  EcmEnv& env_;
  double dead_band_;
  double gain_;
};

[[noreturn]] void no_perturbations(const std::string& task, int perturbation) {
  DSP_FAIL(task << " has no perturbation " << perturbation
                << ": the paper defines no trajectory perturbations for ECM tasks; only 0 (clean) is valid");
}

TaskSpec tracking_spec(const char* name, const char* description, int goal_dim, int horizon) {
  TaskSpec s;
  s.name = name;
  s.arm = "ECM";
  s.description = description;
  s.obs_dim = 10;
  s.goal_dim = goal_dim;
  s.act_dim = 3;
  s.horizon = horizon;
  return s;
}

}  // namespace

std::vector<Eigen::Vector2d> periodic_spline(const std::vector<Eigen::Vector2d>& points, int samples) {
  const int n = static_cast<int>(points.size());
  DSP_DEMAND(n >= 3 && samples >= 2, "periodic_spline needs >= 3 points and >= 2 samples");
  std::vector<double> t(n + 1, 0.0);
  for (int i = 1; i <= n; ++i) t[i] = t[i - 1] + (points[i % n] - points[i - 1]).norm();
  for (double& v : t) v /= t[n];
  std::vector<double> h(n);
  for (int i = 0; i < n; ++i) h[i] = t[i + 1] - t[i];
  // Second derivatives M of the periodic C2 cubic: a cyclic tridiagonal system, solved densely
  // (n is 12) by Gaussian elimination with partial pivoting, two right-hand sides (x, y).
  std::vector<std::vector<double>> a(n, std::vector<double>(n + 2, 0.0));
  for (int i = 0; i < n; ++i) {
    const int prev = (i + n - 1) % n;
    const int next = (i + 1) % n;
    a[i][prev] += h[prev];
    a[i][i] += 2 * (h[prev] + h[i]);
    a[i][next] += h[i];
    const Vector2d r = 6 * ((points[next] - points[i]) / h[i] - (points[i] - points[prev]) / h[prev]);
    a[i][n] = r.x();
    a[i][n + 1] = r.y();
  }
  for (int col = 0; col < n; ++col) {
    int pivot = col;
    for (int row = col + 1; row < n; ++row) {
      if (std::abs(a[row][col]) > std::abs(a[pivot][col])) pivot = row;
    }
    std::swap(a[col], a[pivot]);
    for (int row = col + 1; row < n; ++row) {
      const double f = a[row][col] / a[col][col];
      for (int k = col; k < n + 2; ++k) a[row][k] -= f * a[col][k];
    }
  }
  std::vector<Vector2d> m(n);
  for (int row = n - 1; row >= 0; --row) {
    Vector2d v(a[row][n], a[row][n + 1]);
    for (int k = row + 1; k < n; ++k) v -= a[row][k] * m[k];
    m[row] = v / a[row][row];
  }
  std::vector<Eigen::Vector2d> out;
  out.reserve(samples);
  int seg = 0;
  for (int k = 0; k < samples; ++k) {
    const double u = static_cast<double>(k) / (samples - 1);
    while (seg < n - 1 && u > t[seg + 1]) ++seg;
    const int next = (seg + 1) % n;
    const double hs = h[seg];
    const double l = t[seg + 1] - u;
    const double r = u - t[seg];
    const Vector2d& mi = m[seg];
    const Vector2d& mj = m[next];
    out.push_back(mi * (l * l * l) / (6 * hs) + mj * (r * r * r) / (6 * hs) + (points[seg] / hs - mi * hs / 6) * l +
                  (points[next] / hs - mj * hs / 6) * r);
  }
  return out;
}

// ---------------------------------------------------------------- StaticTrack
const TaskSpec& StaticTrackEnv::task_spec() {
  static const TaskSpec spec = tracking_spec(
      "StaticTrack",
      "ECM centres a static red cube among 18 distractors in its image with camera-velocity control; "
      "success when the target's image centroid is within 0.01 (normalised) of the centre.",
      3, 50);
  return spec;
}

void StaticTrackEnv::setup_scene(Rng& rng) {
  reset_joints({0, 0, 0.04, 0});
  const auto centres = sample_cube_centres(rng, {}, 19, -0.5, 0.5, -0.4, 0.4, 0.15);
  for (const Vector2d& c : centres) add_cube(Vector3d(c.x(), c.y(), kCubeZ), rng.uniform(-3.14, 3.14), 0.05);
}

void StaticTrackEnv::apply_action(const double* a) { command_cvc(Vector3d(a[0], a[1], a[2])); }

StepResult StaticTrackEnv::observe(bool finite) const {
  StepResult r;
  r.observation.resize(10);
  write_tracking_observation(r.observation.data());
  r.desired_goal = VecD::Zero(3);
  score_sparse(r, finite, [&] { return image_.centroid.norm() < kSuccessRadius; });
  return r;
}

std::unique_ptr<Expert> StaticTrackEnv::make_expert(int perturbation, Rng& /*rng*/) {
  DSP_DEMAND(world_ != nullptr, "StaticTrack: make_expert() called before reset()");
  if (perturbation != 0) no_perturbations("StaticTrack", perturbation);
  return std::make_unique<TrackingExpert>(*this, 1.0, 0.8);
}

// ---------------------------------------------------------------- ActiveTrack
const TaskSpec& ActiveTrackEnv::task_spec() {
  static const TaskSpec spec = tracking_spec(
      "ActiveTrack",
      "ECM keeps a red cube that moves on a closed spline (one lap per 200 steps) at its image centre, "
      "among 18 distractors; dense reward. Success (ours): target in view with its centroid within 0.2 of the image centre on each of "
      "the last 50 steps.",
      0, 500);
  return spec;
}

ActiveTrackEnv::~ActiveTrackEnv() { release_world(); }

void ActiveTrackEnv::release_world() {
  if (pin_ && world_) world_->world().removeConstraint(pin_);
  pin_ = nullptr;
  pin_owner_.reset();
}

void ActiveTrackEnv::setup_scene(Rng& rng) {
  reset_joints({0, 0, 0.02, 0});
  // Trajectory (§10E): 3 points in each quadrant block around a random split point.
  const double x_lo = -0.3, x_hi = 0.6, y_lo = -0.4, y_hi = 0.4;
  const double bx = rng.uniform(0.15 - 0.09, 0.15 + 0.09);
  const double by = rng.uniform(-0.08, 0.08);
  auto block = [&](double xa, double xb, double ya, double yb) {
    std::vector<Vector2d> p(3);
    for (Vector2d& v : p) v = Vector2d(rng.uniform(xa, xb), rng.uniform(ya, yb));
    return p;
  };
  auto ul = block(x_lo, bx, by, y_hi);
  auto bl = block(x_lo, bx, y_lo, by);
  auto br = block(bx, x_hi, y_lo, by);
  auto ur = block(bx, x_hi, by, y_hi);
  std::sort(ul.begin(), ul.end(), [](const Vector2d& a, const Vector2d& b) { return a.y() > b.y(); });
  std::sort(bl.begin(), bl.end(), [](const Vector2d& a, const Vector2d& b) { return a.y() > b.y(); });
  std::sort(br.begin(), br.end(), [](const Vector2d& a, const Vector2d& b) { return a.x() < b.x(); });
  std::sort(ur.begin(), ur.end(), [](const Vector2d& a, const Vector2d& b) { return a.x() > b.x(); });
  std::vector<Vector2d> points;
  for (const auto* part : {&ul, &bl, &br, &ur}) points.insert(points.end(), part->begin(), part->end());
  trajectory_ = periodic_spline(points, kTrajectorySamples);
  // SurRoL carries the index over from the previous episode; we start at 0 so that an episode
  // depends on its seed only.
  index_ = 0;
  steps_in_radius_ = 0;
  lost_ = false;

  btRigidBody* target = add_cube(Vector3d(trajectory_[0].x(), trajectory_[0].y(), kCubeZ),
                                 rng.uniform(-90 * ecm::kDeg, 90 * ecm::kDeg), 0.04);
  target->setActivationState(DISABLE_DEACTIVATION);
  pin_owner_ = std::make_unique<btPoint2PointConstraint>(*target, btVector3(0, 0, 0));
  pin_ = pin_owner_.get();
  pin_->m_setting.m_impulseClamp = btScalar(50.0 * BulletWorld::kTimeStep);  // max force 50
  world_->world().addConstraint(pin_);
  const auto centres = sample_cube_centres(rng, {trajectory_[0]}, 18, -0.5, 0.6, -0.4, 0.4, 0.12);
  for (size_t i = 1; i < centres.size(); ++i) {
    add_cube(Vector3d(centres[i].x(), centres[i].y(), 0.04), rng.uniform(-3.14, 3.14), 0.04);
  }
}

void ActiveTrackEnv::apply_action(const double* a) { command_cvc(Vector3d(a[0], a[1], a[2])); }

void ActiveTrackEnv::simulate_step() {
  simulate(kSubstepsPerStep);
  for (int i = 0; i < kSamplesPerStep; ++i) {
    index_ = (index_ + 1) % kTrajectorySamples;
    pin_->setPivotB(btVector3(btScalar(trajectory_[index_].x()), btScalar(trajectory_[index_].y()), btScalar(kCubeZ)));
    substep();
  }
}

bool ActiveTrackEnv::target_lost() const { return lost_; }

void ActiveTrackEnv::after_step() {
  const Vector2d c = image_.centroid;
  const bool inside = image_.in_view && c.norm() < kSuccessRadius;
  steps_in_radius_ = inside ? steps_in_radius_ + 1 : 0;
  lost_ = lost_ || !(c.x() > -1.2 && c.x() < 1.1) || !(c.y() > -1.1 && c.y() < 1.1);
}

StepResult ActiveTrackEnv::observe(bool finite) const {
  StepResult r;
  r.observation.resize(10);
  write_tracking_observation(r.observation.data());
  r.desired_goal = VecD::Zero(0);
  r.finite = finite && r.observation.allFinite();
  r.reward = 1.0 - (image_.centroid.norm() / 2.0 + 0.1 * std::abs(wz_));
  r.success = r.finite && steps_in_radius_ >= kSuccessWindow;
  return r;
}

void ActiveTrackEnv::append_task_state(std::vector<double>& out) const {
  out.insert(out.end(), {double(index_), double(steps_in_radius_), lost_ ? 1.0 : 0.0});
}

std::unique_ptr<Expert> ActiveTrackEnv::make_expert(int perturbation, Rng& /*rng*/) {
  DSP_DEMAND(world_ != nullptr, "ActiveTrack: make_expert() called before reset()");
  if (perturbation != 0) no_perturbations("ActiveTrack", perturbation);
  return std::make_unique<TrackingExpert>(*this, 8.0, 1.0);
}

std::unique_ptr<Env> make_static_track() { return std::make_unique<StaticTrackEnv>(); }
std::unique_ptr<Env> make_active_track() { return std::make_unique<ActiveTrackEnv>(); }

}  // namespace dspbench
