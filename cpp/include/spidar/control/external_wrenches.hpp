// Wrenches the environment puts on links during a run (a payload, a push, a tool in contact:
// aerial manipulation), and the feed-forward of the ones the controller knows.
//
// Contract
// - ExternalWrench is a setting: force and torque in W applied at point_L fixed on `link`
//   during [start, stop). The loop applies it in the simulation.
// - KnownWrenches gives, for the known ones active at t, their wrench about the CoG (C axes,
//   subtracted from the desired wrench of eq 15) and their term of eq 18 (-J^T f, added to the
//   joint torques the allocation must balance).
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "spidar/common/fields.hpp"
#include "spidar/model/robot_model.hpp"

namespace spidar {

using Vector6d = Eigen::Matrix<double, 6, 1>;

struct ExternalWrench {
  std::string link;                                      ///< any link of the description
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();     ///< N
  Eigen::Vector3d torque_W = Eigen::Vector3d::Zero();    ///< N m
  Eigen::Vector3d point_L = Eigen::Vector3d::Zero();     ///< m, in the link frame
  double start = 0.0;                                    ///< s
  double stop = 1e300;                                   ///< s
  /// The controller counters it by feed-forward (eqs 15 and 18); otherwise it is a disturbance
  /// only the feedback sees.
  bool known = false;

  template <class V>
  static void fields(V&& v) {
    v(&ExternalWrench::link, {"link", "", "any", "the link it acts on (a name of the URDF)"});
    v(&ExternalWrench::force_W, {"force", "N", "finite", "force, W axes"});
    v(&ExternalWrench::torque_W, {"torque", "N m", "finite", "torque, W axes"});
    v(&ExternalWrench::point_L, {"point", "m", "finite", "where it acts, in the link frame"});
    v(&ExternalWrench::start, {"start", "s", "finite", "from this mission time"});
    v(&ExternalWrench::stop, {"stop", "s", "finite or inf", "until this mission time (inf: never stops)"});
    v(&ExternalWrench::known, {"known", "", "any", "countered by feed-forward (else a disturbance)"});
  }
  void check_relations(const std::string& prefix) const;
};

class KnownWrenches {
 public:
  KnownWrenches(const RobotModel& model, const std::vector<ExternalWrench>& wrenches);
  /// Whether wrench i acts at mission time t.
  bool active(size_t i, double t) const { return t >= wrenches_[i].start && t < wrenches_[i].stop; }
  /// The known ones' feed-forward at time t for the model at the measured state.
  void update(double t, const ModelData& data);
  bool any_known() const { return any_known_; }
  const Vector6d& wrench() const { return wrench_; }          ///< about the CoG, C axes [N, N m]
  const Eigen::VectorXd& torque() const { return torque_; }   ///< N_J [N m]
  const std::vector<ExternalWrench>& wrenches() const { return wrenches_; }

 private:
  const RobotModel& model_;
  std::vector<ExternalWrench> wrenches_;
  std::vector<int> link_;
  bool any_known_ = false;
  Vector6d wrench_ = Vector6d::Zero();
  Eigen::VectorXd torque_;
  Eigen::MatrixXd J_;
};

}  // namespace spidar
