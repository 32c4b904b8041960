#include "spidar/loop/batch.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace spidar {
namespace {

// Marks the batch busy for one call; a second caller meanwhile is refused.
class Busy {
 public:
  explicit Busy(std::atomic<bool>& flag) : flag_(flag) {
    if (flag_.exchange(true)) throw std::logic_error("EnvBatch: called while another call on it runs");
  }
  ~Busy() { flag_.store(false); }
  Busy(const Busy&) = delete;
  Busy& operator=(const Busy&) = delete;

 private:
  std::atomic<bool>& flag_;
};

void copy_step(const EnvStep& s, BatchResult& r, int i) {
  r.reward[i] = s.reward;
  r.terminated[i] = s.terminated;
  r.truncated[i] = s.truncated;
  r.cog.row(i) = s.cog.transpose();
  r.target.row(i) = s.target.transpose();
  r.position_error[i] = s.position_error;
  r.tilt_deg[i] = s.tilt_deg;
  r.landed[i] = s.landed;
  r.error[i] = s.error;
}

}  // namespace

EnvBatch::EnvBatch(const RobotModel& model, const Scenario& scenario, const EnvSettings& settings, int num_envs,
                   Autoreset mode, int threads)
    : mode_(mode) {
  if (num_envs < 1) {
    std::ostringstream os;
    os << "num_envs = " << num_envs << " must be >= 1";
    throw ModelError(os.str());
  }
  if (threads < 0) throw ModelError("threads = " + std::to_string(threads) + " must be >= 0 (0: one per env)");
  envs_.reserve(num_envs);
  for (int i = 0; i < num_envs; ++i) envs_.push_back(std::make_unique<TaskEnv>(model, scenario, settings));
  if (threads == 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  pool_ = std::make_unique<ThreadPool>(std::min(threads, num_envs));
  ended_.assign(num_envs, false);
  resize_result();
}

void EnvBatch::resize_result() {
  const int n = size(), o = envs_.front()->observation_size();
  BatchResult& r = result_;
  r.obs = RowMatrixXd::Zero(n, o);
  r.final_obs = RowMatrixXd::Zero(n, o);
  r.reward = Eigen::VectorXd::Zero(n);
  r.terminated = r.truncated = r.stepped = r.reset = BoolArray::Constant(n, false);
  r.cog = r.target = r.reset_cog = r.reset_target = RowMatrixXd::Zero(n, 3);
  r.position_error = r.tilt_deg = Eigen::VectorXd::Zero(n);
  r.landed = Eigen::VectorXi::Constant(n, -1);
  r.error.assign(n, std::string());
}

void EnvBatch::reset(const std::vector<std::optional<std::uint64_t>>& seeds, const std::vector<bool>& mask,
                     const EnvRandomization* options) {
  Busy busy(busy_);
  const int n = size();
  if (!seeds.empty() && static_cast<int>(seeds.size()) != n)
    throw ModelError("EnvBatch.reset: " + std::to_string(seeds.size()) + " seeds for " + std::to_string(n) + " envs");
  if (!mask.empty() && static_cast<int>(mask.size()) != n)
    throw ModelError("EnvBatch.reset: a mask of " + std::to_string(mask.size()) + " for " + std::to_string(n) +
                     " envs");
  if (options) validate_fields(*options, "options.");
  std::vector<int> chosen;
  for (int i = 0; i < n; ++i)
    if (mask.empty() || mask[i]) chosen.push_back(i);
  if (chosen.empty()) throw ModelError("EnvBatch.reset: the mask selects no env");
  for (int i : chosen)
    if (!seeds.empty() && seeds[i]) envs_[i]->seed(*seeds[i]);
  BatchResult& r = result_;
  r.stepped.setConstant(false);
  r.reset.setConstant(false);
  pool_->run(static_cast<int>(chosen.size()), [&](int k) {
    const int i = chosen[k];
    start_episode(i, options);
    r.reward[i] = 0.0;
    r.terminated[i] = r.truncated[i] = false;
  });
}

void EnvBatch::start_episode(int i, const EnvRandomization* options) {
  BatchResult& r = result_;
  EnvStep first;
  auto obs = r.obs.row(i).transpose();
  envs_[i]->reset(obs, first, options);
  r.reset_cog.row(i) = first.cog.transpose();
  r.reset_target.row(i) = first.target.transpose();
  r.reset[i] = true;
  ended_[i] = false;
}

void EnvBatch::step(const Eigen::Ref<const RowMatrixXd>& actions) {
  Busy busy(busy_);
  const int n = size(), a = envs_.front()->action_size();
  if (actions.rows() != n || actions.cols() != a) {
    std::ostringstream os;
    os << "actions have shape (" << actions.rows() << ", " << actions.cols() << "); this batch needs (" << n << ", "
       << a << ")";
    throw ModelError(os.str());
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < a; ++j)
      if (!std::isfinite(actions(i, j))) {
        std::ostringstream os;
        os << "actions[" << i << ", " << j << "] = " << actions(i, j) << " is not finite";
        throw ModelError(os.str());
      }
    if (!envs_[i]->running() && !(mode_ == Autoreset::NextStep && ended_[i]))
      throw ModelError("EnvBatch.step: env " + std::to_string(i) + " has no episode running: reset it first");
    if (mode_ == Autoreset::Disabled && ended_[i])
      throw ModelError("EnvBatch.step: env " + std::to_string(i) +
                       "'s episode has ended and autoreset is disabled: reset it first");
  }
  BatchResult& r = result_;
  pool_->run(n, [&](int i) {
    TaskEnv& env = *envs_[i];
    auto obs = r.obs.row(i).transpose();
    EnvStep out;
    r.stepped[i] = r.reset[i] = false;
    if (mode_ == Autoreset::NextStep && ended_[i]) {  // this step is the reset, the action unused
      start_episode(i, nullptr);
      r.reward[i] = 0.0;
      r.terminated[i] = r.truncated[i] = false;
      return;
    }
    env.step(actions.row(i).transpose(), obs, out);
    copy_step(out, r, i);
    r.stepped[i] = true;
    ended_[i] = out.terminated || out.truncated;
    if (mode_ == Autoreset::SameStep && ended_[i]) {
      r.final_obs.row(i) = r.obs.row(i);
      start_episode(i, nullptr);
    }
  });
}

}  // namespace spidar
