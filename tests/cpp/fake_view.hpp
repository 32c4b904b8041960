// A SimView without a physics engine, for testing one component alone: every link is a body
// of its own (link frame = body frame), poses come from the model's forward kinematics of a
// state, joint angles and rates and the base are plain values the test sets, and the forces
// a component adds are recorded.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "spidar/model/robot_model.hpp"
#include "spidar/sim/component.hpp"
#include "spidar_robot.hpp"

namespace spidar::testing {

struct FakeView final : SimView {
  struct Force {
    int body;
    Eigen::Vector3d f_W, p_W;  // p_W: NaN for a force at the base's COM
  };

  explicit FakeView(const RobotModel& m, double step = 1e-3) : robot(m), step_dt(step) {
    const int ns = m.num_joints() + 2 * m.num_rotors();
    q.setZero(ns);
    q_dot.setZero(ns);
    pose(m.neutral_state());
  }
  /// Link and rotor poses of `state` (the model's forward kinematics); joint angles from it.
  void pose(const RobotState& state) {
    ModelData data(robot);
    update(robot, state, data);
    links.clear();
    for (int l = 0; l < robot.num_links(); ++l) links.push_back(data.X_WL(l));
    rotors.clear();
    for (const RotorDescription& r : robot.description().rotors) rotors.push_back(links[r.thrust_link]);
    q << state.q, state.phi, state.theta;
  }

  const RobotModel& model() const override { return robot; }
  double dt() const override { return step_dt; }
  long long steps() const override { return step_count; }
  BaseSample base() const override {
    BaseSample b = truth;
    b.time = static_cast<double>(step_count) * step_dt;
    return b;
  }
  Eigen::Vector3d base_com_velocity() const override { return v_com; }
  double joint_angle(int servo) const override { return q[servo]; }
  double joint_rate(int servo) const override { return q_dot[servo]; }
  void servo_encoder(int servo, double& angle, double& rate) const override {
    if (law) {
      law->servo_encoder(servo, q_dot[servo], angle, rate);
    } else {
      angle = q[servo];
      rate = q_dot[servo];
    }
  }
  Eigen::Isometry3d rotor_pose(int rotor) const override { return rotors[rotor]; }
  int body_of_link(int link) const override { return link; }
  Eigen::Isometry3d link_in_body(int) const override { return Eigen::Isometry3d::Identity(); }
  Eigen::Isometry3d body_pose(int body) const override { return links[body]; }
  Eigen::Vector3d point_in_body(int body, const Eigen::Vector3d& p_W) const override {
    return links[body].inverse() * p_W;
  }
  Eigen::Vector3d direction_in_body(int body, const Eigen::Vector3d& d_W) const override {
    return links[body].linear().transpose() * d_W;
  }
  void add_base_force(const Eigen::Vector3d& f_W) override {
    forces.push_back({0, f_W, Eigen::Vector3d::Constant(std::nan(""))});
  }
  void add_body_force(int body, const Eigen::Vector3d& d_I, double magnitude, const Eigen::Vector3d& p_I) override {
    forces.push_back({body, magnitude * (links[body].linear() * d_I), links[body] * p_I});
  }

  const RobotModel& robot;
  double step_dt;
  long long step_count = 0;
  BaseSample truth;
  Eigen::Vector3d v_com = Eigen::Vector3d::Zero();
  Eigen::VectorXd q, q_dot;  // per servo index
  std::vector<Eigen::Isometry3d> links, rotors;
  const Component* law = nullptr;  // the servo law whose encoders servo_encoder reads
  std::vector<Force> forces;
};

}  // namespace spidar::testing
