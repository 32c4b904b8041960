// The thread pool, one task environment and the batch of them: every index runs once, errors
// come back to the caller; an env's episodes follow its seed; env i of a batch gives exactly
// what a TaskEnv alone gives with the same seed, across autoresets of each mode, on any
// number of threads; bad input is refused before anything moves. Episodes of a few steps.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

#include "spidar/loop/batch.hpp"
#include "spidar_robot.hpp"

namespace spidar {
namespace {

using testing::kUrdf;

TEST(ThreadPool, RunsEveryIndexOnceAndReportsTheFirstError) {
  for (int threads : {1, 2, 3}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.size(), threads);
    for (int count : {0, 1, 5, 64}) {
      std::vector<std::atomic<int>> hits(count);
      pool.run(count, [&](int i) { hits[i].fetch_add(1); });
      for (int i = 0; i < count; ++i) EXPECT_EQ(hits[i].load(), 1) << threads << " threads, index " << i;
    }
    std::atomic<int> ran{0};
    EXPECT_THROW(pool.run(8,
                          [&](int i) {
                            ran.fetch_add(1);
                            if (i == 3) throw std::runtime_error("index 3");
                          }),
                 std::runtime_error);
    EXPECT_EQ(ran.load(), 8);  // the others still ran
    // A job may not run the pool it runs on.
    EXPECT_THROW(pool.run(2, [&](int) { pool.run(1, [](int) {}); }), std::logic_error);
    std::atomic<int> after{0};
    pool.run(4, [&](int) { after.fetch_add(1); });  // usable after the errors
    EXPECT_EQ(after.load(), 4);
  }
}

// Runs back to back (workers still spinning) and after pauses longer than the spin (workers
// asleep, woken by the condition variable); no spin at all: always asleep.
TEST(ThreadPool, WakesItsWorkersWhetherTheySpinOrSleep) {
  using std::chrono::microseconds;
  for (microseconds spin : {microseconds(0), microseconds(50), ThreadPool::kDefaultSpin}) {
    ThreadPool pool(3, spin);
    std::atomic<int> total{0};
    for (int round = 0; round < 60; ++round) {
      if (round % 10 == 9) std::this_thread::sleep_for(std::chrono::milliseconds(2));
      std::vector<std::atomic<int>> hits(7);
      pool.run(7, [&](int i) {
        hits[i].fetch_add(1);
        total.fetch_add(1);
      });
      for (int i = 0; i < 7; ++i) ASSERT_EQ(hits[i].load(), 1) << "spin " << spin.count() << " us, round " << round;
    }
    EXPECT_EQ(total.load(), 60 * 7);
  }
  EXPECT_THROW(ThreadPool(2, microseconds(-1)), std::invalid_argument);
}

// Each thread runs its own share first (index i on thread i mod size()), run after run: the
// jobs last long enough for every thread to be there before the caller is done with its own.
TEST(ThreadPool, AnIndexStaysOnItsThread) {
  ThreadPool pool(2);
  const std::thread::id caller = std::this_thread::get_id();
  for (int round = 0; round < 3; ++round) {
    std::vector<std::thread::id> ran(4);
    pool.run(4, [&](int i) {
      ran[i] = std::this_thread::get_id();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    });
    EXPECT_EQ(ran[0], caller);
    EXPECT_EQ(ran[2], caller);
    EXPECT_NE(ran[1], caller);
    EXPECT_EQ(ran[3], ran[1]);
  }
}

class TaskEnvTest : public ::testing::Test {
 protected:
  RobotModel model = RobotModel::from_urdf_file(kUrdf);
  Scenario scenario() const {
    Scenario sc;
    sc.allocation.w2 = 0.0;
    return sc;
  }
  static EnvSettings short_episodes(double episode_time = 0.05) {
    EnvSettings s;
    s.episode_time = episode_time;  // 5 steps of 10 ms
    s.randomize.push = 20.0;
    s.randomize.sensor_noise = true;
    return s;
  }
  // A varying action per step and env (wrench residuals within [-1, 1]).
  static Eigen::VectorXd action(int step, int env) {
    Eigen::VectorXd a(6);
    for (int k = 0; k < 6; ++k) a[k] = 0.5 * std::sin(0.7 * step + 1.3 * env + k);
    return a;
  }
  struct Episode {
    std::vector<Eigen::VectorXd> obs;
    std::vector<double> reward;
    std::vector<bool> ended;
  };
  // `steps` steps of one env alone, reset at the start and after every ended episode (the
  // resets' observations in the list too).
  Episode alone(const EnvSettings& s, std::uint64_t seed, int steps, int env_index) {
    TaskEnv env(model, scenario(), s);
    env.seed(seed);
    Episode e;
    Eigen::VectorXd obs(env.observation_size());
    EnvStep out;
    env.reset(obs, out);
    e.obs.push_back(obs);
    for (int k = 0; k < steps; ++k) {
      env.step(action(k, env_index), obs, out);
      e.obs.push_back(obs);
      e.reward.push_back(out.reward);
      e.ended.push_back(out.terminated || out.truncated);
      if (out.terminated || out.truncated) {
        env.reset(obs, out);
        e.obs.push_back(obs);
      }
    }
    return e;
  }
};

TEST_F(TaskEnvTest, EpisodesFollowTheSeed) {
  const EnvSettings s = short_episodes();
  const Episode a = alone(s, 7, 12, 0), b = alone(s, 7, 12, 0), c = alone(s, 8, 12, 0);
  ASSERT_EQ(a.obs.size(), b.obs.size());
  for (size_t k = 0; k < a.obs.size(); ++k) EXPECT_EQ(a.obs[k], b.obs[k]) << k;
  EXPECT_EQ(a.reward, b.reward);
  EXPECT_NE(a.obs[1], c.obs[1]);  // other noise, another target
  // 5 steps per episode: the 5th and 10th steps end one.
  EXPECT_TRUE(a.ended[4] && a.ended[9]);
  EXPECT_FALSE(a.ended[0] || a.ended[5]);
  // The next episode of the same env is another draw.
  EXPECT_NE(a.obs[0], a.obs[6]);
}

// randomize.terrain draws the ground last: the episode's other draws (its start, its target)
// are those of the same seed without it, and its rough ground follows the seed and the
// difficulty; 0 keeps the scenario's floor.
TEST_F(TaskEnvTest, TerrainIsDrawnLastFromTheSeed) {
  EnvSettings s = short_episodes();
  s.task = EnvTask::Hover;
  const auto first = [&](double difficulty, std::uint64_t seed) {
    EnvSettings with = s;
    with.randomize.terrain = difficulty;
    auto env = std::make_unique<TaskEnv>(model, scenario(), with);
    env->seed(seed);
    Eigen::VectorXd obs(env->observation_size());
    EnvStep out;
    env->reset(obs, out);
    return std::make_pair(std::move(env), obs);
  };
  const auto [flat, flat_obs] = first(0.0, 5);
  const auto [rough, rough_obs] = first(0.5, 5);
  const auto [again, again_obs] = first(0.5, 5);
  const auto [other, other_obs] = first(0.5, 6);
  EXPECT_TRUE(flat->loop()->scenario().terrain.flat());
  EXPECT_EQ(flat_obs, rough_obs);  // the same start and target
  const Terrain& t = rough->loop()->scenario().terrain;
  ASSERT_EQ(t.rough.size(), 1u);
  EXPECT_EQ(t.rough[0].amplitude, 0.5 * 0.03);
  EXPECT_TRUE(t.plane);
  EXPECT_EQ(again->loop()->scenario().terrain.rough[0].seed, t.rough[0].seed);
  EXPECT_NE(other->loop()->scenario().terrain.rough[0].seed, t.rough[0].seed);
  EnvSettings bad = s;
  bad.randomize.terrain = 1.5;
  try {
    TaskEnv env(model, scenario(), bad);
    FAIL() << "terrain difficulty 1.5 was taken";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("terrain"), std::string::npos) << e.what();
  }
}

