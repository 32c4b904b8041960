// Takeoff (ground -> air) straight from the standing pose (Sec. V-C).
#pragma once

#include "spidar/mission/phase.hpp"

namespace spidar {

/// The flight controller takes over holding the CoG and the heading, its gains ramp in over
/// gain_ramp, and the CoG target climbs by `climb` along a cosine profile over `time`
/// (velocity and acceleration fed forward).
struct Takeoff final : PhaseOf<Takeoff> {
  static constexpr PhaseKind kKind{"Takeoff", Mode::Terrestrial, Mode::Aerial};
  double climb = 0.5;      ///< m
  double time = 3.0;       ///< s
  double gain_ramp = 1.0;  ///< s
  template <class V>
  static void fields(V&& v) {
    v(&Takeoff::climb, {"climb", "m", ">= 0", "how far the CoG target rises"});
    v(&Takeoff::time, {"time", "s", "> 0", "duration of the climb"});
    v(&Takeoff::gain_ramp, {"gain_ramp", "s", "> 0", "the flight gains ramp from 0 to 1 over this"});
  }
  void check(const RobotModel&, const MissionSettings&, MissionState&) const override;
  std::unique_ptr<PhaseRun> start(PhaseContext&) const override;
};

}  // namespace spidar
