// The static creeping gait of Sec. IV-E: one leg lifted at a time, in the order
// front-left, front-right, torso shift, rear-right, rear-left; stride = torso displacement
// per cycle, along +x of the walking frame.
//
// Contract
// - The planner is open-loop in the paper's sense: footholds and torso path are planned in
//   a walking frame fixed at the start pose (level, floor at z = 0, x along the walking
//   direction, which may be turned from the torso's x axis), and joint targets come
//   from the analytic leg IK for the planned torso pose. Feedback enters only through the
//   touchdown detector (joint-angle error, no foot sensor) and the phase transitions
//   (a phase ends when its joints have reached their targets).
// - Per leg step: Lift (inner pitch raised by the lift angle), Swing (to the pose above the
//   new foothold: yaw and knee final, inner pitch still raised), Lower (inner pitch alone),
//   touchdown when q_d - q < touchdown_threshold with the angle steady for touchdown_hold;
//   then the contact set goes back from 3 to 4. With load_transfer_time > 0 (beyond the
//   paper) an Unload phase before the Lift ramps the foot's load fraction 1 -> 0 with the
//   foot still in the contact set, and a Load phase after the touchdown ramps it 0 -> 1.
// - Terrain (set_terrain, beyond the paper's flat floor): with a known map, every foothold's
//   height is the map's under the foot (the sphere's lowest point when it rests on the surface
//   plane there) and each torso shift raises or lowers the torso by the change of the mean
//   foothold height, so the torso keeps its height above the support. Every foothold keeps
//   edge_margin from an edge or a gap (the surface within that radius departs from the plane
//   through the foothold by less than edge_height): an unsafe one moves to the nearest safe
//   point within foothold_search. The whole walk is planned and checked when the map is set:
//   a foothold with no safe point near it, or one the leg cannot reach from the planned torso
//   (lifted, placed, and after the next torso shift, within the joints' ranges), is refused
//   with ModelError naming the cycle, the foot, the foothold and the reach, before anything
//   moves. Without a map (or on the plane alone) the plan is the flat-floor plan above,
//   unchanged.
// - update() is called at the control rate; it allocates nothing after construction.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <string>
#include <vector>

#include "spidar/common/fields.hpp"
#include "spidar/common/profiles.hpp"
#include "spidar/gait/leg_kinematics.hpp"
#include "spidar/terrain/terrain_map.hpp"

namespace spidar {

struct GaitConfig {
  double stride = 0.2;               ///< m, torso displacement per cycle
  double lift_angle = 0.2;           ///< rad, inner-pitch raise of the rear legs
  double front_lift_angle = 0.4;     ///< rad, inner-pitch raise of the front legs
  double touchdown_threshold = 0.1;  ///< rad, Delta q_c
  double touchdown_hold = 0.5;       ///< s the touchdown condition must hold
  double steady_rate = 0.05;         ///< rad/s: "the angle steady"
  double reach_tolerance = 0.03;     ///< rad: a phase's joints have reached their targets
  double torso_speed = 0.03;         ///< m/s of the torso shift (kept within the joint speed limit)
  double load_transfer_time = 0.0;   ///< s of each Unload / Load phase (0: the paper's instant switch)
  /// Feedback footholds (beyond the paper; its future work, Sec. V-C): at the start and at every
  /// touchdown the gait takes the foot's measured contact point as its foothold, so the
  /// stance legs' targets (solved for the planned torso) agree with where the feet stand;
  /// swing targets stay the planned footholds. Needs the measured contacts in update().
  bool feedback_footholds = false;
  /// Rolling feet (beyond the paper): a sphere foot in stance rolls on the floor as its link
  /// turns, its contact point moving by r (dphi x z) for a link rotation dphi; the stance IK
  /// of the torso shift then solves for the rolled contact points (a few fixed-point
  /// iterations), so the legs' targets agree with where the rolling feet are.
  bool rolling_feet = false;
  /// Walking direction, rad about z from the torso's x axis at the start: the walking frame
  /// is turned by it, the torso keeps its heading (0: along +x, as in the paper).
  double direction = 0.0;
  int cycles = 5;
  /// Terrain (beyond the paper's flat floor): a foothold keeps this far from an edge or a gap.
  double edge_margin = 0.03;
  /// The surface within edge_margin may depart this much from the plane through the foothold.
  double edge_height = 0.01;
  /// An unsafe foothold moves to the nearest safe point at most this far from the plan.
  double foothold_search = 0.1;

