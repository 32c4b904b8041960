#include "spidar/mission/fly_to.hpp"

#include <cmath>
#include <sstream>

namespace spidar {
namespace {

std::string point_text(const Eigen::Vector3d& p) {
  std::ostringstream os;
  os << "[" << p.x() << ", " << p.y() << ", " << p.z() << "]";
  return os.str();
}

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

void FlyTo::check(const RobotModel& model, const MissionSettings&, MissionState& st) const {
  if (waypoints.empty()) throw ModelError("waypoints is empty: give at least one [x, y, z]");
  validate_fields(*this);
  // Where the rotors cannot take the CoG: below the height at which the pose's lowest foot
  // touches the floor (absolute waypoints), ...
  RobotState s = model.neutral_state();
  s.q = st.pose;
  s.p_WB.z() = base_height_on_ground(model, s);
  ModelData data(model);
  update(model, s, data);
  const double lowest = data.p_WC.z();
  // ... or faster than the thrust margin over the weight can accelerate it within a segment:
  // a segment of length d reaches the peak speed v only if v^2 <= a_max d (min-jerk asks 1.64 v^2 / d).
  const double a_max = model.max_thrust().sum() / model.total_mass() - kGravity;
  bool from_known = relative;  // a relative path starts at offset 0; an absolute one where the target is
  Eigen::Vector3d from = Eigen::Vector3d::Zero();
  bool moves = false;
  for (size_t i = 0; i < waypoints.size(); ++i) {
    const Eigen::Vector3d& w = waypoints[i];
    if (!relative && w.z() < lowest) {
      std::ostringstream os;
      os << "waypoints[" << i << "] = " << point_text(w) << ": z is below " << lowest
         << " m, the CoG height at which this pose's lowest foot touches the floor: the rotors cannot fly the "
            "robot there (a Land phase puts it on the ground)";
      throw ModelError(os.str());
    }
    const double d = (w - from).norm();
    if (from_known && d > 0.0 && speed * speed > a_max * d) {
      std::ostringstream os;
      os << "speed = " << speed << " m/s cannot be reached on the " << d << " m segment to waypoints[" << i
         << "]: it needs at least speed^2 / length = " << speed * speed / d << " m/s^2, the rotors give at most "
         << a_max << " m/s^2 (their thrust margin over the weight); lower the speed";
      throw ModelError(os.str());
    }
    moves |= !from_known || d > 0.0;
    from = w;
    from_known = true;
  }
  st.instant = !moves && hold == 0.0;
}

std::unique_ptr<PhaseRun> FlyTo::start(PhaseContext& c) const { return std::make_unique<FlyToRun>(c, *this); }

}  // namespace spidar
