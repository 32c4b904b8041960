// Wrench allocation cost per control tick: ProxQP (the default) against NLopt SLSQP on
// the same problems in the same run, cold and warm, refinement included.
//
//   bench_allocation [--repeats N] [--nlopt-repeats N] [--case NAME] [--warm-only]
//
// Problems (urdf/spidar.urdf): flying in the extended pose (hover wrench plus a varying
// feedback wrench, w2 = 0), standing on four feet (gravity only, w1 = w2 = 1) and
// standing with leg 1 lifted (q_1_pitch = -28 deg, tau_bar = 1.5 Nm: torque bounds
// active). "warm" is a closed loop: each tick perturbs the desired wrench and the joint
// angles a little and feeds the previous commands back as the gimbal angles (servos
// that track); "cold" resets the allocator before every call. The model update of the
// caller is outside the timing; the allocator's own refinement updates are inside.
// Also counted: heap allocations inside allocate() after the first call.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>
#include <time.h>
#include <string>
#include <vector>

#include "spidar/allocation/allocator.hpp"

// Global allocation counter (this executable only).
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace {

using namespace spidar;

struct Case {
  std::string name;
  RobotState state;
  std::vector<bool> stance;  // empty: aerial
  AllocationConfig config;
  double wrench_noise;       // [N], [N m] per tick in the warm loop
};

RobotState standing_state(const RobotModel& model, double lift_pitch) {
  RobotState s = model.neutral_state();
  s.q = standing_joint_angles(model);
  ModelData d(model);
  update(model, s, d);
  s.p_WB.z() = -d.contact_position_W.row(2).minCoeff();
  if (lift_pitch != 0.0) s.q[1] = lift_pitch;
  return s;
}

double thread_cpu_us() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e6 * t.tv_sec + 1e-3 * t.tv_nsec;
}

struct Stats {
  double median = 0, p99 = 0, cpu_median = 0, mean_qps = 0, mean_iters = 0, mean_polish = 0, mean_refine = 0;
  int optimal = 0, n = 0;
  long allocations = 0;
  std::vector<double> objective;
};

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

