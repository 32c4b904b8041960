#include "spidar/mission/transform.hpp"

#include <sstream>

namespace spidar {
namespace {

// All joints from the pose at the start to the target pose along a cosine profile.
class TransformRun final : public PhaseRun {
 public:
  TransformRun(const Eigen::VectorXd& from, Eigen::VectorXd to, double time)
      : from_(from), to_(std::move(to)), time_(time) {}
  bool update(PhaseContext& c) override {
    const double s = cosine_profile((c.t - c.t0) / time_);
    c.targets.q = (1.0 - s) * from_ + s * to_;
    return ended_after(c, time_, *this);
  }

 private:
  Eigen::VectorXd from_, to_;
  double time_;
};

}  // namespace

Eigen::VectorXd Transform::target_pose(const RobotModel& model, const MissionSettings& settings) const {
  if (pose == "standing") return settings.standing_pose;
  if (pose == "extended") return Eigen::VectorXd::Zero(model.num_joints());
  return q;
}

void Transform::check(const RobotModel& model, const MissionSettings& settings, MissionState& st) const {
  if (pose != "standing" && pose != "extended" && pose != "q")
    throw ModelError("pose = '" + pose + "' must be 'standing', 'extended' or 'q' (with the angles in q)");
  validate_fields(*this);
  if (pose != "q" && q.size() > 0) {
    std::ostringstream os;
    os << "q = [" << q.transpose() << "] is given, but pose = '" << pose << "': q must be empty unless pose = 'q'";
    throw ModelError(os.str());
  }
  const Eigen::VectorXd to = target_pose(model, settings);
  if (to.size() != model.num_joints()) {
    std::ostringstream os;
    os << "q has " << to.size() << " angles, expected N_J = " << model.num_joints();
    throw ModelError(os.str());
  }
  const Eigen::VectorXd lo = model.joint_lower(), hi = model.joint_upper();
  for (int j = 0; j < to.size(); ++j) {
    if (!std::isfinite(to[j]) || to[j] < lo[j] || to[j] > hi[j]) {
      std::ostringstream os;
      os << "q[" << j << "] (" << model.joint_names()[j] << ") = " << to[j] << " rad is outside [" << lo[j]
         << ", " << hi[j] << "]";
      throw ModelError(os.str());
    }
  }
  check_joint_speed(model, st.pose, to, time);
  st.pose = to;
}

std::unique_ptr<PhaseRun> Transform::start(PhaseContext& c) const {
  return std::make_unique<TransformRun>(c.targets.q, target_pose(c.model, c.settings), time);
}

}  // namespace spidar
