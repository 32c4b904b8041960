// Smooth 0 -> 1 shapes over s in [0, 1] (clamped outside) that every planned motion uses:
// joint-target profiles, load ramps, CoG-target climbs and descents.
#pragma once

#include <algorithm>
#include <cmath>

namespace spidar {

/// Minimum jerk: zero rate and acceleration at both ends, peak rate 15/8 at s = 1/2.
inline double min_jerk_profile(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
}
/// Its derivative d/ds (zero outside (0, 1)).
inline double min_jerk_rate(double s) {
  if (s <= 0.0 || s >= 1.0) return 0.0;
  return 30.0 * s * s * (1.0 - s) * (1.0 - s);
}
/// Its second derivative d2/ds2 (zero outside (0, 1)).
inline double min_jerk_acceleration(double s) {
  if (s <= 0.0 || s >= 1.0) return 0.0;
  return 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s);
}
/// Cosine: zero rate at both ends, peak rate pi/2 at s = 1/2.
inline double cosine_profile(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return 0.5 * (1.0 - std::cos(M_PI * s));
}

}  // namespace spidar
