// Cost of the closed loop against bare Bullet stepping of the same robot, same length and
// step, in one process. Prints the ratio (goal: <= 1.15 at 100 Hz control).
//   bench_closed_loop [duration_s=26] [control_rate_hz=100] [repeats=3]
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "spidar/loop/closed_loop.hpp"
#include "spidar/mission/hover.hpp"
#include "spidar/mission/transform.hpp"

using namespace spidar;
using Clock = std::chrono::steady_clock;

// The paper's aerial transformation (Sec. V-A): extended -> standing -> extended while hovering.
Mission aerial_transformation() {
  Mission m;
  auto hover = [&](double duration, const char* label) {
    auto p = std::make_shared<Hover>();
    p->duration = duration;
    p->label = label;
    m.push_back(p);
  };
  auto transform = [&](const char* pose) {
    auto p = std::make_shared<Transform>();
    p->pose = pose;
    m.push_back(p);
  };
  hover(2.0, "");
  transform("standing");
  hover(4.0, "hold");
  transform("extended");
  hover(kForever, "");
  return m;
}

int main(int argc, char** argv) {
  const double duration = argc > 1 ? std::atof(argv[1]) : 26.0;
  const double rate = argc > 2 ? std::atof(argv[2]) : 100.0;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 3;
  const bool stops = argc > 4 ? std::atoi(argv[4]) != 0 : true;  // the URDF's joint ranges as Bullet stops
  const RobotModel model = RobotModel::from_urdf_file(std::string(SPIDAR_SOURCE_DIR) + "/urdf/spidar.urdf");

  Scenario sc;
  sc.duration = duration;
  sc.control_rate = rate;
  sc.allocation.w2 = 0.0;
  sc.sim.joint_stops = stops;

  double best_loop = 1e30, best_alloc = 0.0, best_bare = 1e30;
  for (int r = 0; r < repeats; ++r) {
    const ClosedLoopLog log = run_scenario(model, sc, aerial_transformation());
    if (log.wall_time < best_loop) best_loop = log.wall_time, best_alloc = log.allocation_time;

    // Bare physics: the same robot replaying the loop's recorded commands, tick by tick,
    // so it flies the same trajectory (the simulation is deterministic) without the controller.
    Simulation sim(model, sc.sim);
    RobotState s = model.neutral_state();
    ModelData d(model);
    update(model, s, d);
    s.p_WB.z() = sc.hover_height - d.p_WC.z();
    sim.reset(s, Eigen::VectorXd::Constant(model.num_rotors(), model.total_mass() * kGravity / model.num_rotors()));
    const int steps_per_tick = static_cast<int>(std::lround(1.0 / (rate * sc.sim.dt)));
    const int ticks = static_cast<int>(log.time.size());
    const Eigen::MatrixXd thrust = log.thrust_command.transpose(), phi = log.phi_target.transpose(),
                          theta = log.theta_target.transpose(), q = log.q_target.transpose();
    Eigen::Vector3d last_start = Eigen::Vector3d::Zero();
    const auto t0 = Clock::now();
    for (int k = 0; k < ticks; ++k) {
      if (k == ticks - 1) last_start = sim.state().p_WB;
      sim.set_thrusts(thrust.col(k));
      sim.set_gimbal_targets(phi.col(k), theta.col(k));
      sim.set_joint_targets(q.col(k));
      sim.step(steps_per_tick);
    }
    best_bare = std::min(best_bare, std::chrono::duration<double>(Clock::now() - t0).count());
    const double drift = (last_start - log.base_position.row(ticks - 1).transpose()).norm();
    if (r == 0) std::printf("  replay's base position at the last tick differs from the loop's by %.1e m\n", drift);
  }
  const double steps = duration / sc.sim.dt;
  std::printf("aerial_transformation, %.0f s simulated, dt %.4f s, control %.0f Hz (best of %d)\n", duration,
              sc.sim.dt, rate, repeats);
  std::printf("  bare physics  %8.3f s  %6.1f us/step  real-time x%.1f\n", best_bare, 1e6 * best_bare / steps,
              duration / best_bare);
  std::printf("  closed loop   %8.3f s  %6.1f us/step  real-time x%.1f  (allocation %.3f s, %.1f us/tick)\n",
              best_loop, 1e6 * best_loop / steps, duration / best_loop, best_alloc,
              1e6 * best_alloc / (duration * rate));
  std::printf("  ratio closed loop / bare physics: %.3f (goal <= 1.15)\n", best_loop / best_bare);
  return 0;
}
