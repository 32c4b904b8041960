#include "spidar/mission/walk.hpp"

#include <sstream>

#include "spidar/control/ground_control.hpp"

namespace spidar {
namespace {

// The creeping gait in a walking frame at the torso target of the phase's start, turned by
// the walking direction; the gait's load fractions become the feet's force limits.
class WalkRun final : public PhaseRun {
 public:
  WalkRun(PhaseContext& c, const Walk& w)
      : gait_(c.model, config(c.settings.gait, w), c.targets.q, c.targets.base.z()),
        limits_(c.model.num_feet()),
        origin_(c.targets.base.x(), c.targets.base.y(), 0.0),
        R_WI_(Eigen::AngleAxisd(w.direction, Eigen::Vector3d::UnitZ()).toRotationMatrix()),
        cycles_before_(c.targets.gait_cycles),
        contacts_(3, c.model.num_feet()) {
    gait_.set_terrain(c.terrain, origin_, R_WI_);  // footholds on the known ground (none: the floor)
  }

  bool update(PhaseContext& c) override {
    PhaseTargets& out = c.targets;
    contacts_ = R_WI_.transpose() * (c.data->contact_position_W.colwise() - origin_);  // measured (sensors)
    const GaitCommand& g = gait_.update(c.t - c.t0, c.sensors->q, c.sensors->q_dot, &contacts_);
    out.q = g.q_target;
    out.stance = g.stance;
    limits_.update(g.load, g.stance, *c.last_normal, out.normal_limit);  // gait.load_transfer_time
    out.base = origin_ + R_WI_ * g.torso_target_W;
    out.gait_phase = static_cast<int>(g.phase);
    out.gait_cycles = cycles_before_ + g.cycle;
    if (gait_.done()) c.events.event("cycles", g.cycle);
    return gait_.done();
  }

 private:
  static GaitConfig config(GaitConfig cfg, const Walk& w) {
    cfg.cycles = w.cycles;
    cfg.stride = w.stride;
    cfg.direction = w.direction;
    return cfg;
  }
  CreepingGait gait_;
  FootLoadLimits limits_;
  Eigen::Vector3d origin_;
  Eigen::Matrix3d R_WI_;  // the walking frame's axes in W
  int cycles_before_;
  Eigen::Matrix3Xd contacts_;
};

}  // namespace

void Walk::check(const RobotModel& model, const MissionSettings&, MissionState&) const {
  validate_fields(*this);
  if (model.num_feet() < 4) {
    std::ostringstream os;
    os << "the static creeping gait needs at least 4 legs (3 in stance while one steps); "
       << model.description().source << " has " << model.num_feet();
    throw ModelError(os.str());
  }
}

std::unique_ptr<PhaseRun> Walk::start(PhaseContext& c) const { return std::make_unique<WalkRun>(c, *this); }

}  // namespace spidar
