// A batch of task environments (loop/task_env.hpp) stepped in one call on a thread pool: what
// spidar.envs_vector wraps as a Gymnasium vector environment.
//
// Contract
// - EnvBatch(model, scenario, settings, n, mode, threads) builds n TaskEnvs of the same task
//   and settings; env i's episodes are exactly those of a TaskEnv alone with the same seeds
//   (the envs share only the const model; which thread runs an env does not matter).
// - step(actions): row i of `actions` (n x action_size) steps env i; the results land in
//   result(), one row or entry per env. reset(seeds, mask, options) starts new episodes.
// - Autoreset, as Gymnasium's vector API defines it:
//   NextStep: an env whose episode ended in a call is reset by the next step() instead of
//     stepped (its action ignored; reward 0, not terminated, not truncated).
//   SameStep: an env whose episode ends is reset in the same call; result() keeps the ended
//     step's observation in final_obs and its step arrays, the new episode's in obs and reset_*.
//   Disabled: stepping an env whose episode ended throws ModelError; reset it with a mask.
// - Bad input throws ModelError before any env moves: a wrong shape, a non-finite action
//   (naming its row and column), a seed for another number of envs.
// - One call at a time: a second thread calling while one runs gets std::logic_error.
#pragma once

#include <Eigen/Dense>
#include <atomic>
#include <memory>
#include <optional>
#include <vector>

#include "spidar/loop/task_env.hpp"
#include "spidar/loop/thread_pool.hpp"

namespace spidar {

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using BoolArray = Eigen::Array<bool, Eigen::Dynamic, 1>;

enum class Autoreset { NextStep, SameStep, Disabled };

/// What the last call gave, one row or entry per env.
struct BatchResult {
  RowMatrixXd obs;              ///< n x observation_size
  Eigen::VectorXd reward;
  BoolArray terminated, truncated;
  BoolArray stepped;            ///< the env stepped in this call (the step_* arrays hold its step's values)
  RowMatrixXd cog, target;      ///< n x 3, m: the step's true CoG and CoG target (W)
  Eigen::VectorXd position_error, tilt_deg;  ///< m, deg
  Eigen::VectorXi landed;       ///< Land's last step: 1 steady, 0 not; -1 otherwise
  std::vector<std::string> error;  ///< the simulation's message if it diverged ("" otherwise)
  BoolArray reset;              ///< the env started a new episode in this call
  RowMatrixXd reset_cog, reset_target;  ///< n x 3: the new episode's first CoG and target
  RowMatrixXd final_obs;        ///< n x observation_size: SameStep, the observation an episode ended with

  /// f(name, member) for every member above, in their order (the bindings' dict of the result).
  template <class F>
  void for_each(F&& f) const {
    f("obs", obs), f("reward", reward), f("terminated", terminated), f("truncated", truncated);
    f("stepped", stepped), f("cog", cog), f("target", target), f("position_error", position_error);
    f("tilt_deg", tilt_deg), f("landed", landed), f("error", error), f("reset", reset);
    f("reset_cog", reset_cog), f("reset_target", reset_target), f("final_obs", final_obs);
  }
};

class EnvBatch {
 public:
  /// `threads` 0: one per env up to the machine's hardware threads. ModelError for n < 1 or bad settings.
  EnvBatch(const RobotModel& model, const Scenario& scenario, const EnvSettings& settings, int num_envs,
           Autoreset mode = Autoreset::NextStep, int threads = 0);

  int size() const { return static_cast<int>(envs_.size()); }
  int threads() const { return pool_->size(); }
  Autoreset autoreset() const { return mode_; }
  TaskEnv& env(int i) { return *envs_.at(i); }
  const TaskEnv& env(int i) const { return *envs_.at(i); }
  /// The env's episode ended in the last call and was not reset since.
  bool ended(int i) const { return ended_.at(i) != 0; }
  const BatchResult& result() const { return result_; }

  /// Resets the envs where `mask` is true (empty: every env). `seeds` (empty, or one entry per
  /// env) restarts an env's stream first where given; `options` replaces the settings'
  /// randomisation for these episodes. Results: obs and the reset_* arrays of the reset envs.
  void reset(const std::vector<std::optional<std::uint64_t>>& seeds = {}, const std::vector<bool>& mask = {},
             const EnvRandomization* options = nullptr);
  /// One step of every env (n x action_size), with the autoreset of the batch's mode.
  void step(const Eigen::Ref<const RowMatrixXd>& actions);

 private:
  void resize_result();
  void start_episode(int i, const EnvRandomization* options);  // env i's first observation, reset_* entries

  std::vector<std::unique_ptr<TaskEnv>> envs_;
  Autoreset mode_;
  std::unique_ptr<ThreadPool> pool_;
  std::vector<unsigned char> ended_;  // not vector<bool>: each env's flag is written by its own thread
  BatchResult result_;
  std::atomic<bool> busy_{false};
};

}  // namespace spidar
