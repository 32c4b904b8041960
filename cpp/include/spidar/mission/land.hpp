// Land (air -> ground): descend onto the feet and hand over to the terrestrial mode.
#pragma once

#include <optional>

#include "spidar/mission/phase.hpp"

namespace spidar {

/// Transform to the standing pose if needed, descend onto the feet (the CoG target goes
/// `overshoot` below where the standing robot's CoG is, minimum-jerk with peak speed
/// descent_speed), detect the touchdown (every foot's sphere within contact_height of the
/// floor, from the sensors and the model), hand over to terrestrial mode with the feet's
/// allocated load ramped in over load_time, and end once the stance is steady (base speed below
/// settle_speed and body rate below settle_rate for settle_hold) or settle_timeout after the
/// touchdown. Throws SimulationError if no touchdown comes within `timeout`.
///
/// With a `target` the CoG target first flies (minimum-jerk, peak approach_speed, at its
/// height) over that point before the descent. On a known terrain other than the plane (beyond
/// the paper) the legs are pre-shaped for the ground under the landing spot: each foot's
/// standing (x, y) under the level torso, lowered or raised to the height at which its sphere
/// rests on the map there, the torso that much above the feet's mean as the standing pose is
/// above the floor; each foot touches when within contact_height of the ground under it, and
/// the terrestrial mode takes the shaped pose with its torso height. A spot whose ground the
/// legs cannot reach (or with no ground under a foot) is refused with ModelError at the
/// phase's start, naming the foot.
struct Land final : PhaseOf<Land> {
  static constexpr PhaseKind kKind{"Land", Mode::Aerial, Mode::Terrestrial};
  double descent_speed = 0.15;   ///< m/s
  double overshoot = 0.05;       ///< m
  double contact_height = 0.01;  ///< m
  double load_time = 1.0;        ///< s
  double settle_speed = 0.01;    ///< m/s
  double settle_rate = 0.02;     ///< rad/s
  double settle_hold = 0.5;      ///< s
  double settle_timeout = 5.0;   ///< s
  double timeout = 30.0;         ///< s
  std::optional<Eigen::Vector2d> target;  ///< m, (x, y) in W the CoG lands over (none: where its target is)
  double approach_speed = 0.2;            ///< m/s
  template <class V>
  static void fields(V&& v) {
    v(&Land::descent_speed, {"descent_speed", "m/s", "> 0", "peak speed of the descent"});
    v(&Land::overshoot, {"overshoot", "m", ">= 0", "the CoG target ends this far below the standing CoG"});
    v(&Land::contact_height, {"contact_height", "m", "> 0", "a foot within this of the floor touches"});
    v(&Land::load_time, {"load_time", "s", ">= 0", "the feet's load ramped in over this"});
    v(&Land::settle_speed, {"settle_speed", "m/s", "> 0", "steady: base speed below this"});
    v(&Land::settle_rate, {"settle_rate", "rad/s", "> 0", "steady: body rate below this"});
    v(&Land::settle_hold, {"settle_hold", "s", ">= 0", "steady for this long ends the phase"});
    v(&Land::settle_timeout, {"settle_timeout", "s", ">= 0", "or this long after the load came in"});
    v(&Land::timeout, {"timeout", "s", "> 0", "no touchdown within this of the descent's start: an error"});
    v(&Land::target, {"target", "m", "finite", "(x, y) in W the CoG lands over (none: where its target is)"});
    v(&Land::approach_speed, {"approach_speed", "m/s", "> 0", "peak speed of the flight over the target"});
  }
  void check(const RobotModel&, const MissionSettings&, MissionState&) const override;
  std::unique_ptr<PhaseRun> start(PhaseContext&) const override;
};

}  // namespace spidar
