#include "spidar/mission/land.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "spidar/gait/leg_kinematics.hpp"

namespace spidar {
namespace {

double yaw_of(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

// The legs shaped for the ground under a landing spot (see Land): the joint targets, the
// torso's height and each foot's resting height there, all in W.
struct LandingShape {
  Eigen::VectorXd q;
  double base_z = 0.0;
  Eigen::VectorXd foot_z;
};

[[noreturn]] void refuse_spot(const RobotModel& model, int foot, const Eigen::Vector2d& spot, const std::string& why) {
  std::ostringstream os;
  os << "Land: the legs cannot be shaped for the ground under the landing spot (" << spot.x() << ", " << spot.y()
     << ") in W: foot " << foot << " ('" << model.foot_names()[foot] << "') " << why;
  throw ModelError(os.str());
}

LandingShape shape_for(const RobotModel& model, const Eigen::VectorXd& standing, const TerrainMap& map,
                       const Eigen::Vector2d& cog_xy, double yaw) {
  RobotState s = model.neutral_state();
  s.q = standing;
  s.R_WB = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  const double ground_z = base_height_on_ground(model, s);
  ModelData d(model);
  update(model, s, d);  // base at the origin: p_WC is the CoG's offset from the base
  const Eigen::Matrix2d R = s.R_WB.toRotationMatrix().topLeftCorner<2, 2>();
  const Eigen::Vector2d base_xy = cog_xy - d.p_WC.head<2>();
  const LegKinematics ik(model);
  const int nc = model.num_feet();
  LandingShape out{standing, 0.0, Eigen::VectorXd(nc)};
  Eigen::Matrix3Xd p_B(3, nc);
  for (int c = 0; c < nc; ++c) {
    p_B.col(c) = ik.contact_point(c, standing);
    const Eigen::Vector2d xy = base_xy + R * p_B.col(c).head<2>();
    if (!map.sample(xy.x(), xy.y()).found) {
      std::ostringstream os;
      os << "has no ground under it at (" << xy.x() << ", " << xy.y() << ") in W";
      refuse_spot(model, c, cog_xy, os.str());
    }
    out.foot_z[c] = map.resting_height(xy.x(), xy.y(), model.description().feet[c].radius);
  }
  // The torso as far above the feet's mean as the standing pose is above the floor; each foot
  // lowered or raised from the standing pose by its height against that mean, and where that
  // leaves a joint's range, moved along its leg (out for a raised foot: the knee bends less)
  // by the least that brings it back, at the ground's height there.
  const double mean = out.foot_z.mean();
  out.base_z = ground_z + mean;
  const Eigen::VectorXd lower = model.joint_lower(), upper = model.joint_upper();
  const auto names = model.joint_names();
  constexpr double kStep = 0.01, kFarthest = 0.2;  // m along the leg
  for (int c = 0; c < nc; ++c) {
    // The foot stays on the element under its standing (x, y): off a platform's edge it would
    // stand below it.
    const Eigen::Vector2d along = p_B.col(c).head<2>().normalized();
    const Eigen::Vector2d home = base_xy + R * p_B.col(c).head<2>();
    const int element = map.sample(home.x(), home.y()).element;
    std::string problem;
    bool placed = false;
    for (int k = 0; k <= 2 * static_cast<int>(kFarthest / kStep) && !placed; ++k) {
      const double d = (k % 2 ? 1 : -1) * ((k + 1) / 2) * kStep;  // 0, +1, -1, +2, ... cm
      Eigen::Vector3d target = p_B.col(c);
      target.head<2>() += d * along;
      const Eigen::Vector2d xy = base_xy + R * target.head<2>();
      const TerrainSample ground = map.sample(xy.x(), xy.y());
      if (!ground.found || ground.element != element) continue;
      const double z = map.resting_height(xy.x(), xy.y(), model.description().feet[c].radius);
      target.z() += z - mean;
      std::ostringstream os;
      os << "at height " << z << " m (the feet's mean " << mean << " m)";
      const LegKinematics::Reach r = ik.reach(c, target);
      if (!r.within()) {
        os << ": its sphere's centre would be " << r.distance << " m from the hip pitch axis; the leg reaches "
           << r.shortest << " to " << r.longest << " m";
      } else {
        Eigen::VectorXd q = out.q;
        ik.solve(c, target, q);
        const LegJoints& j = ik.joints(c);
        int outside = -1;
        for (int i : {j.hip_yaw, j.hip_pitch, j.knee_pitch})
          if (q[i] < lower[i] || q[i] > upper[i]) outside = i;
        if (outside < 0) {
          out.q = q;
          out.foot_z[c] = z;
          placed = true;
          continue;
        }
        os << ": joint '" << names[outside] << "' would be at " << q[outside] << " rad, outside its range ["
           << lower[outside] << ", " << upper[outside] << "] rad";
      }
      if (d == 0.0) problem = os.str();
    }
    if (!placed) {
      std::ostringstream os;
      os << problem << " (nor anywhere within " << kFarthest << " m along the leg)";
      refuse_spot(model, c, cog_xy, os.str());
    }
  }
  return out;
}

// Transform to the standing (or shaped) pose if needed, fly over the target, descend,
// touchdown, hand over, settle.
class LandRun final : public PhaseRun {
 public:
  LandRun(PhaseContext& c, const Land& p) : p_(p), standing_(c.settings.standing_pose), from_(c.targets.q) {
    if (c.terrain && !c.terrain->flat()) {
      terrain_ = c.terrain;
      const Eigen::Vector2d spot = p.target ? *p.target : Eigen::Vector2d(c.targets.cog.p_WC.head<2>());
      shape_ = shape_for(c.model, standing_, *terrain_, spot, yaw_of(c.targets.cog.R_WC));
      standing_ = shape_.q;
    }
    transform_ = (standing_ - from_).cwiseAbs().maxCoeff() > 1e-6 ? transform_time_for(c.model, from_, standing_) : 0.0;
    // The standing robot's CoG height with the feet on the floor (level torso).
    RobotState s = c.model.neutral_state();
    s.q = standing_;
    s.p_WB.z() = base_height_on_ground(c.model, s);
    ModelData d(c.model);
    spidar::update(c.model, s, d);
    ground_base_z_ = s.p_WB.z();
    z_end_ = d.p_WC.z() - p.overshoot;
    if (terrain_) {
      // On the terrain: the shaped torso height, the CoG as far above it as in the pose.
      z_end_ = shape_.base_z + (d.p_WC.z() - s.p_WB.z()) - p.overshoot;
      ground_base_z_ = shape_.base_z;
    }
  }

  bool update(PhaseContext& c) override {
    PhaseTargets& out = c.targets;
    const double t = c.t - c.t0;
    if (stage_ == Stage::Transform) {
      const double s = cosine_profile(t / std::max(transform_, 1e-9));
      out.q = (1.0 - s) * from_ + s * standing_;
      if (t < transform_) return false;
      if (p_.target) {
        stage_ = Stage::Approach;
        approach_start_ = t;
        xy0_ = out.cog.p_WC.head<2>();
        approach_time_ = std::max(1.875 * (*p_.target - xy0_).norm() / p_.approach_speed, 1e-9);
      } else {
        start_descent(t, out);
      }
    }
    if (stage_ == Stage::Approach) {
      // Over the target at the CoG target's height, minimum-jerk, velocity and acceleration fed forward.
      const double u = std::clamp((t - approach_start_) / approach_time_, 0.0, 1.0);
      const Eigen::Vector2d d = *p_.target - xy0_;
      CentroidalTarget& target = out.cog;
      target.p_WC.head<2>() = xy0_ + min_jerk_profile(u) * d;
      target.v_WC.head<2>() = (u < 1.0 ? min_jerk_rate(u) / approach_time_ : 0.0) * d;
      target.a_WC.head<2>() = (min_jerk_acceleration(u) / (approach_time_ * approach_time_)) * d;
      if (u < 1.0) return false;
      start_descent(t, out);
    }
    if (stage_ == Stage::Descend) {
      // The CoG target goes down along a minimum-jerk profile; the feet meet the floor on the way.
      const double u = std::clamp((t - descent_start_) / descent_time_, 0.0, 1.0);
      CentroidalTarget& target = out.cog;
      target.p_WC.z() = z0_ + min_jerk_profile(u) * (z_end_ - z0_);
      target.v_WC.z() = (u < 1.0 ? min_jerk_rate(u) / descent_time_ : 0.0) * (z_end_ - z0_);
      target.a_WC.z() = (min_jerk_acceleration(u) / (descent_time_ * descent_time_)) * (z_end_ - z0_);
      if (!touched(c)) {
        if (t - descent_start_ > p_.timeout) {
          std::ostringstream os;
          os << "Land: no touchdown within timeout = " << p_.timeout << " s (feet at heights "
             << c.data->contact_position_W.row(2) << " m" << (terrain_ ? " in W" : "") << ")";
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
      out.base = Eigen::Vector3d(c.sensors->p_WB.x(), c.sensors->p_WB.y(), ground_base_z_ + landed_offset(c));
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
  enum class Stage { Transform, Approach, Descend, Load, Settle };

  void start_descent(double t, const PhaseTargets& out) {
    stage_ = Stage::Descend;
    descent_start_ = t;
    z0_ = out.cog.p_WC.z();
    descent_time_ = std::max(1.875 * (z0_ - z_end_) / p_.descent_speed, 1e-9);
  }

  // Every foot within contact_height of the floor (on terrain: of the ground under it, where
  // its sphere would rest); on terrain the first foot's contact is an event.
  bool touched(const PhaseContext& c) {
    const Eigen::Matrix3Xd& feet = c.data->contact_position_W;
    if (!terrain_) return !(feet.row(2).maxCoeff() > p_.contact_height);
    int down = 0;
    for (int k = 0; k < feet.cols(); ++k)
      down += feet(2, k) - ground_under(c, k) <= p_.contact_height;
    if (down > 0 && !first_contact_) {
      first_contact_ = true;
      c.events.event("first_contact_time", c.t);
    }
    return down == feet.cols();
  }
  double ground_under(const PhaseContext& c, int foot) const {
    const Eigen::Matrix3Xd& feet = c.data->contact_position_W;
    return terrain_->resting_height(feet(0, foot), feet(1, foot), c.model.description().feet[foot].radius);
  }
  // On terrain, how much higher the ground under the feet is than under the planned spot (the
  // robot lands a little off it): the torso target follows.
  double landed_offset(const PhaseContext& c) const {
    if (!terrain_) return 0.0;
    double sum = 0.0;
    for (int k = 0; k < shape_.foot_z.size(); ++k) sum += ground_under(c, k) - shape_.foot_z[k];
    return sum / static_cast<double>(shape_.foot_z.size());
  }

  const Land& p_;
  Eigen::VectorXd standing_, from_;
  const TerrainMap* terrain_ = nullptr;  // null: the plane z = 0
  LandingShape shape_;
  Stage stage_ = Stage::Transform;
  Eigen::Vector2d xy0_ = Eigen::Vector2d::Zero();
  bool first_contact_ = false;
  double transform_ = 0.0, ground_base_z_ = 0.0, z_end_ = 0.0, z0_ = 0.0, approach_start_ = 0.0, approach_time_ = 1.0;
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
