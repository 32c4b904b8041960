#include "spidar/loop/scenario.hpp"

#include <cmath>
#include <sstream>

namespace spidar {

void Scenario::check_relations(const std::string& prefix) const {
  // The estimator's prediction integrates the accelerometer; without it f_B reads 0 (free fall).
  if (estimator.enabled && !sim.imu_accel)
    throw ModelError(prefix + "estimator.enabled = true needs " + prefix +
                     "sim.imu_accel = true (the estimate integrates the accelerometer)");
  if (log_rate > control_rate * (1.0 + 1e-9)) {
    std::ostringstream os;
    os << prefix << "log_rate = " << log_rate << " Hz must be in [0, control_rate = " << control_rate
       << " Hz] (0: a row every control tick)";
    throw ModelError(os.str());
  }
  if (log_rate > 0.0) {
    // A row stands for a whole number of control ticks, as a tick for physics steps.
    const double ticks = control_rate / log_rate;
    if (std::abs(ticks - std::round(ticks)) > 1e-6 * ticks) {
      const double n = std::floor(ticks);
      std::ostringstream os;
      os << prefix << "log_rate = " << log_rate << " Hz does not divide control_rate = " << control_rate
         << " Hz: a log row must be a whole number of control ticks; the rates nearest are "
         << control_rate / (n + 1.0) << " and " << control_rate / n << " Hz (0: every tick)";
      throw ModelError(os.str());
    }
  }
  if (control_rate * sim.dt > 1.0 + 1e-9) {
    std::ostringstream os;
    os << prefix << "control_rate = " << control_rate << " Hz is faster than the physics: it must be at most 1 / sim.dt = "
       << 1.0 / sim.dt << " Hz";
    throw ModelError(os.str());
  }
  // A tick is a whole number of physics steps: a rate that does not divide the physics rate
  // would run at another rate than the one asked for.
  const double steps = 1.0 / (control_rate * sim.dt);
  if (std::abs(steps - std::round(steps)) > 1e-6 * steps) {
    const double n = std::floor(steps);
    std::ostringstream os;
    os << prefix << "control_rate = " << control_rate << " Hz does not divide the physics rate " << 1.0 / sim.dt
       << " Hz (sim.dt = " << sim.dt << " s): a control tick must be a whole number of physics steps; the rates "
       << "nearest are " << 1.0 / ((n + 1.0) * sim.dt) << " and " << 1.0 / (n * sim.dt) << " Hz";
    throw ModelError(os.str());
  }
}

void Scenario::validate(const RobotModel& model) const {
  validate_fields(*this);
  const double tick = steps_per_tick() * sim.dt;
  if (duration > 0.0 && std::floor(duration / tick + 1e-9) < 1.0) {  // as the loop counts its ticks
    std::ostringstream os;
    os << "duration = " << duration << " s is shorter than one control tick (" << tick << " s at control_rate = "
       << control_rate << " Hz): the run would have no tick (0: no limit)";
    throw ModelError(os.str());
  }
  terrain.validate("terrain.");
  const double bound = terrestrial_torque_bound(model, *this);
  if (joint_torque_reserve >= bound) {
    std::ostringstream os;
    os << "joint_torque_reserve = " << joint_torque_reserve << " N m must be below the terrestrial joint torque bound "
       << bound << " N m";
    throw ModelError(os.str());
  }
  for (size_t i = 0; i < external_wrenches.size(); ++i) {
    const ExternalWrench& w = external_wrenches[i];
    const std::string where = "external_wrenches[" + std::to_string(i) + "]";
    if (model.description().link_index(w.link) < 0)
      throw ModelError(where + ".link = '" + w.link + "' must be a link of " + model.description().source);
    for (size_t j = 0; j < i; ++j)
      if (external_wrenches[j].link == w.link)
        throw ModelError(where + ".link '" + w.link + "' already has a wrench (one per link)");
  }
}

int Scenario::steps_per_tick() const {
  return std::max(1, static_cast<int>(std::lround(1.0 / (control_rate * sim.dt))));
}

int Scenario::log_interval() const {
  return log_rate > 0.0 ? std::max(1, static_cast<int>(std::lround(control_rate / log_rate))) : 1;
}

double terrestrial_torque_bound(const RobotModel& model, const Scenario& sc) {
  const double tau_bar = sc.terrestrial_allocation.max_joint_torque;
  return tau_bar > 0.0 ? tau_bar : model.joint_max_torque().minCoeff();
}

AllocationConfig terrestrial_allocation_config(const RobotModel& model, const Scenario& sc) {
  AllocationConfig c = sc.terrestrial_allocation;
  if (sc.joint_torque_reserve > 0.0) c.max_joint_torque = terrestrial_torque_bound(model, sc) - sc.joint_torque_reserve;
  return c;
}

Eigen::VectorXd standing_pose(const RobotModel& model, const Scenario& sc) {
  return standing_joint_angles(model, sc.inner_pitch, sc.outer_pitch);
}

MissionSettings mission_settings(const RobotModel& model, const Scenario& sc) {
  MissionSettings s;
  s.standing_pose = standing_pose(model, sc);
  s.gait = sc.gait;
  s.run_has_limit = sc.duration > 0.0;
  return s;
}

}  // namespace spidar
