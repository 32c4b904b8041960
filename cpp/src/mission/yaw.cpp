#include "spidar/mission/yaw.hpp"

namespace spidar {
namespace {

// R_WC(t) = Rz(angle s(u)) R_WC(0), s the minimum-jerk profile of u = t / time; the desired body
// rate of eq 14 is the turn's rate about world z in the target's own axes.
class YawRun final : public PhaseRun {
 public:
  YawRun(PhaseContext& c, const Yaw& p) : p_(p), R0_(c.targets.cog.R_WC) {}
  bool update(PhaseContext& c) override {
    const double u = std::clamp((c.t - c.t0) / p_.time, 0.0, 1.0);
    CentroidalTarget& target = c.targets.cog;
    target.R_WC = Eigen::AngleAxisd(p_.angle * min_jerk_profile(u), Eigen::Vector3d::UnitZ()) * R0_;
    target.omega_C = target.R_WC.transpose() * Eigen::Vector3d(0.0, 0.0, p_.angle * min_jerk_rate(u) / p_.time);
    return ended_after(c, p_.time, *this);
  }

 private:
  const Yaw& p_;
  Eigen::Matrix3d R0_;
};

}  // namespace

void Yaw::check(const RobotModel&, const MissionSettings&, MissionState&) const { validate_fields(*this); }

std::unique_ptr<PhaseRun> Yaw::start(PhaseContext& c) const { return std::make_unique<YawRun>(c, *this); }

}  // namespace spidar
