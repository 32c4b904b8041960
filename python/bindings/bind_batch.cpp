// Bindings of the task environments: EnvSettings and EnvRandomization, one TaskEnv (what
// spidar.envs.SpidarEnv steps) and the EnvBatch of N of them stepped on a thread pool (what
// spidar.envs_vector.SpidarVectorEnv steps). Both step with the GIL released.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>

#include "bindings.hpp"
#include "fields.hpp"
#include "spidar/loop/batch.hpp"

namespace py = pybind11;

namespace spidar::python {

namespace {

std::uint64_t seed_value(const py::handle& seed) {
  const py::int_ lo(0), hi(py::int_(py::reinterpret_steal<py::object>(PyLong_FromUnsignedLongLong(~0ULL))));
  if (PyBool_Check(seed.ptr()) || !PyIndex_Check(seed.ptr()))
    throw ModelError("seed = " + std::string(py::repr(seed)) + " must be an int in [0, 2**64)");
  const py::int_ s = py::reinterpret_steal<py::int_>(PyNumber_Index(seed.ptr()));
  if (s < lo || s > hi) throw ModelError("seed = " + std::string(py::repr(seed)) + " must be an int in [0, 2**64)");
  return s.cast<std::uint64_t>();
}

py::dict step_info(const EnvStep& s, bool stepped) {
  py::dict info;
  info["cog"] = Eigen::Vector3d(s.cog);
  info["target"] = Eigen::Vector3d(s.target);
  if (!stepped) return info;
  info["position_error"] = s.position_error;
  info["tilt_deg"] = s.tilt_deg;
  if (s.landed >= 0) info["landed"] = s.landed == 1;
  if (!s.error.empty()) info["error"] = s.error;
  return info;
}

// The robot now as a one-row log (the keys spidar.snapshots draws from): the true state, the
// thrusts and ground forces of the last physics step, the CoG and its target.
py::dict render_row(const ClosedLoop& loop) {
  const Simulation& sim = loop.simulation();
  const SimulationState s = sim.state();
  const FootContacts feet = sim.foot_contacts();
  const Eigen::Matrix3d R = s.R_WB.toRotationMatrix();
  const Eigen::Vector3d rpy(std::atan2(R(2, 1), R(2, 2)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)),
                            std::atan2(R(1, 0), R(0, 0)));
  auto row = [](const Eigen::VectorXd& v) { return RowMatrixXd(v.transpose()); };
  py::dict d;
  d["time"] = Eigen::VectorXd::Constant(1, loop.time());
  d["base_position"] = row(s.p_WB);
  d["base_rpy"] = row(rpy);
  d["q"] = row(s.q);
  d["phi"] = row(s.phi);
  d["theta"] = row(s.theta);
  d["thrust"] = row(sim.applied_thrusts());
  d["contact_force"] = row(Eigen::Map<const Eigen::VectorXd>(feet.force_W.data(), feet.force_W.size()));
  d["cog_position"] = row(loop.cog_position());
  d["cog_target"] = row(loop.cog_target().p_WC);
  return d;
}

Autoreset autoreset_mode(const std::string& name) {
  if (name == "next_step") return Autoreset::NextStep;
  if (name == "same_step") return Autoreset::SameStep;
  if (name == "disabled") return Autoreset::Disabled;
  throw ModelError("autoreset = '" + name + "' must be 'next_step', 'same_step' or 'disabled'");
}

const char* autoreset_name(Autoreset mode) {
  return mode == Autoreset::NextStep ? "next_step" : mode == Autoreset::SameStep ? "same_step" : "disabled";
}

py::dict batch_result(const BatchResult& r) {
  py::dict d;
  r.for_each([&](const char* name, const auto& value) { d[name] = value; });
  return d;
}

// An entry of a Gymnasium vector info: `values` for the envs of `mask`, with the "_key" mask
// beside it; left out when no env has it.
template <class V>
void put(py::dict& info, const std::string& key, const V& values, const BoolArray& mask) {
  if (!mask.any()) return;
  info[py::str(key)] = values;
  info[py::str("_" + key)] = mask;
}

// One object per env: row(i) (a py::object) where `mask` holds, None elsewhere (Gymnasium's final_obs).
template <class Row>
py::object objects(const BoolArray& mask, const Row& row) {
  py::object out = py::module_::import("numpy").attr("full")(mask.size(), py::none(), py::arg("dtype") = "O");
  for (Eigen::Index i = 0; i < mask.size(); ++i)
    if (mask[i]) out[py::int_(i)] = row(i);
  return out;
}

// The step's values of the envs in `mask` as a vector info: cog, target, position_error,
// tilt_deg; landed at Land's end; error where a simulation diverged.
py::dict vector_info(const BatchResult& r, const BoolArray& mask) {
  py::dict info;
  put(info, "cog", r.cog, mask);
  put(info, "target", r.target, mask);
  put(info, "position_error", r.position_error, mask);
  put(info, "tilt_deg", r.tilt_deg, mask);
  put(info, "landed", BoolArray(r.landed.array() == 1), BoolArray(mask && r.landed.array() >= 0));
  BoolArray failed(mask.size());
  for (Eigen::Index i = 0; i < mask.size(); ++i) failed[i] = mask[i] && !r.error[i].empty();
  const auto message = [&](Eigen::Index i) -> py::object { return py::str(r.error[i]); };
  if (failed.any()) put(info, "error", objects(failed, message), failed);
  return info;
}

// Where an env was reset in the call, its new episode's row, else the step's.
RowMatrixXd after_reset(const BatchResult& r, const RowMatrixXd& step, const RowMatrixXd& first) {
  RowMatrixXd out = step;
  for (Eigen::Index i = 0; i < out.rows(); ++i)
    if (r.reset[i]) out.row(i) = first.row(i);
  return out;
}

// What Gymnasium's VectorEnv.step returns for the last step: (obs, reward, terminated,
// truncated, info), with the info of the batch's autoreset mode (see spidar.envs_vector).
py::tuple vector_step(const EnvBatch& b) {
  const BatchResult& r = b.result();
  const bool same_step = b.autoreset() == Autoreset::SameStep;
  // Same step: the ended envs' step values go to final_info; cog and target are every env's now.
  py::dict info = vector_info(r, same_step ? BoolArray(r.stepped && !r.reset) : r.stepped);
  const BoolArray now = same_step ? BoolArray::Constant(b.size(), true) : BoolArray(r.stepped || r.reset);
  put(info, "cog", after_reset(r, r.cog, r.reset_cog), now);
  put(info, "target", after_reset(r, r.target, r.reset_target), now);
  if (same_step && r.reset.any()) {
    const auto final_obs = [&](Eigen::Index i) { return py::cast(Eigen::VectorXd(r.final_obs.row(i))); };
    put(info, "final_obs", objects(r.reset, final_obs), r.reset);
    put(info, "final_info", vector_info(r, r.reset), r.reset);
  }
  return py::make_tuple(r.obs, r.reward, r.terminated, r.truncated, info);
}

}  // namespace