TEST_F(TaskEnvTest, BadInputIsRefused) {
  EnvSettings s;
  s.ticks_per_step = 0;
  EXPECT_THROW(TaskEnv(model, scenario(), s), ModelError);
  s = EnvSettings();
  s.episode_time = -1.0;
  EXPECT_THROW(TaskEnv(model, scenario(), s), ModelError);
  TaskEnv env(model, scenario(), EnvSettings());
  Eigen::VectorXd obs(env.observation_size());
  EnvStep out;
  EXPECT_THROW(env.step(Eigen::VectorXd::Zero(6), obs, out), ModelError);  // before a reset
  env.reset(obs, out);
  Eigen::VectorXd bad = Eigen::VectorXd::Zero(6);
  bad[2] = std::nan("");
  try {
    env.step(bad, obs, out);
    FAIL() << "a NaN action was taken";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("action[2]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(env.step(Eigen::VectorXd::Zero(5), obs, out), ModelError);
  EXPECT_TRUE(obs.allFinite());
}

// Walk stands on the ground (its ground contact is no fall), observes its torso plan and
// refuses the flight gains as an action.
TEST_F(TaskEnvTest, WalkStandsOnTheGroundAndObservesItsTorsoPlan) {
  EnvSettings s;
  s.task = EnvTask::Walk;
  s.episode_time = 0.3;
  TaskEnv env(model, scenario(), s);
  Eigen::VectorXd obs(env.observation_size());
  EnvStep out;
  env.reset(obs, out);
  const int offset = 13 + model.num_joints() + 2 * model.num_rotors();  // the target's entries
  for (int k = 0; k < 30; ++k) {
    env.step(Eigen::VectorXd::Zero(6), obs, out);
    ASSERT_FALSE(out.terminated) << "step " << k << ": tilt " << out.tilt_deg;
  }
  EXPECT_TRUE(out.truncated);
  const ClosedLoop& l = *env.loop();
  EXPECT_LT((obs.segment<3>(offset) - (l.base_target() - l.sensors().p_WB)).norm(), 1e-12);
  EXPECT_NEAR(out.position_error, (l.base_target() - l.simulation().state().p_WB).norm(), 1e-12);
  s.action = EnvAction::Gains;
  EXPECT_THROW(TaskEnv(model, scenario(), s), ModelError);
}

TEST_F(TaskEnvTest, BatchEnvsAreTheEnvsAloneInEveryAutoresetMode) {
  const EnvSettings s = short_episodes();
  const int n = 3, steps = 12;
  std::vector<Episode> single;
  for (int i = 0; i < n; ++i) single.push_back(alone(s, 100 + i, steps, i));
  for (Autoreset mode : {Autoreset::NextStep, Autoreset::SameStep}) {
    for (int threads : {1, 2}) {
      EnvBatch batch(model, scenario(), s, n, mode, threads);
      EXPECT_EQ(batch.threads(), threads);
      batch.reset({100, 101, 102});
      for (int i = 0; i < n; ++i) EXPECT_EQ(Eigen::VectorXd(batch.result().obs.row(i).transpose()), single[i].obs[0]);
      std::vector<size_t> at(n, 1);  // next observation of each env alone
      std::vector<int> step_of(n, 0);
      for (int k = 0; k < steps + 3; ++k) {
        RowMatrixXd actions(n, 6);
        for (int i = 0; i < n; ++i) actions.row(i) = action(step_of[i], i).transpose();
        batch.step(actions);
        const BatchResult& r = batch.result();
        for (int i = 0; i < n; ++i) {
          if (step_of[i] >= steps) continue;
          const Eigen::VectorXd obs = r.obs.row(i).transpose();
          if (mode == Autoreset::NextStep && r.reset[i]) {
            // The step after the end: the new episode's first observation, nothing else.
            EXPECT_FALSE(r.stepped[i]);
            EXPECT_EQ(r.reward[i], 0.0);
            EXPECT_EQ(obs, single[i].obs[at[i]++]) << "env " << i << " step " << k;
            continue;
          }
          ASSERT_TRUE(r.stepped[i]);
          const int j = step_of[i]++;
          EXPECT_EQ(r.reward[i], single[i].reward[j]) << "env " << i << " step " << j;
          EXPECT_EQ(bool(r.terminated[i] || r.truncated[i]), bool(single[i].ended[j]));
          if (mode == Autoreset::SameStep && single[i].ended[j]) {
            EXPECT_TRUE(r.reset[i]);
            EXPECT_EQ(Eigen::VectorXd(r.final_obs.row(i).transpose()), single[i].obs[at[i]++]);
            EXPECT_EQ(obs, single[i].obs[at[i]++]);
          } else {
            EXPECT_FALSE(r.reset[i]);
            EXPECT_EQ(obs, single[i].obs[at[i]++]) << "env " << i << " step " << j;
          }
        }
      }
    }
  }
}

TEST_F(TaskEnvTest, BatchRefusesBadInputBeforeAnyEnvMoves) {
  EXPECT_THROW(EnvBatch(model, scenario(), EnvSettings(), 0), ModelError);
  EnvBatch batch(model, scenario(), short_episodes(), 2, Autoreset::Disabled, 2);
  EXPECT_THROW(batch.step(RowMatrixXd::Zero(2, 6)), ModelError);  // no episode yet
  batch.reset({1, 2});
  const RowMatrixXd before = batch.result().obs;
  RowMatrixXd actions = RowMatrixXd::Zero(2, 6);
  actions(1, 4) = std::numeric_limits<double>::infinity();
  try {
    batch.step(actions);
    FAIL() << "an infinite action was taken";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("actions[1, 4]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(batch.step(RowMatrixXd::Zero(3, 6)), ModelError);
  EXPECT_THROW(batch.reset({1}), ModelError);
  EXPECT_EQ(batch.result().obs, before);
  EXPECT_EQ(batch.env(0).episode_steps(), 0);
  // Disabled: an ended episode must be reset before the env steps again.
  for (int k = 0; k < 5; ++k) batch.step(RowMatrixXd::Zero(2, 6));
  EXPECT_TRUE(batch.ended(0) && batch.ended(1));
  EXPECT_THROW(batch.step(RowMatrixXd::Zero(2, 6)), ModelError);
  batch.reset({}, {true, false});
  EXPECT_FALSE(batch.ended(0));
  EXPECT_TRUE(batch.ended(1));
  EXPECT_TRUE(batch.result().reset[0] && !batch.result().reset[1]);
  batch.reset({}, {false, true});
  batch.step(RowMatrixXd::Zero(2, 6));
  EXPECT_EQ(batch.env(0).episode_steps(), 1);
}

}  // namespace
}  // namespace spidar
