// The leg-joint command path (spidar/sim/effects/joint_command_path.hpp).
#include "spidar/sim/effects/joint_command_path.hpp"

#include <cmath>

#include "spidar/sim/simulation_config.hpp"

namespace spidar {

std::unique_ptr<JointCommandPath> JointCommandPath::make(const SimulationConfig& cfg, const RobotModel&) {
  auto path = std::make_unique<JointCommandPath>(cfg, cfg.dt);
  if (cfg.joint_command_rate == 0.0 && path->latency_steps_ == 0) return nullptr;
  return path;
}

JointCommandPath::JointCommandPath(const Settings& settings, double dt)
    : settings_(settings), dt_(dt), latency_steps_(static_cast<int>(std::lround(settings.joint_command_latency / dt))) {}

void JointCommandPath::reset(const ResetState& reset, const SimView&) {
  held_ = reset.state.q;
  queue_.clear();
}

// The last target given is sampled at the command rate and released latency_steps later.
void JointCommandPath::command(JointCommands& commands, const SimView& view) {
  const long long steps = view.steps();
  const double rate = settings_.joint_command_rate;
  bool sample = true;
  if (rate > 0.0) {
    const double k_now = std::floor(static_cast<double>(steps) * dt_ * rate + 1e-9);
    const double k_before = std::floor(static_cast<double>(steps - 1) * dt_ * rate + 1e-9);
    sample = k_now > k_before;
  }
  if (sample) queue_.emplace_back(steps + latency_steps_, commands.given);
  while (!queue_.empty() && queue_.front().first <= steps) {
    held_ = queue_.front().second;
    queue_.pop_front();
  }
  commands.target = held_;
}

}  // namespace spidar
