#include "spidar/mission/takeoff.hpp"

#include <cmath>

namespace spidar {
namespace {

// Roll, pitch, yaw's yaw of R = Rz(yaw) Ry(pitch) Rx(roll).
double yaw_of(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

// The climb: a cosine profile of the CoG target's height, its velocity as the target velocity
// (so the D term does not brake the climb) and its acceleration fed forward (so the integral
// does not wind up behind it).
class TakeoffRun final : public PhaseRun {
 public:
  TakeoffRun(PhaseContext& c, const Takeoff& p) : p_(p) {
    PhaseTargets& out = c.targets;
    out.aerial = true;
    // Hold the CoG and the heading where they are; the flight controller starts over.
    out.cog = CentroidalTarget();
    out.cog.p_WC = c.data->p_WC;
    out.cog.R_WC = Eigen::AngleAxisd(yaw_of(c.data->R_WB), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    out.take_off_gain_ramp = p.gain_ramp;
    z0_ = c.data->p_WC.z();
    c.events.first("takeoff_time", c.t);
    c.events.event("takeoff_time", c.t);
  }
  bool update(PhaseContext& c) override {
    const double u = std::clamp((c.t - c.t0) / p_.time, 0.0, 1.0);
    CentroidalTarget& target = c.targets.cog;
    target.p_WC.z() = z0_ + p_.climb * cosine_profile(u);
    target.v_WC.z() = u < 1.0 ? p_.climb * 0.5 * M_PI / p_.time * std::sin(M_PI * u) : 0.0;
    target.a_WC.z() = u < 1.0 ? p_.climb * 0.5 * M_PI * M_PI / (p_.time * p_.time) * std::cos(M_PI * u) : 0.0;
    return ended_after(c, p_.time, *this);
  }

 private:
  const Takeoff& p_;
  double z0_ = 0.0;
};

}  // namespace

void Takeoff::check(const RobotModel&, const MissionSettings&, MissionState& st) const {
  validate_fields(*this);
  st.aerial = true;
}

std::unique_ptr<PhaseRun> Takeoff::start(PhaseContext& c) const { return std::make_unique<TakeoffRun>(c, *this); }

}  // namespace spidar