// One run of `repeats` allocations; the same random sequence for every solver.
Stats run(const RobotModel& model, const Case& c, AllocationSolver solver, bool warm, int repeats,
          ActiveSetReuse reuse = ActiveSetReuse::Always) {
  AllocationConfig cfg = c.config;
  cfg.solver = solver;
  cfg.active_set_reuse = reuse;
  Allocator alloc(model, cfg);
  if (!c.stance.empty()) alloc.set_terrestrial(c.stance);
  ModelData data(model);
  RobotState state = c.state;
  update(model, state, data);
  const Vector6d w0 = gravity_compensation_wrench(model, data);  // hover / stand
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);

  // First call (sizes every workspace), then settle the gimbal angles.
  for (int k = 0; k < 3; ++k) {
    const AllocationResult& r = alloc.allocate(state, data, w0);
    state.phi = r.phi;
    state.theta = r.theta;
    update(model, state, data);
  }

  Stats st;
  std::vector<double> times, cpu;
  times.reserve(repeats);
  cpu.reserve(repeats);
  st.objective.reserve(repeats);
  const RobotState base = state;
  for (int k = 0; k < repeats; ++k) {
    // Slowly varying request: wrench noise and a small joint motion.
    Vector6d w = w0;
    for (int i = 0; i < 6; ++i) w[i] += c.wrench_noise * noise(rng);
    for (int j = 0; j < state.q.size(); ++j) state.q[j] = base.q[j] + 0.002 * noise(rng);
    update(model, state, data);
    if (!warm) alloc.reset();
    const long a0 = g_allocations.load();
    const double c0 = thread_cpu_us();
    const auto t0 = std::chrono::steady_clock::now();
    const AllocationResult& r = alloc.allocate(state, data, w);
    const auto t1 = std::chrono::steady_clock::now();
    cpu.push_back(thread_cpu_us() - c0);
    if (warm) st.allocations += g_allocations.load() - a0;
    times.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    st.objective.push_back(r.objective);
    st.mean_qps += r.qp_solves;
    st.mean_polish += r.polish_solves;
    st.mean_refine += r.refinement_iterations;
    st.mean_iters += r.solver_iterations;
    st.optimal += r.status == AllocationStatus::Optimal;
    if (warm) {
      state.phi = r.phi;
      state.theta = r.theta;
    }
  }
  st.n = repeats;
  st.median = percentile(times, 0.5);
  st.p99 = percentile(times, 0.99);
  st.cpu_median = percentile(cpu, 0.5);
  st.mean_qps /= repeats;
  st.mean_iters /= repeats;
  st.mean_polish /= repeats;
  st.mean_refine /= repeats;
  return st;
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 2000, nlopt_repeats = 200;
  std::string only;
  bool warm_only = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--nlopt-repeats") && i + 1 < argc) nlopt_repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--case") && i + 1 < argc) only = argv[++i];
    else if (!std::strcmp(argv[i], "--warm-only")) warm_only = true;
  }
  nlopt_repeats = std::max(1, std::min(nlopt_repeats, repeats));
  const RobotModel model = RobotModel::from_urdf_file(std::string(SPIDAR_SOURCE_DIR) + "/urdf/spidar.urdf");

  std::vector<Case> cases;
  {
    Case c{"flying", model.neutral_state(), {}, {}, 2.0};
    c.config.w2 = 0.0;
    cases.push_back(c);
  }
  {
    Case c{"standing", standing_state(model, 0.0), {true, true, true, true}, {}, 0.5};
    cases.push_back(c);
  }
  {
    Case c{"one-leg-lifted", standing_state(model, -28.0 * M_PI / 180.0), {false, true, true, true}, {}, 0.5};
    c.config.max_joint_torque = 1.5;
    cases.push_back(c);
  }

  std::printf("wrench allocation per call [us], refinement included (%d ProxQP / %d SLSQP calls)\n",
              repeats, nlopt_repeats);
  std::printf("%-15s %-6s %-8s %9s %9s %9s %6s %6s %8s %6s %12s\n", "problem", "start", "solver", "median",
              "p99", "cpu-med", "QPs", "iters", "optimal", "allocs", "objective gap");
  std::printf("  QPs, iters: mean ProxQP/SLSQP solves and solver iterations per call. ProxQP row: default\n"
              "  (active_set_reuse = Always); ProxQP-0: ProxQP for every QP. allocs: heap allocations\n"
              "  inside allocate() over all warm calls. objective gap: max relative |J_ProxQP - J_SLSQP|.\n");
  for (const Case& c : cases) {
    if (!only.empty() && c.name != only) continue;
    for (bool warm : {false, true}) {
      if (warm_only && !warm) continue;
      const Stats px = run(model, c, AllocationSolver::ProxQP, warm, repeats);
      const Stats pure = run(model, c, AllocationSolver::ProxQP, warm, repeats, ActiveSetReuse::Never);
      const Stats sl = run(model, c, AllocationSolver::NloptSlsqp, warm, nlopt_repeats);
      // Objective gap on the common calls (the same random sequence).
      double gap = 0.0, gap0 = 0.0;
      for (int k = 0; k < nlopt_repeats && k < repeats; ++k)
        gap0 = std::max(gap0, std::abs(pure.objective[k] - sl.objective[k]) / std::max(1.0, std::abs(sl.objective[k])));
      for (int k = 0; k < nlopt_repeats && k < repeats; ++k)
        gap = std::max(gap, std::abs(px.objective[k] - sl.objective[k]) / std::max(1.0, std::abs(sl.objective[k])));
      const char* start = warm ? "warm" : "cold";
      std::printf("%-15s %-6s %-8s %9.1f %9.1f %9.1f %6.2f %6.1f %5d/%-4d %6ld\n", c.name.c_str(), start,
                  "ProxQP", px.median, px.p99, px.cpu_median, px.mean_qps, px.mean_iters, px.optimal, px.n,
                  warm ? px.allocations : -1L);
      std::printf("%-15s %-6s %-8s refinement re-solves %.2f per call; QPs settled by the active-set re-solve %.2f\n",
                  "", "", "", px.mean_refine, px.mean_polish);
      std::printf("%-15s %-6s %-8s %9.1f %9.1f %9.1f %6.2f %6.1f %5d/%-4d %6ld   (ProxQP every QP: reuse Never)\n",
                  c.name.c_str(), start, "ProxQP-0", pure.median, pure.p99, pure.cpu_median, pure.mean_qps,
                  pure.mean_iters, pure.optimal, pure.n, warm ? pure.allocations : -1L);
      std::printf("%-15s %-6s %-8s %9.1f %9.1f %9.1f %6.2f %6.1f %5d/%-4d %6s %12.2e\n", c.name.c_str(), start,
                  "SLSQP", sl.median, sl.p99, sl.cpu_median, sl.mean_qps, sl.mean_iters, sl.optimal, sl.n, "-", gap);
      std::printf("%-15s %-6s %-8s %9.1fx %8.1fx   (SLSQP / ProxQP; SLSQP / ProxQP-0: %.1fx, gap %.1e)\n",
                  c.name.c_str(), start, "ratio", sl.median / px.median, sl.p99 / px.p99, sl.median / pure.median, gap0);
    }
  }
  std::printf("budget: 50 us median per warm allocation\n");
  return 0;
}