void bind_batch(py::module_& m) {
  py::enum_<EnvTask>(m, "EnvTask", "The task of an environment (see spidar.envs).")
      .value("Hover", EnvTask::Hover)
      .value("Track", EnvTask::Track)
      .value("Land", EnvTask::Land)
      .value("Transform", EnvTask::Transform)
      .value("Walk", EnvTask::Walk);
  py::enum_<EnvAction>(m, "EnvAction", "What an environment's action sets (see spidar.envs).")
      .value("Wrench", EnvAction::Wrench)
      .value("Rotors", EnvAction::Rotors)
      .value("Gains", EnvAction::Gains);
  py::class_<EnvRandomization> randomization(
      m, "EnvRandomization", "What each episode of a task environment draws or switches on (from the episode's seed).");
  bind_settings(randomization, "EnvRandomization");
  py::class_<EnvSettings> settings(m, "EnvSettings", "A task environment: its task, action and episodes.");
  bind_settings(settings, "EnvSettings");
  settings.def(
      "validate", [](const EnvSettings& s) { validate_fields(s); },
      "Raises ModelError naming the first field out of range.");

  py::class_<TaskEnv>(m, "TaskEnv",
                      "A learning task on the closed loop (see spidar.envs): reset, then step an action; each\n"
                      "episode is a ClosedLoop of the task's mission. Keeps `model` alive.")
      .def(py::init<const RobotModel&, const Scenario&, const EnvSettings&>(), py::arg("model"), py::arg("scenario"),
           py::arg("settings"), py::keep_alive<1, 2>(),
           "Validates the settings and the scenario (ModelError naming the key); no episode yet.")
      .def_property_readonly("observation_size", &TaskEnv::observation_size)
      .def_property_readonly("action_size", &TaskEnv::action_size)
      .def_property_readonly("observation_low", &TaskEnv::observation_low, "(observation_size,) lower bounds")
      .def_property_readonly("observation_high", &TaskEnv::observation_high, "(observation_size,) upper bounds")
      .def_property_readonly("action_low", &TaskEnv::action_low, "(action_size,) lower bounds")
      .def_property_readonly("action_high", &TaskEnv::action_high, "(action_size,) upper bounds")
      .def_property_readonly("wrench_limit", [](const TaskEnv& e) { return Vector6d(e.wrench_limit()); },
                             "(6,) force [N] and torque [N m] of a wrench action of 1 (CoG axes)")
      .def_property_readonly("settings", [](const TaskEnv& e) { return EnvSettings(e.settings()); }, "a copy")
      .def_property_readonly("step_period", &TaskEnv::step_period, "simulated time per step [s]")
      .def_property_readonly("running", &TaskEnv::running, "an episode runs (reset, not diverged)")
      .def_property_readonly("episode_steps", &TaskEnv::episode_steps, "steps of the current episode")
      .def(
          "seed", [](TaskEnv& e, const py::object& seed) { e.seed(seed_value(seed)); }, py::arg("seed"),
          "Restarts the episodes' random stream (seed: int in [0, 2**64)).")
      .def(
          "reset",
          [](TaskEnv& e, const std::optional<EnvRandomization>& options) {
            Eigen::VectorXd obs(e.observation_size());
            EnvStep out;
            {
              py::gil_scoped_release release;
              e.reset(obs, out, options ? &*options : nullptr);
            }
            return py::make_tuple(obs, step_info(out, false));
          },
          py::arg("options") = py::none(),
          "A new episode (options: this episode's EnvRandomization); returns (observation, info: cog, target).")
      .def(
          "step",
          [](TaskEnv& e, const Eigen::VectorXd& action) {
            e.check_action(action, "action");
            Eigen::VectorXd obs(e.observation_size());
            EnvStep out;
            {
              py::gil_scoped_release release;
              e.step(action, obs, out);
            }
            return py::make_tuple(obs, out.reward, out.terminated, out.truncated, step_info(out, true));
          },
          py::arg("action"),
          "One step (GIL released): returns (observation, reward, terminated, truncated, info: cog, target,\n"
          "position_error, tilt_deg; landed at Land's end; error if the simulation diverged).")
      .def_property_readonly(
          "loop", [](TaskEnv& e) { return e.loop(); }, py::return_value_policy::reference_internal,
          "the current episode's ClosedLoop (None before the first reset; each reset rebuilds it in place)")
      .def(
          "render_row",
          [](const TaskEnv& e) {
            if (!e.loop()) throw ModelError("TaskEnv.render_row before the first reset");
            return render_row(*e.loop());
          },
          "The robot now as a one-row log (base pose, q, phi, theta, thrust, contact_force, CoG, target).");

  py::class_<EnvBatch>(m, "EnvBatch",
                       "N task environments stepped in one call on a thread pool (GIL released), with the\n"
                       "autoreset of Gymnasium's vector API. Env i's episodes are those of a TaskEnv alone\n"
                       "with the same seeds. Keeps `model` alive.")
      .def(py::init([](const RobotModel& model, const Scenario& scenario, const EnvSettings& settings, int num_envs,
                       const std::string& autoreset, int threads) {
             return std::make_unique<EnvBatch>(model, scenario, settings, num_envs, autoreset_mode(autoreset),
                                               threads);
           }),
           py::arg("model"), py::arg("scenario"), py::arg("settings"), py::arg("num_envs"),
           py::arg("autoreset") = "next_step", py::arg("threads") = 0, py::keep_alive<1, 2>(),
           "autoreset: 'next_step', 'same_step' or 'disabled'; threads 0: one per env up to the hardware's.")
      .def_property_readonly("size", &EnvBatch::size)
      .def_property_readonly("threads", &EnvBatch::threads, "threads that step the envs (the caller's included)")
      .def_property_readonly("autoreset", [](const EnvBatch& b) { return autoreset_name(b.autoreset()); })
      .def_property_readonly("observation_size", [](const EnvBatch& b) { return b.env(0).observation_size(); })
      .def_property_readonly("action_size", [](const EnvBatch& b) { return b.env(0).action_size(); })
      .def(
          "reset",
          [](EnvBatch& b, const std::optional<std::vector<std::optional<py::object>>>& seeds,
             const std::optional<std::vector<bool>>& mask, const std::optional<EnvRandomization>& options) {
            std::vector<std::optional<std::uint64_t>> s;
            if (seeds)
              for (const auto& seed : *seeds) s.push_back(seed ? std::optional(seed_value(*seed)) : std::nullopt);
            {
              py::gil_scoped_release release;
              b.reset(s, mask ? *mask : std::vector<bool>(), options ? &*options : nullptr);
            }
            return batch_result(b.result());
          },
          py::arg("seeds") = py::none(), py::arg("mask") = py::none(), py::arg("options") = py::none(),
          "Resets the envs where mask is True (None: all); seeds[i] (int or None) restarts env i's stream.\n"
          "Returns the batch's arrays (obs, reset, reset_cog, reset_target, ...).")
      .def(
          "step",
          [](EnvBatch& b, const Eigen::Ref<const RowMatrixXd>& actions) {
            {
              py::gil_scoped_release release;
              b.step(actions);
            }
            return batch_result(b.result());
          },
          py::arg("actions"),
          "One step of every env ((N, action_size) actions, GIL released). Returns a dict of arrays, one row\n"
          "or entry per env: obs, reward, terminated, truncated; stepped and the step's cog, target,\n"
          "position_error, tilt_deg, landed (-1: not Land's end), error (''); reset and the new episode's\n"
          "reset_cog, reset_target; final_obs (same_step: the observation an episode ended with).")
      .def(
          "vector_step",
          [](EnvBatch& b, const Eigen::Ref<const RowMatrixXd>& actions) {
            {
              py::gil_scoped_release release;
              b.step(actions);
            }
            return vector_step(b);
          },
          py::arg("actions"),
          "step() as Gymnasium's VectorEnv.step returns it: (obs, reward, terminated, truncated, info), the\n"
          "info's keys with their '_key' masks for the autoreset mode (see spidar.envs_vector).")
      .def(
          "ended", &EnvBatch::ended, py::arg("index"),
          "Env `index`'s episode ended in the last call and was not reset since.")
      .def(
          "render_row",
          [](const EnvBatch& b, int i) {
            if (i < 0 || i >= b.size()) throw py::index_error("EnvBatch.render_row: no env " + std::to_string(i));
            if (!b.env(i).loop()) throw ModelError("EnvBatch.render_row before the first reset");
            return render_row(*b.env(i).loop());
          },
          py::arg("index"), "Env `index`'s robot now as a one-row log (see TaskEnv.render_row).");
}

}  // namespace spidar::python
