#include "spidar/mission/fly_to.hpp"

namespace spidar {
namespace {

// Straight minimum-jerk segments through the waypoints, then a hold.
class FlyToRun final : public PhaseRun {
 public:
  FlyToRun(PhaseContext& c, const FlyTo& p) : hold_(p.hold) {
    const Eigen::Vector3d start = c.targets.cog.p_WC;
    Eigen::Vector3d from = start;
    double t = 0.0;
    for (const Eigen::Vector3d& w : p.waypoints) {
      const Eigen::Vector3d to = p.relative ? Eigen::Vector3d(start + w) : w;
      const double T = std::max(1.875 * (to - from).norm() / p.speed, 1e-9);
      segments_.push_back({from, to, t, T});
      t += T;
      from = to;
    }
    end_ = t;
  }
  bool update(PhaseContext& c) override {
    const double t = c.t - c.t0;
    const Segment* seg = &segments_.back();
    for (const Segment& s : segments_)
      if (t < s.start + s.time) {
        seg = &s;
        break;
      }
    const double u = std::clamp((t - seg->start) / seg->time, 0.0, 1.0);
    const Eigen::Vector3d d = seg->to - seg->from;
    CentroidalTarget& target = c.targets.cog;
    target.p_WC = seg->from + min_jerk_profile(u) * d;
    target.v_WC = (u > 0.0 && u < 1.0 ? min_jerk_rate(u) / seg->time : 0.0) * d;
    target.a_WC = (min_jerk_acceleration(u) / (seg->time * seg->time)) * d;
    return ended_after(c, end_ + hold_, *this);
  }

 private:
  struct Segment {
    Eigen::Vector3d from, to;
    double start, time;
  };
  std::vector<Segment> segments_;
  double end_ = 0.0, hold_;
};

}  // namespace

void FlyTo::check(const RobotModel&, const MissionSettings&, MissionState&) const {
  if (waypoints.empty()) throw ModelError("waypoints is empty: give at least one [x, y, z]");
  validate_fields(*this);
}

std::unique_ptr<PhaseRun> FlyTo::start(PhaseContext& c) const { return std::make_unique<FlyToRun>(c, *this); }

}  // namespace spidar
