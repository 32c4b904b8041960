// The paper's experiments (Sec. V) as missions for the C++ tests, with the parameters of the
// Python package's presets (python/spidar/presets/*.toml) as defaults.
#pragma once

#include <memory>

#include "spidar/loop/closed_loop.hpp"
#include "spidar/mission/hover.hpp"
#include "spidar/mission/leg_lift.hpp"
#include "spidar/mission/stand.hpp"
#include "spidar/mission/takeoff.hpp"
#include "spidar/mission/transform.hpp"
#include "spidar/mission/walk.hpp"

namespace spidar::test {

template <class P>
std::shared_ptr<P> phase(const char* label = "") {
  auto p = std::make_shared<P>();
  p->label = label;
  return p;
}

inline std::shared_ptr<Stand> stand(double duration) {
  auto p = phase<Stand>();
  p->duration = duration;
  return p;
}

inline std::shared_ptr<Hover> hover(double duration, const char* label = "") {
  auto p = phase<Hover>(label);
  p->duration = duration;
  return p;
}

/// Hover until the run's limit.
inline Mission hover_mission() { return {hover(kForever)}; }

/// Extended -> standing -> extended while hovering (Sec. V-A).
inline Mission aerial_transformation_mission(double start = 2.0, double time = 8.0, double hold = 4.0) {
  auto to = [&](const char* pose) {
    auto p = phase<Transform>();
    p->pose = pose;
    p->time = time;
    return p;
  };
  return {hover(start), to("standing"), hover(hold, "hold"), to("extended"), hover(kForever)};
}

/// Standing, leg `leg` up at `start` (its load ramped out before), held `hold`, touchdown (Sec. V-B).
inline Mission leg_lift_mission(double start = 3.0, double hold = 30.0, double load_transfer_time = 1.0,
                                double pitch = -0.4887, int leg = 0, double settle = 2.0) {
  auto lift = phase<LegLift>();
  lift->leg = leg;
  lift->pitch = pitch;
  lift->hold = hold;
  lift->load_transfer_time = load_transfer_time;
  return {stand(start - load_transfer_time), lift, stand(settle)};
}

inline std::shared_ptr<Walk> walk(int cycles, double stride) {
  auto p = phase<Walk>();
  p->cycles = cycles;
  p->stride = stride;
  return p;
}

/// Walk, then take off straight from the standing pose and hover (Sec. V-C).
inline Mission seamless_mission(int cycles = 5, double stride = 0.2, double hover_time = 10.0, double settle = 2.0) {
  auto takeoff = phase<Takeoff>();
  return {stand(settle), walk(cycles, stride), takeoff, hover(hover_time)};
}

}  // namespace spidar::test
