#include "spidar/mission/walk.hpp"

#include <cmath>
#include <sstream>

#include "spidar/control/ground_control.hpp"
#include "spidar/gait/leg_kinematics.hpp"

namespace spidar {
namespace {

// Whether the legs reach a cycle's footholds for `stride` from `pose` (standing, level torso):
// a front leg a stride ahead and lifted there, a rear leg a stride behind (after the torso
// shift) and lifted there, each within the leg IK's reach and the joints' ranges.
bool reaches(const RobotModel& model, const LegKinematics& ik, const GaitConfig& gait, const Eigen::VectorXd& pose,
             double stride, double direction) {
  const Eigen::Vector3d along(std::cos(direction), std::sin(direction), 0.0);  // in B: the torso keeps its heading
  const Eigen::VectorXd lower = model.joint_lower(), upper = model.joint_upper();
  for (int c = 0; c < ik.num_legs(); ++c) {
    const Eigen::Vector3d p = ik.contact_point(c, pose);
    const bool front = p.dot(along) > 0.0;
    Eigen::VectorXd q = pose;
    try {
      ik.solve(c, p + (front ? stride : -stride) * along, q);
    } catch (const ModelError&) {
      return false;
    }
    const LegJoints& j = ik.joints(c);
    const double lifted = q[j.hip_pitch] - (front ? gait.front_lift_angle : gait.lift_angle);
    for (int k : {j.hip_yaw, j.hip_pitch, j.knee_pitch})
      if (q[k] < lower[k] || q[k] > upper[k]) return false;
    if (lifted < lower[j.hip_pitch] || lifted > upper[j.hip_pitch]) return false;
  }
  return true;
}

// The creeping gait in a walking frame at the torso target of the phase's start, turned by
// the walking direction; the gait's load fractions become the feet's force limits.
class WalkRun final : public PhaseRun {
 public:
  WalkRun(PhaseContext& c, const Walk& w)
      : gait_(c.model, config(c.settings.gait, w), c.targets.q, c.targets.base.z()),
        limits_(c.model.num_feet()),
        origin_(c.targets.base.x(), c.targets.base.y(), 0.0),
        R_WI_(Eigen::AngleAxisd(w.direction, Eigen::Vector3d::UnitZ()).toRotationMatrix()),
        cycles_before_(c.targets.gait_cycles),
        contacts_(3, c.model.num_feet()) {
    gait_.set_terrain(c.terrain, origin_, R_WI_);  // footholds on the known ground (none: the floor)
  }

  bool update(PhaseContext& c) override {
    PhaseTargets& out = c.targets;
    contacts_ = R_WI_.transpose() * (c.data->contact_position_W.colwise() - origin_);  // measured (sensors)
    const GaitCommand& g = gait_.update(c.t - c.t0, c.sensors->q, c.sensors->q_dot, &contacts_);
    out.q = g.q_target;
    out.stance = g.stance;
    limits_.update(g.load, g.stance, *c.last_normal, out.normal_limit);  // gait.load_transfer_time
    out.base = origin_ + R_WI_ * g.torso_target_W;
    out.gait_phase = static_cast<int>(g.phase);
    out.gait_cycles = cycles_before_ + g.cycle;
    if (gait_.done()) c.events.event("cycles", g.cycle);
    return gait_.done();
  }

 private:
  static GaitConfig config(GaitConfig cfg, const Walk& w) {
    cfg.cycles = w.cycles;
    cfg.stride = w.stride;
    cfg.direction = w.direction;
    return cfg;
  }
  CreepingGait gait_;
  FootLoadLimits limits_;
  Eigen::Vector3d origin_;
  Eigen::Matrix3d R_WI_;  // the walking frame's axes in W
  int cycles_before_;
  Eigen::Matrix3Xd contacts_;
};

}  // namespace

void Walk::check(const RobotModel& model, const MissionSettings& settings, MissionState& st) const {
  validate_fields(*this);
  if (model.num_feet() < 4) {
    std::ostringstream os;
    os << "the static creeping gait needs at least 4 legs (3 in stance while one steps); "
       << model.description().source << " has " << model.num_feet();
    throw ModelError(os.str());
  }
  // A stride the legs cannot step is refused here, not by the leg IK in the middle of the run
  // (from the pose validation tracks; settings without a standing pose give none).
  if (st.pose.size() != model.num_joints()) return;
  const LegKinematics ik(model);
  if (reaches(model, ik, settings.gait, st.pose, stride, direction)) return;
  double lo = 0.0, hi = stride;  // the largest stride that still reaches, to say what is allowed
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (reaches(model, ik, settings.gait, st.pose, mid, direction) ? lo : hi) = mid;
  }
  std::ostringstream os;
  os << "stride = " << stride << " m is beyond the legs' reach: from the standing pose, along direction = "
     << direction << " rad, a leg steps at most " << std::floor(lo * 1000.0) / 1000.0
     << " m within its joints' ranges and the gait's lift angles";
  throw ModelError(os.str());
}

std::unique_ptr<PhaseRun> Walk::start(PhaseContext& c) const { return std::make_unique<WalkRun>(c, *this); }

}  // namespace spidar
