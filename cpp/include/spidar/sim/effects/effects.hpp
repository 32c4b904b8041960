// THE list of the simulation's hardware effects: what the real robot adds to the ideal one.
// The Simulation builds those that are on from the config, in this order, and runs each
// hook (component.hpp) over them in this order. Each is off by default.
//
// Order on the thrust of every rotor, each physics step:
//   BatterySag       limit: the largest thrust from the pack voltage
//   [Simulation]     the command clamped to [0, largest]
//   RotorDynamics    response: motor model or first-order lag
//   RotorNoise       response: Gaussian noise
//   [Simulation]     clamped to [0, largest]
//   ThrustSpread     scale: 1 + e_i
//   InletBlockage    scale: the rod over the duct inlet, by the module's tilt to its link
//   GroundEffect     scale: Cheeseman-Bennett ratio at the rotor's height
//   [Simulation]     the applied thrust; per rotor with thrust > 0:
//   GimbalOffset     push: the thrust turned by each module's gimbal zero offsets,
//   Downwash         push: the jet on the other links,
//   [Simulation]     then the thrust force along +z of thrust{i}
// The rest act elsewhere: DynamixelServos replaces the ideal servo law, JointCommandPath
// delays the leg-joint targets, MassPropertyError and CompliantContact change what the
// multibody is built from, BodyDrag pushes the base after the rotors.
//
// Random streams (stream_seed tags): 0x1 rotor noise, 0x4 model error, 0x5 thrust spread,
// 0xA gimbal offsets;
// the sensors use 0x2, 0x3, 0x6 to 0x9 (sensors.hpp). A new stream takes a new tag.
#pragma once

#include "spidar/sim/component.hpp"
#include "spidar/sim/effects/battery_sag.hpp"
#include "spidar/sim/effects/body_drag.hpp"
#include "spidar/sim/effects/compliant_contact.hpp"
#include "spidar/sim/effects/downwash.hpp"
#include "spidar/sim/effects/dynamixel_servo.hpp"
#include "spidar/sim/effects/gimbal_offset.hpp"
#include "spidar/sim/effects/ground_effect.hpp"
#include "spidar/sim/effects/inlet_blockage.hpp"
#include "spidar/sim/effects/joint_command_path.hpp"
#include "spidar/sim/effects/model_error.hpp"
#include "spidar/sim/effects/rotor_dynamics.hpp"
#include "spidar/sim/effects/rotor_noise.hpp"
#include "spidar/sim/effects/thrust_spread.hpp"

namespace spidar {

using Effects = ComponentList<DynamixelServos, JointCommandPath, MassPropertyError, CompliantContact, BatterySag,
                              RotorDynamics, RotorNoise, ThrustSpread, InletBlockage, GroundEffect, GimbalOffset, Downwash,
                              BodyDrag>;

/// Every effect's settings, each field a flat key of SimulationConfig ("sim.rotor_lag").
using EffectSettings = Effects::Settings;

}  // namespace spidar
