// THE list of the simulation's sensors and the readings they give. The Simulation builds
// those that are on from the config; after every physics step each samples, in this order,
// and Simulation::sensors() asks each for its part of the readings in this order (a sensor
// that is off gives its ideal reading: the truth, or nothing to add). The gyro comes after
// the motion capture, whose angular rate it replaces.
//
// Random streams (stream_seed tags): 0x2 motion capture, 0x3 encoders, 0x6 gyro noise,
// 0x7 gyro bias, 0x8 accelerometer noise, 0x9 accelerometer bias; the effects use 0x1, 0x4, 0x5, 0xA (effects.hpp). A new stream takes a new tag.
#pragma once

#include "spidar/sim/component.hpp"
#include "spidar/sim/sensors/encoders.hpp"
#include "spidar/sim/sensors/imu_accel.hpp"
#include "spidar/sim/sensors/imu_gyro.hpp"
#include "spidar/sim/sensors/motion_capture.hpp"

namespace spidar {

using Sensors = ComponentList<MotionCapture, Encoders, ImuGyro, ImuAccel>;

/// Every sensor's settings, each field a flat key of SimulationConfig ("sim.mocap_rate").
using SensorSettings = Sensors::Settings;

/// What the robot's sensors report: each sensor's reading struct, its fields() naming them
/// as Python does, with their units.
struct SensorReadings : MocapReading, EncoderReading, AccelReading {
  template <class V>
  static void fields(V&& v) {
    MocapReading::fields(v);
    EncoderReading::fields(v);
    AccelReading::fields(v);
  }
};

}  // namespace spidar
