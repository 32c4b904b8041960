#include "spidar/mission/leg_lift.hpp"

#include <cmath>
#include <sstream>

namespace spidar {
namespace {

// The schedule: the foot's load ramped out over load_transfer_time (so the contact-set switch
// does not jump the thrusts and the joint torques), the inner pitch raised and held, lowered
// back, touchdown by the joint-error threshold, the load ramped back in.
class LegLiftRun final : public PhaseRun {
 public:
  LegLiftRun(PhaseContext& c, const LegLift& p)
      : p_(p), joint_(LegKinematics(c.model).joints(p.leg).hip_pitch), q_down_(c.targets.q[joint_]) {}

  bool update(PhaseContext& c) override {
    PhaseTargets& out = c.targets;
    const double T = p_.load_transfer_time, t = c.t, t_off = c.t0 + T, t_down = t_off + p_.hold;
    const int leg = p_.leg;
    const GaitConfig& gait = c.settings.gait;
    if (T > 0.0 && t < t_off) {
      if (unload_from_ < 0.0) unload_from_ = std::max((*c.last_normal)[leg], 1.0);
      out.normal_limit[leg] = unload_from_ * (1.0 - min_jerk_profile((t - (t_off - T)) / T));
    } else if (t < t_down) {
      out.stance[leg] = false;
      out.q[joint_] = p_.pitch;
    } else {
      out.q[joint_] = q_down_;
      const SensorReadings& s = *c.sensors;
      const bool touching =
          out.q[joint_] - s.q[joint_] < gait.touchdown_threshold && std::abs(s.q_dot[joint_]) < gait.steady_rate;
      if (!out.stance[leg]) {
        if (!touching) touchdown_since_ = -1.0;
        else if (touchdown_since_ < 0.0) touchdown_since_ = t;
        else if (t - touchdown_since_ >= gait.touchdown_hold) {
          out.stance[leg] = true;
          touchdown_time_ = t;
          c.events.event("touchdown_time", t);
          c.events.first("touchdown_time", t);
        }
        if (!out.stance[leg] && t - t_down > p_.timeout) {
          c.events.event("touchdown_time", -1.0);
          return true;  // no touchdown: the foot stays out of the contact set
        }
      }
      if (touchdown_time_ >= 0.0) {
        const double u = T > 0.0 ? (t - touchdown_time_) / T : 1.0;
        out.normal_limit[leg] =
            u < 1.0 ? min_jerk_profile(u) * std::max(unload_from_, 1.0) : std::numeric_limits<double>::infinity();
        return u >= 1.0;
      }
    }
    return false;
  }

 private:
  const LegLift& p_;
  int joint_;
  double q_down_;
  double unload_from_ = -1.0, touchdown_since_ = -1.0, touchdown_time_ = -1.0;
};

}  // namespace

void LegLift::check(const RobotModel& model, const MissionSettings&, MissionState&) const {
  if (leg < 0 || leg >= model.num_feet()) {
    std::ostringstream os;
    os << "leg = " << leg << " must be a foot index (0.." << model.num_feet() - 1 << ")";
    throw ModelError(os.str());
  }
  validate_fields(*this);
  const int joint = LegKinematics(model).joints(leg).hip_pitch;
  const double lo = model.joint_lower()[joint], hi = model.joint_upper()[joint];
  if (pitch < lo || pitch > hi) {
    std::ostringstream os;
    os << "pitch = " << pitch << " rad must be within the joint's range [" << lo << ", " << hi << "]";
    throw ModelError(os.str());
  }
}

std::unique_ptr<PhaseRun> LegLift::start(PhaseContext& c) const { return std::make_unique<LegLiftRun>(c, *this); }

}  // namespace spidar
