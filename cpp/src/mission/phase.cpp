#include "spidar/mission/phase.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace spidar {

const char* to_string(Mode mode) {
  switch (mode) {
    case Mode::Terrestrial: return "on the ground";
    case Mode::Aerial: return "in the air";
    case Mode::Keep: return "either";
  }
  return "?";
}

bool time_reached(double t, double end) {
  constexpr double kTimeTolerance = 1e-9;  // s
  return t >= end - kTimeTolerance;
}

bool ended_after(const PhaseContext& c, double duration, PhaseRun& run) {
  if (!time_reached(c.t, c.t0 + duration)) return false;
  run.nominal_end = c.t0 + duration;
  return true;
}

void check_joint_speed(const RobotModel& model, const Eigen::VectorXd& from, const Eigen::VectorXd& to, double time) {
  const double peak = 0.5 * M_PI * (to - from).cwiseAbs().maxCoeff() / time;
  if (peak > model.joint_max_velocity().minCoeff()) {
    std::ostringstream os;
    os << "time = " << time << " s asks the joints for " << peak << " rad/s, above their limit of "
       << model.joint_max_velocity().minCoeff() << " rad/s";
    throw ModelError(os.str());
  }
}

double transform_time_for(const RobotModel& model, const Eigen::VectorXd& from, const Eigen::VectorXd& to) {
  return std::max(1.0, 0.5 * M_PI * (to - from).cwiseAbs().maxCoeff() / (0.8 * model.joint_max_velocity().minCoeff()));
}

bool mission_starts_in_air(const Mission& mission) {
  for (const auto& p : mission) {
    if (p->needs() == Mode::Aerial) return true;
    if (p->needs() == Mode::Terrestrial) return false;
  }
  return false;
}

MissionState validate_mission(const RobotModel& model, const MissionSettings& settings, const Mission& mission,
                              const MissionState* start, int first_index) {
  MissionState st;
  bool lasts = start != nullptr;  // an extension of a mission that ran may add 0 s phases
  if (start) {
    st = *start;
  } else {
    if (mission.empty()) throw ModelError("mission: no phases (give at least one)");
    st.aerial = mission_starts_in_air(mission);
    st.pose = st.aerial ? Eigen::VectorXd::Zero(model.num_joints()) : settings.standing_pose;
  }
  for (size_t i = 0; i < mission.size(); ++i) {
    std::ostringstream where;
    where << "mission[" << first_index + static_cast<int>(i) << "] ";
    if (!mission[i]) throw ModelError(where.str() + "is empty (None)");
    const Phase& p = *mission[i];
    where << p.type() << ": ";
    if (p.needs() != Mode::Keep && (p.needs() == Mode::Aerial) != st.aerial) {
      std::ostringstream os;
      os << where.str() << "needs the robot " << to_string(p.needs()) << ", but it is "
         << (st.aerial ? "in the air" : "on the ground")
         << (i > 0 || first_index > 0 ? " after the phase before" : " at the start")
         << (st.aerial ? " (Land first)" : " (Takeoff first)");
      throw ModelError(os.str());
    }
    st.instant = false;
    try {
      p.check(model, settings, st);
    } catch (const ModelError& e) {
      throw ModelError(where.str() + e.what());
    }
    lasts |= !st.instant;
    if (p.leaves() != Mode::Keep) st.aerial = p.leaves() == Mode::Aerial;
  }
  if (!lasts)
    throw ModelError("mission: every phase lasts 0 s (a duration of 0, a FlyTo to where it is with hold = 0): "
                     "the run would have no tick; give a phase a duration");
  if (!st.bounded && !settings.run_has_limit)
    throw ModelError("mission: a phase lasts forever (duration = inf) and scenario.duration is 0 (no limit): "
                     "give the phase a duration or the run a limit");
  return st;
}

}  // namespace spidar
