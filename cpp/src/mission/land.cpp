#include "spidar/mission/land.hpp"

#include <sstream>

namespace spidar {
namespace {

// Transform to the standing pose (if needed), descend, touchdown, hand over, settle.
class LandRun final : public PhaseRun {
 public:
  LandRun(PhaseContext& c, const Land& p) : p_(p), standing_(c.settings.standing_pose), from_(c.targets.q) {
    transform_ = (standing_ - from_).cwiseAbs().maxCoeff() > 1e-6 ? transform_time_for(c.model, from_, standing_) : 0.0;
    // The standing robot's CoG height with the feet on the floor (level torso).
    RobotState s = c.model.neutral_state();
    s.q = standing_;
    s.p_WB.z() = base_height_on_ground(c.model, s);
    ModelData d(c.model);
    spidar::update(c.model, s, d);
    ground_base_z_ = s.p_WB.z();
    z_end_ = d.p_WC.z() - p.overshoot;
  }

  bool update(PhaseContext& c) override {
    PhaseTargets& out = c.targets;
    const double t = c.t - c.t0;
    if (stage_ == Stage::Transform) {
      const double s = cosine_profile(t / std::max(transform_, 1e-9));
      out.q = (1.0 - s) * from_ + s * standing_;
      if (t < transform_) return false;
      stage_ = Stage::Descend;
      descent_start_ = t;
      z0_ = out.cog.p_WC.z();
      descent_time_ = std::max(1.875 * (z0_ - z_end_) / p_.descent_speed, 1e-9);
    }
    if (stage_ == Stage::Descend) {
      // The CoG target goes down along a minimum-jerk profile; the feet meet the floor on the way.
      const double u = std::clamp((t - descent_start_) / descent_time_, 0.0, 1.0);
      CentroidalTarget& target = out.cog;
      target.p_WC.z() = z0_ + min_jerk_profile(u) * (z_end_ - z0_);
      target.v_WC.z() = (u < 1.0 ? min_jerk_rate(u) / descent_time_ : 0.0) * (z_end_ - z0_);
      target.a_WC.z() = (min_jerk_acceleration(u) / (descent_time_ * descent_time_)) * (z_end_ - z0_);
      if (c.data->contact_position_W.row(2).maxCoeff() > p_.contact_height) {
        if (t - descent_start_ > p_.timeout) {
          std::ostringstream os;
          os << "Land: no touchdown within timeout = " << p_.timeout << " s (feet at heights "
             << c.data->contact_position_W.row(2) << " m)";
          throw SimulationError(os.str());
        }
        return false;
      }
      // Touchdown of every foot: terrestrial mode, the feet's load ramped in.
      stage_ = Stage::Load;
      touchdown_ = t;
      c.events.event("touchdown_time", c.t);
      out.aerial = false;
      out.q = standing_;
      out.restart_joint_profiles = true;
      std::fill(out.stance.begin(), out.stance.end(), true);
      out.base = Eigen::Vector3d(c.sensors->p_WB.x(), c.sensors->p_WB.y(), ground_base_z_);
      reference_ = c.model.total_mass() * kGravity / c.model.num_feet();
    }
    const double since = t - touchdown_;
    if (stage_ == Stage::Load) {
      const double u = p_.load_time > 0.0 ? since / p_.load_time : 1.0;
      out.normal_limit.setConstant(u < 1.0 ? min_jerk_profile(u) * reference_ : std::numeric_limits<double>::infinity());
      if (u < 1.0) return false;
      stage_ = Stage::Settle;
      c.events.event("loaded_time", c.t);
    }
    // Settle: steady base (sensors) for settle_hold, or the timeout.
    const SensorReadings& s = *c.sensors;
    const bool steady = s.v_WB.norm() < p_.settle_speed && s.w_B.norm() < p_.settle_rate;
    if (!steady) steady_since_ = -1.0;
    else if (steady_since_ < 0.0) steady_since_ = c.t;
    if (steady_since_ >= 0.0 && c.t - steady_since_ >= p_.settle_hold) {
      c.events.event("stable_time", steady_since_);
      return true;
    }
    if (since >= p_.load_time + p_.settle_timeout) {
      c.events.event("stable_time", -1.0);
      return true;
    }
    return false;
  }

 private:
  enum class Stage { Transform, Descend, Load, Settle };
  const Land& p_;
  Eigen::VectorXd standing_, from_;
  Stage stage_ = Stage::Transform;
  double transform_ = 0.0, ground_base_z_ = 0.0, z_end_ = 0.0, z0_ = 0.0;
  double descent_start_ = 0.0, descent_time_ = 1.0, touchdown_ = 0.0, reference_ = 0.0, steady_since_ = -1.0;
};

}  // namespace

void Land::check(const RobotModel&, const MissionSettings& settings, MissionState& st) const {
  validate_fields(*this);
  st.pose = settings.standing_pose;
  st.aerial = false;
}

std::unique_ptr<PhaseRun> Land::start(PhaseContext& c) const { return std::make_unique<LandRun>(c, *this); }

}  // namespace spidar
