// Downwash of each rotor module on the other links: the module's jet pushes every URDF
// <visual> primitive of another leg link, junction or the base that it meets. Its own segment
// (rod, battery, duct) is not counted: the URDF's thrust is what the module gives mounted on it.
// - Momentum theory of a ducted rotor without wake contraction (the duct's exit area is the
//   disc area A = pi R^2, R = rotor_radius) gives a jet of velocity v with T = rho A v^2,
//   i.e. dynamic pressure q = T / (2 A) independent of rho. An obstacle of area a in the jet
//   feels C_d q a along the jet.
// - The jet is sampled by `jet_disc_points` (37 points of equal area on the disc), each the
//   start of a ray along the air's direction that spreads outwards at the round jet's
//   half-width growth rate (downwash_spread = dr/ds); each ray carries the pressure of its
//   share A / 37 of the disc whatever the distance (the jet's momentum flux is conserved as
//   it spreads), so the ray that first meets a primitive pushes it with C_d T / (2 x 37).
//   `ray_entry` is the ray-primitive test. Rays end at downwash_length or at the floor.
//
// Contract
// - The rays are cast every downwash_interval physics steps (the pose moves little in
//   between; the hits stay fixed on the bodies they met), before the thrust; the pushes follow
//   each step's applied thrust, rotor by rotor, just before the rotor's own thrust force.
#pragma once

#include <memory>
#include <vector>

#include "spidar/sim/component.hpp"

namespace spidar {

/// Where the ray o + t d, t in [0, t_max], first meets a primitive given in its own frame
/// (sphere and box centred, cylinder along z): the entry t (0 if o is inside), or -1 if it
/// misses. d need not be a unit vector (t is then in units of |d|).
double ray_entry(const CollisionShape& shape, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max);

/// The downwash rays' start points on a rotor disc of radius R, in the thrust frame's xy
/// plane: the centre and rings of 6, 12, 18 points at radii sqrt((1 + 3k^2) / 37) R, k = 1..3,
/// each point the middle of 1/37 of the disc's area.
std::vector<Eigen::Vector2d> jet_disc_points(double radius);

/// A downwash ray's direction in the thrust frame for a start point p on the disc: the air
/// leaves along -z and spreads outwards at `spread` x (|p| / R).
Eigen::Vector3d jet_ray_direction(const Eigen::Vector2d& p, double radius, double spread);

struct DownwashSettings {
  bool downwash = false;
  double downwash_drag_coefficient = 1.2;  ///< C_d of the obstacles in the jet
  double downwash_spread = 0.1;            ///< dr/ds of the jet's half-width
  double downwash_length = 1.0;            ///< m
  int downwash_interval = 10;              ///< physics steps between ray casts

  template <class V>
  static void fields(V&& v) {
    using S = DownwashSettings;
    v(&S::downwash, {"downwash", "", "any", "each module's jet pushes the other links' <visual> primitives it meets"});
    v(&S::downwash_drag_coefficient,
      {"downwash_drag_coefficient", "", ">= 0", "C_d of the obstacles in the jet"});
    v(&S::downwash_spread, {"downwash_spread", "", ">= 0", "dr/ds of the jet's half-width"});
    v(&S::downwash_length, {"downwash_length", "m", "> 0", "rays end here (or at the floor)"});
    v(&S::downwash_interval, {"downwash_interval", "", ">= 1", "physics steps between ray casts"});
  }
};

class Downwash final : public Component {
 public:
  using Settings = DownwashSettings;
  static std::unique_ptr<Downwash> make(const SimulationConfig& cfg, const RobotModel& model);
  Downwash(const Settings& settings, double rotor_radius);

  const char* name() const override { return "downwash"; }
  void attach(const SimView& view) override;
  void reset(const ResetState& reset, const SimView& view) override;
  void prepare(const SimView& view) override;
  void rotor_push(int rotor, double thrust, SimView& view) override;

  /// Per rotor, the share of its jet's rays that met another link at the last cast.
  Eigen::VectorXd blocked_fraction() const;
  /// Casts every rotor's rays from the present pose (prepare does it every interval).
  void cast(const SimView& view);

 private:
  struct Obstacle {
    int body = 0, segment = 0;
    CollisionShape shape;  // X_LS in the body frame
    double bound = 0.0;    // bounding-sphere radius
  };
  struct Hit {  // where a ray met a body, fixed in that body's frame
    int body = 0;
    Eigen::Vector3d p_I, d_I;
  };
  Settings settings_;
  double radius_;
  std::vector<Obstacle> obstacles_;
  std::vector<int> rotor_segment_;
  std::vector<Eigen::Vector2d> points_;
  std::vector<Eigen::Vector3d> dirs_;
  struct Near {  // an obstacle near a jet, and its primitive's frame in W
    int k;
    Eigen::Isometry3d X_WS, X_SW;
  };
  std::vector<std::vector<Hit>> hits_;  // per rotor, of the last cast
  std::vector<Eigen::Isometry3d> body_poses_;  // workspace of a cast
  std::vector<Near> near_;                     // workspace of a cast
};

}  // namespace spidar
