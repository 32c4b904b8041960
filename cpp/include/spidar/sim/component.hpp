// The components of a Simulation: hardware effects (effects/) and sensors (sensors/), small
// objects that the Simulation runs in the one order written in effects/effects.hpp and
// sensors/sensors.hpp. Each is testable alone against its own equations with a fake SimView.
//
// Contract
// - A component type C declares `using Settings = ...` (a settings struct with fields(), its
//   fields flat keys of SimulationConfig) and `static std::unique_ptr<C> make(const
//   SimulationConfig&, const RobotModel&)`, which returns nothing when the component is off:
//   an effect that is off is not in the list and costs nothing per step. A sensor also has
//   `static void read_ideal(const SimView&, SensorReadings&)`: its part of the readings when
//   it is off (the truth, or nothing).
// - Hooks: C overrides the ones it uses (ComponentList calls only those; the rest cost
//   nothing). In the order the Simulation calls them:
//     construction  configure   mass properties, servo gains, contact, before the multibody
//                   attach      once its bodies are laid out (body_of_link, link_in_body;
//                               no poses before the first reset)
//     set_seed      restart     the component's per-step noise streams (also at construction)
//     reset         reset       the state the robot is put in
//     each step, from the state at its start, before Bullet's step:
//                   command     the leg-joint targets that reach the servos
//                   servo_torque  a servo law replacing the ideal PD (at most one; it also
//                               says what each servo's encoder reads, servo_encoder)
//                   prepare     anything computed from the pose at the step's start
//                   limit_thrust -> [command clamped to [0, max]] -> rotor_response
//                   -> [clamped to [0, max]] -> scale_thrust -> per rotor: rotor_push, then
//                   the thrust force                       (the thrust pipeline)
//                   body_wrench forces on the bodies (before the external wrenches)
//     after the step:   sample  sensing, from the state at the step's end
//     Simulation::sensors():  read   the component's part of the readings
//   Sensors take part in configure, attach, restart, reset and sample; the hooks that act
//   on the robot are run for the effects only.
// - Randomness: each component owns its streams. A per-step stream is seeded by restart(seed)
//   from stream_seed(seed, tag), one tag per stream (effects.hpp and sensors.hpp list them);
//   a value drawn once per construction (a spread, a bias, a model error) comes from the
//   config's seed alone. A run is reproducible bit for bit from the seed.
// - Frames and units as in simulation.hpp: W world, L link frames, F_i thrust frames; the
//   multibody's bodies I (a movable link with its merged fixed children, principal axes at
//   the body's COM; body 0 is the base). Servo index s: the N_J leg joints in URDF order,
//   then the N_r gimbal rolls, then the N_r gimbal pitches.
// - No Bullet type appears here: the Simulation implements SimView.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "spidar/model/robot_model.hpp"
#include "spidar/sim/physics_settings.hpp"