  /// The gait's settings (a run's `gait.*`); cycles, stride and direction are every Walk's own.
  template <class V>
  static void fields(V&& v) {
    using G = GaitConfig;
    v(&G::lift_angle, {"lift_angle", "rad", "> 0", "inner-pitch raise of the rear legs"});
    v(&G::front_lift_angle, {"front_lift_angle", "rad", "> 0", "inner-pitch raise of the front legs"});
    v(&G::touchdown_threshold, {"touchdown_threshold", "rad", "> 0", "Delta q_c of the touchdown detector"});
    v(&G::touchdown_hold, {"touchdown_hold", "s", ">= 0", "how long the touchdown condition must hold"});
    v(&G::steady_rate, {"steady_rate", "rad/s", "> 0", "a joint this slow is steady"});
    v(&G::reach_tolerance, {"reach_tolerance", "rad", "> 0", "a phase's joints have reached their targets"});
    v(&G::torso_speed, {"torso_speed", "m/s", "> 0", "speed of the torso shift"});
    v(&G::load_transfer_time, {"load_transfer_time", "s", ">= 0", "each Unload / Load phase (0: instant switch)"});
    v(&G::feedback_footholds, {"feedback_footholds", "", "any", "measured contact points as footholds"});
    v(&G::rolling_feet, {"rolling_feet", "", "any", "the stance IK follows the rolling sphere feet"});
    v(&G::edge_margin, {"edge_margin", "m", ">= 0", "on terrain, footholds keep this far from edges and gaps"});
    v(&G::edge_height, {"edge_height", "m", "> 0", "a surface departing more within edge_margin is an edge"});
    v(&G::foothold_search, {"foothold_search", "m", ">= 0", "an unsafe foothold moves at most this far"});
  }
  void validate() const;             ///< throws ModelError naming the field
};

enum class GaitPhase { Stand, Lift, Swing, Lower, TorsoShift, Done, Unload, Load };
const char* to_string(GaitPhase phase);

struct GaitCommand {
  Eigen::VectorXd q_target;  ///< N_J joint targets
  std::vector<bool> stance;  ///< N_c, feet in contact (allocation contact set)
  /// N_c, fraction of its load a stance foot may carry (minimum-jerk ramps in the Unload and
  /// Load phases; 1 otherwise): the closed loop bounds the foot's allocated force by it.
  Eigen::VectorXd load;
  GaitPhase phase = GaitPhase::Stand;
  int leg = -1;              ///< foot index of the moving leg, -1 for the torso
  int cycle = 0;             ///< completed cycles
  Eigen::Vector3d torso_target_W = Eigen::Vector3d::Zero();  ///< planned base position
};

class CreepingGait {
 public:
  /// `q_stand`: the standing joint angles at the start; `base_height`: planned torso
  /// height above the floor. The walking frame is the start pose (base at x = y = 0) turned
  /// by config.direction; positions in and out of update() are in it.
  /// Throws ModelError for a robot with fewer than 4 legs (no static support while stepping).
  CreepingGait(const RobotModel& model, const GaitConfig& config, const Eigen::VectorXd& q_stand,
               double base_height);

