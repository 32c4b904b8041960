// Land (air -> ground): descend onto the feet and hand over to the terrestrial mode.
#pragma once

#include "spidar/mission/phase.hpp"

namespace spidar {

/// Transform to the standing pose if needed, descend onto the feet (the CoG target goes
/// `overshoot` below where the standing robot's CoG is, minimum-jerk with peak speed
/// descent_speed), detect the touchdown (every foot's sphere within contact_height of the
/// floor, from the sensors and the model), hand over to terrestrial mode with the feet's
/// allocated load ramped in over load_time, and end once the stance is steady (base speed below
/// settle_speed and body rate below settle_rate for settle_hold) or settle_timeout after the
/// touchdown. Throws SimulationError if no touchdown comes within `timeout`.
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
  }
  void check(const RobotModel&, const MissionSettings&, MissionState&) const override;
  std::unique_ptr<PhaseRun> start(PhaseContext&) const override;
};

}  // namespace spidar