namespace spidar {

struct SimulationConfig;
struct SensorReadings;

/// Seed of one noise stream from the user's seed: splitmix64(seed ^ tag).
inline std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t tag) {
  std::uint64_t x = seed ^ tag;
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// A stream of standard normal numbers.
struct NormalStream {
  std::mt19937_64 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
  /// Restarts the stream: the generator from stream_seed(seed, tag), the distribution's cache emptied.
  void restart(std::uint64_t seed, std::uint64_t tag) {
    rng.seed(stream_seed(seed, tag));
    normal.reset();
  }
  double operator()() { return normal(rng); }
};

/// Servo index s (see the contract) -> the joint of the description it drives.
inline int servo_joint(const RobotDescription& d, int servo) {
  const int nj = static_cast<int>(d.leg_joints.size()), nr = static_cast<int>(d.rotors.size());
  if (servo < nj) return d.leg_joints[servo];
  if (servo < nj + nr) return d.rotors[servo - nj].roll_joint;
  return d.rotors[servo - nj - nr].pitch_joint;
}

/// The base as SimulationState reports it: its origin's pose and velocity, and the time.
struct BaseSample {
  double time = 0.0;                                          ///< s
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();
  Eigen::Quaterniond R_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_WB = Eigen::Vector3d::Zero();             ///< W
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();              ///< B axes
};

/// What a component may see of the simulation and the forces it may add. Poses and rates are
/// the state at the start of a step in the hooks before it, at its end in `sample`.
class SimView {
 public:
  virtual ~SimView() = default;
  virtual const RobotModel& model() const = 0;
  virtual double dt() const = 0;
  virtual long long steps() const = 0;  ///< physics steps done since the reset (time = steps dt)

  // The true state.
  virtual BaseSample base() const = 0;
  virtual Eigen::Vector3d base_com_velocity() const = 0;  ///< of the base body's COM, W
  virtual double joint_angle(int servo) const = 0;        ///< rad
  virtual double joint_rate(int servo) const = 0;         ///< rad/s
  /// What servo `servo`'s own encoder reads: the joint, or the servo law's horn.
  virtual void servo_encoder(int servo, double& angle, double& rate) const = 0;
  virtual Eigen::Isometry3d rotor_pose(int rotor) const = 0;  ///< X_WF of rotor i
  /// Height of the ground's top surface under (x, y) of W (the terrain map's; 0 on the plane,
  /// -inf where nothing lies under the point).
  virtual double ground_height(double /*x*/, double /*y*/) const { return 0.0; }

  // The multibody's bodies.
  virtual int body_of_link(int link) const = 0;
  virtual Eigen::Isometry3d link_in_body(int link) const = 0;  ///< X_IL of a link in its body
  virtual Eigen::Isometry3d body_pose(int body) const = 0;     ///< X_WI
  virtual Eigen::Vector3d point_in_body(int body, const Eigen::Vector3d& p_W) const = 0;
  virtual Eigen::Vector3d direction_in_body(int body, const Eigen::Vector3d& d_W) const = 0;

  // Forces of this step (in the hooks before it).
  virtual void add_base_force(const Eigen::Vector3d& f_W) = 0;  ///< at the base body's COM
  /// magnitude x (R_WI d_I) at the point X_WI p_I, both fixed in body `body`.
  virtual void add_body_force(int body, const Eigen::Vector3d& d_I, double magnitude,
                              const Eigen::Vector3d& p_I) = 0;
};

/// What the multibody is built from; `configure` hooks may change it.
struct BuildOptions {
  std::vector<Inertial> inertials;  ///< per link of the description, in its frame (the URDF's)
  /// The linear gains the stability caps act on, per servo class.
  ServoGains joint_gains, gimbal_roll_gains, gimbal_pitch_gains;
  double contact_stiffness = 0.0;   ///< N/m of every collider; 0: rigid contact
  double contact_damping = 0.0;     ///< N s/m
};

/// The state a reset puts the robot in.
struct ResetState {
  const RobotState& state;
  const Eigen::VectorXd& thrust;  ///< N_r, the rotors' thrust (clamped to [0, max_thrust]; zero: stopped)
};

/// The leg-joint targets of a step: the last ones given, and those that reach the servos
/// (the given ones unless a command hook says otherwise). N_J, rad.
struct JointCommands {
  const Eigen::VectorXd& given;
  Eigen::VectorXd& target;
};

/// One servo in a physics step, for a servo law.
struct ServoInput {
  int servo = 0;             ///< servo index
  double target = 0.0;       ///< rad (inside the URDF range)
  double q = 0.0, q_dot = 0.0;
  double feedforward = 0.0;  ///< N m
  double kp = 0.0, kd = 0.0;                  ///< the gains after the stability caps
  double kp_nominal = 0.0, kd_nominal = 0.0;  ///< the gains the caps were computed from
  double dt = 0.0;           ///< s
};

/// The thrust of every rotor being built in one physics step (N_r each, N).
struct RotorThrust {
  Eigen::VectorXd max_thrust;  ///< the largest each module can give now
  Eigen::VectorXd thrust;      ///< the thrust so far
};

class Component {
 public:
  virtual ~Component() = default;
  virtual const char* name() const = 0;

  virtual void configure(BuildOptions&) {}
  virtual void attach(const SimView&) {}
  virtual void restart(std::uint64_t /*seed*/) {}
  virtual void reset(const ResetState&, const SimView&) {}

  virtual void command(JointCommands&, const SimView&) {}
  /// The torque on the joint, N m; moves `setpoint` (the servo's goal now) toward the target.
  virtual double servo_torque(const ServoInput&, double& /*setpoint*/) { return 0.0; }
  virtual void servo_encoder(int /*servo*/, double /*q_dot*/, double& /*angle*/, double& /*rate*/) const {}
  virtual void prepare(const SimView&) {}
  virtual void limit_thrust(RotorThrust&, const SimView&) {}
  virtual void rotor_response(RotorThrust&, const SimView&) {}
  virtual void scale_thrust(RotorThrust&, const SimView&) {}
  /// Forces that rotor `rotor`'s thrust (> 0, N) causes besides itself.
  virtual void rotor_push(int /*rotor*/, double /*thrust*/, SimView&) {}
  virtual void body_wrench(SimView&) {}

  virtual void sample(const SimView&) {}
  virtual void read(SensorReadings&) const {}
};

/// A component with one per-step noise stream, tag Tag, restarted from the seed.
template <std::uint64_t Tag>
class NoisyComponent : public Component {
 public:
  static constexpr std::uint64_t kStream = Tag;
  void restart(std::uint64_t seed) override { noise_.restart(seed, Tag); }

 protected:
  NormalStream noise_;
};

/// The components that are on, in list order, and who uses which hook.
struct ComponentSet {
  std::vector<std::unique_ptr<Component>> owned;
  std::vector<Component*> slot;  ///< per list entry, null when off
  std::vector<Component*> configure, attach, restart, reset, command, prepare, limit_thrust, rotor_response,
      scale_thrust, rotor_push, body_wrench, sample;
  Component* servo_law = nullptr;

  template <class C>
  const C* find() const {
    for (const auto& c : owned)
      if (auto* p = dynamic_cast<const C*>(c.get())) return p;
    return nullptr;
  }
};

namespace detail {
// True when C or a base between it and Component overrides the hook (&C::hook then names a
// member of that class, not of Component).
template <class C, class R, class B, class... A>
constexpr bool declares(R (B::*)(A...)) {
  return !std::is_same_v<B, Component>;
}
template <class C, class R, class B, class... A>
constexpr bool declares(R (B::*)(A...) const) {
  return !std::is_same_v<B, Component>;
}
template <class S, class = void>
struct has_step_relations : std::false_type {};
template <class S>
struct has_step_relations<S, std::void_t<decltype(std::declval<const S&>().check_relations(
                                 std::string(), std::declval<const PhysicsSettings&>()))>> : std::true_type {};
}  // namespace detail

/// An ordered list of component types: their settings aggregate and the built set.
template <class... C>
struct ComponentList {
  /// Every component's settings, each field a flat key.
  struct Settings : C::Settings... {
    template <class V>
    static void fields(V&& v) {
      (C::Settings::fields(v), ...);
    }
    /// Each settings struct's relations: among its own fields, check_relations(prefix), or
    /// against the physics (the step), check_relations(prefix, physics).
    void check_relations(const std::string& prefix, const PhysicsSettings& physics) const {
      (relations_of<typename C::Settings>(prefix, physics), ...);
    }

   private:
    template <class S>
    void relations_of(const std::string& prefix, const PhysicsSettings& physics) const {
      const S& s = *this;
      if constexpr (detail::has_relations<S>::value) s.check_relations(prefix);
      if constexpr (detail::has_step_relations<S>::value) s.check_relations(prefix, physics);
    }
  };

  static constexpr std::size_t size = sizeof...(C);

  /// The components that are on, in the list's order.
  static ComponentSet build(const SimulationConfig& cfg, const RobotModel& model) {
    ComponentSet set;
    (add<C>(set, C::make(cfg, model)), ...);
    return set;
  }

  /// Each sensor's part of the readings: its own, or the ideal one (C::read_ideal) when it is off.
  template <class Readings>
  static void read(const ComponentSet& set, const SimView& view, Readings& out) {
    read_each(set, view, out, std::index_sequence_for<C...>());
  }

 private:
  template <class T>
  static void add(ComponentSet& set, std::unique_ptr<T> made) {
    Component* p = made.get();
    set.slot.push_back(p);
    if (!p) return;
    auto use = [p](bool uses, std::vector<Component*>& list) {
      if (uses) list.push_back(p);
    };
    using detail::declares;
    use(declares<T>(&T::configure), set.configure);
    use(declares<T>(&T::attach), set.attach);
    use(declares<T>(&T::restart), set.restart);
    use(declares<T>(&T::reset), set.reset);
    use(declares<T>(&T::command), set.command);
    use(declares<T>(&T::prepare), set.prepare);
    use(declares<T>(&T::limit_thrust), set.limit_thrust);
    use(declares<T>(&T::rotor_response), set.rotor_response);
    use(declares<T>(&T::scale_thrust), set.scale_thrust);
    use(declares<T>(&T::rotor_push), set.rotor_push);
    use(declares<T>(&T::body_wrench), set.body_wrench);
    use(declares<T>(&T::sample), set.sample);
    if (declares<T>(&T::servo_torque)) {
      if (set.servo_law) throw ModelError(std::string("two servo laws: ") + set.servo_law->name() + " and " + p->name());
      set.servo_law = p;
    }
    set.owned.push_back(std::move(made));
  }
  template <class Readings, std::size_t... I>
  static void read_each(const ComponentSet& set, const SimView& view, Readings& out, std::index_sequence<I...>) {
    ((set.slot[I] ? set.slot[I]->read(out) : C::read_ideal(view, out)), ...);
  }
};

}  // namespace spidar