  /// Advance the plan: t [s], measured q and qdot (N_J). Returns the command for this tick.
  /// `contacts_walk`: measured contact points of the feet in the walking frame (3 x N_c,
  /// floor at z = 0), used by feedback_footholds; may be null otherwise.
  const GaitCommand& update(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                            const Eigen::Matrix3Xd* contacts_walk = nullptr);
  /// Footholds on the terrain of `map` (kept by pointer: it must outlive the gait), the walking
  /// frame at `origin_W` with axes `R_WI` in W (z up, its z the world's). Call before the first
  /// update; the start footholds take the map's heights. Throws ModelError when no ground lies
  /// under a foot.
  void set_terrain(const TerrainMap* map, const Eigen::Vector3d& origin_W, const Eigen::Matrix3d& R_WI);
  /// The height of a foot's lowest point resting on the terrain at (x, y) of the walking frame
  /// (0 without a map).
  double foothold_height(int leg, double x, double y) const;
  /// Whether a foot may stand at (x, y) of the walking frame: ground there, and no edge or gap
  /// within edge_margin (true without a map).
  bool safe_foothold(double x, double y) const;
  /// The planned footholds on the terrain (walking frame): entry cycle * N_c + foot is where the
  /// foot steps in that cycle (empty without a map).
  const std::vector<Eigen::Vector3d>& terrain_plan() const { return plan_; }
  const GaitCommand& command() const { return cmd_; }
  bool done() const { return cmd_.phase == GaitPhase::Done; }
  /// Leg order of one cycle; -1 marks the torso shift.
  const std::vector<int>& sequence() const { return sequence_; }

 private:
  void start_step(double t);
  void lift(double t);
  void next_step(double t);
  void take_measured_foothold(int leg, const Eigen::Matrix3Xd* contacts_walk);
  // The foot links' rotations at q (one model update), for `leg` or every leg (-1).
  void set_reference_rotations(const Eigen::VectorXd& q, int leg = -1);
  void solve_all(const Eigen::Vector3d& base);
  bool reached(const Eigen::VectorXd& q, int leg) const;
  double lift_of(int leg) const;
  // Terrain: plan every cycle's footholds and torso heights, refusing what cannot be stepped.
  void plan_terrain();
  Eigen::Vector3d place_foothold(int leg, const Eigen::Vector3d& nominal, const Eigen::Vector3d& base, int cycle) const;
  // "" when the leg reaches `foothold` (walking frame) from the torso at `base` (lifted by
  // `lift` as well), else what is wrong.
  std::string reach_problem(int leg, const Eigen::Vector3d& foothold, const Eigen::Vector3d& base, double lift) const;
  std::string describe_foot(int leg) const;
  Eigen::Vector3d to_world(const Eigen::Vector3d& p) const { return origin_W_ + R_WI_ * p; }

  const RobotModel* model_;
  GaitConfig cfg_;
  LegKinematics ik_;
  double height_;
  Eigen::Matrix3d R_IB_;           // base axes in the walking frame: a turn by -direction
  std::vector<int> sequence_;
  int step_ = 0;                   // index into sequence_
  Eigen::Matrix3Xd foothold_;      // contact points the stance IK uses, walking frame
  Eigen::Matrix3Xd planned_;       // the plan's footholds (swing targets), walking frame
  bool measured_start_ = false;
  // Rolling feet: each foot link's rotation (in B, level base) when its foothold was set.
  std::vector<Eigen::Matrix3d> R_ref_;
  ModelData data_;
  RobotState work_;
  Eigen::Vector3d base_;           // planned base position, walking frame
  Eigen::Vector3d shift_from_, shift_to_;
  const TerrainMap* terrain_ = nullptr;  // null: the flat floor z = 0
  double start_support_ = 0.0;           // mean foothold height at the start (walking frame)
  std::vector<Eigen::Vector3d> plan_;    // terrain_plan()
  Eigen::Vector3d origin_W_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WI_ = Eigen::Matrix3d::Identity();
  double phase_start_ = 0.0, shift_time_ = 0.0, touchdown_since_ = -1.0;
  GaitCommand cmd_;
};

}  // namespace spidar
