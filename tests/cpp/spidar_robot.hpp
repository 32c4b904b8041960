// The shipped SPIDAR robot for the C++ tests: its URDF's path and its model, loaded once per
// test binary (one definition, so that test files can share a translation unit).
#pragma once

#include <string>

#include "spidar/model/robot_model.hpp"

namespace spidar::testing {

inline const std::string kUrdf = std::string(SPIDAR_SOURCE_DIR) + "/urdf/spidar.urdf";

inline const RobotModel& spidar_model() {
  static const RobotModel model = RobotModel::from_urdf_file(kUrdf);
  return model;
}

}  // namespace spidar::testing
