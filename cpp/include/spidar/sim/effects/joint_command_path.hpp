// The leg-joint command path: targets reach the servos only at the command rate (the last
// target given is sampled at each instant and held) and that long after they were sampled
// (the bus delay), as the real robot's 10 Hz joint commands do. The gimbals are not on it.
//
// Contract
// - Sampling instants are the physics steps where floor(t rate) increases (t = 0 included);
//   the latency is rounded to whole physics steps. Off (rate 0, latency 0): every target
//   reaches the servos at once.
#pragma once

#include <deque>
#include <memory>
#include <utility>

#include "spidar/sim/component.hpp"

namespace spidar {

struct JointCommandPathSettings {
  double joint_command_rate = 0.0;     ///< Hz; 0 passes every target at once
  double joint_command_latency = 0.0;  ///< s, rounded to whole physics steps

  template <class V>
  static void fields(V&& v) {
    using S = JointCommandPathSettings;
    v(&S::joint_command_rate, {"joint_command_rate", "Hz", ">= 0; 0: every step",
                               "leg-joint targets reach the servos at this rate"});
    v(&S::joint_command_latency,
      {"joint_command_latency", "s", "[0, 1]", "delay of the leg-joint commands, rounded to whole steps"});
  }
};

class JointCommandPath final : public Component {
 public:
  using Settings = JointCommandPathSettings;
  static std::unique_ptr<JointCommandPath> make(const SimulationConfig& cfg, const RobotModel& model);
  JointCommandPath(const Settings& settings, double dt);

  const char* name() const override { return "joint_command_path"; }
  void reset(const ResetState& reset, const SimView& view) override;
  void command(JointCommands& commands, const SimView& view) override;

 private:
  Settings settings_;
  double dt_;
  int latency_steps_;
  Eigen::VectorXd held_;                                    // the last target released
  std::deque<std::pair<long long, Eigen::VectorXd>> queue_;  // (release step, target)
};

}  // namespace spidar
