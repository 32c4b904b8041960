"""Gymnasium environments on the steppable closed loop (needs `pip install 'spidar-testbed[gym]'`).

    import gymnasium as gym
    import spidar.envs                                   # registers spidar/Hover-v0, ...
    env = gym.make("spidar/Hover-v0", action="wrench")   # or "rotors", "gains"
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    envs = gym.make_vec("spidar/Hover-v0", num_envs=4, vectorization_mode="vector_entry_point")

Tasks: Hover (reach and hold a target near the start), Track (follow a target moving on a
circle), Land (touch down from a hover into a stable stance), Transform (fold the legs to the
standing pose in flight while holding position), Walk (one 0.2 m cycle of the creeping gait
from standing, on the walk preset's settings, about 36 s; the target is where the gait's torso
plan puts the CoG, and the episode ends after the cycle). Physics, control, allocation, rewards and
episodes stay in C++ (`_core.TaskEnv`): one `env.step` is one call that runs `ticks_per_step`
control ticks (100 Hz by default). `gym.make_vec` steps N of them in one call on a thread pool
(spidar.envs_vector). Each task registers its `max_episode_steps` (the steps of its
`episode_time`); `render_mode="rgb_array"` makes `render()` draw the robot as an image
(spidar.snapshots).

Actions (constructor argument `action`):
- "wrench" (default): a residual on the desired wrench of eq 15 (CoG axes), which the C++
  allocation turns into rotor commands; in [-1, 1]^6, scaled by `action_scale` times the
  URDF's limits: the thrust margin N_r lambda_bar - m g for the force, lambda_bar times the
  largest rotor distance from the CoG for the torque.
  On the ground (Walk) the residual adds to the ground allocation's wrench (gravity
  compensation and the planned motion), which the stance feet and the rotors share.
- "rotors": every rotor's thrust [0, lambda_bar] and vectoring angles (the URDF's gimbal
  ranges), in physical units, replacing the allocation.
- "gains": the 18 diagonal gains of eqs 11-12 (kf_p, kf_i, kf_d, kt_p, kt_i, kt_d), scheduled
  per step, in [0, 4 x the paper's aerial-transformation gains]; not for Walk (ValueError).

Observation (from the sensors, as the robot's controller sees it): base position in W (3),
orientation quaternion [x, y, z, w] (4), base velocity in W (3), body rate in base axes (3),
joint angles (N_J), vectoring roll and pitch (N_r each), the CoG target (Walk: the planned
torso position) minus the base position in W (3), then the last action (normalised to [-1, 1] for "wrench", as given
otherwise). Reward: exp(-|CoG - target| / 0.05) per step minus 0.01 |a|^2 for normalised
actions (Land: also a bonus of 10 for a steady stance at the end, minus 10 per m/s of
touchdown speed). Terminated: a fall or crash (tilt > 60 deg, base below 0.15 m, or ground
contact in a flying task), a diverged simulation (reward -10), or a finished Land. Truncated
at `episode_time`.

Domain randomisation (`reset(options=...)` or the constructor's `randomize`), each drawn from
the episode's seed: "mass" (std of the per-link mass and inertia scale), "com" (std of the
COM offsets, m), "sensor_noise" (motion capture and encoder noise on), "rotor_noise" (thrust
noise and lag on), "rotor_spread" (std of each rotor's thrust coefficient, drawn once per
episode), "push" (largest force of a push on the torso at a random time, N), "terrain" (the
difficulty, 0 to 1, of random rough ground drawn under the start: amplitude 3 cm at 1,
wavelength 0.3 m, on the plane); a 0 or False leaves the settings' own value.

Seeds: `reset(seed=s)` starts the episodes' stream at s (the simulation's seed, the push, the
hover target and the ground of each episode are drawn from it); the resets after it go on with it.
"""
import math

import numpy as np

try:
    import gymnasium as gym
    from gymnasium import spaces
except ModuleNotFoundError as err:  # pragma: no cover - the extra is not installed
    raise ModuleNotFoundError(f"{err}: spidar.envs needs gymnasium: pip install 'spidar-testbed[gym]'") from None

from . import _core, experiments, load_model

TASKS = ("hover", "track", "land", "transform", "walk")
ACTIONS = ("wrench", "rotors", "gains")
RENDER_MODES = ("rgb_array",)
RANDOMIZATION = tuple(_core.EnvRandomization.fields())  # declared once, in the core
_SWITCHES = {f["name"] for f in _core.EnvRandomization.schema() if f["kind"] == "bool"}
PAPER_GAINS = np.concatenate([_core.CentroidalGains().kf_p, _core.CentroidalGains().kf_i,
                              _core.CentroidalGains().kf_d, _core.CentroidalGains().kt_p,
                              _core.CentroidalGains().kt_i, _core.CentroidalGains().kt_d])


def gimbal_limits(model):
    """(lower, upper) of the vectoring roll and pitch of every rotor, (2, N_r) each, from the
    robot's description (the model keeps only the leg joints' ranges)."""
    d = model.description
    lower, upper = np.empty((2, model.num_rotors)), np.empty((2, model.num_rotors))
    for i, rotor in enumerate(d.rotors):
        for row, joint in enumerate((rotor.roll_joint, rotor.pitch_joint)):
            lower[row, i], upper[row, i] = d.joints[joint].lower, d.joints[joint].upper
    return lower, upper


def randomization(options):
    """The _core.EnvRandomization of a dict of randomisation options (see the module's docstring)."""
    unknown = sorted(set(options) - set(RANDOMIZATION))
    if unknown:
        raise ValueError(f"unknown randomisation option(s) {', '.join(unknown)}; known: {', '.join(RANDOMIZATION)}")
    r = _core.EnvRandomization()
    for key, value in options.items():
        if key in _SWITCHES:
            value = bool(value)
        elif not isinstance(value, (bool, np.bool_)):
            value = float(value)
        setattr(r, key, value)
    return r


def env_settings(task, action, episode_time, ticks_per_step, action_scale, target_range, randomize):
    """The _core.EnvSettings of the environments' arguments, each checked with a message naming it."""
    if task not in TASKS:
        raise ValueError(f"task {task!r}: one of {', '.join(TASKS)}")
    if action not in ACTIONS:
        raise ValueError(f"action {action!r}: one of {', '.join(ACTIONS)}")
    if isinstance(episode_time, bool) or not (isinstance(episode_time, (int, float)) and episode_time > 0
                                              and math.isfinite(episode_time)):
        raise ValueError(f"episode_time = {episode_time!r} s must be positive and finite")
    if isinstance(ticks_per_step, bool) or not (isinstance(ticks_per_step, int) and 1 <= ticks_per_step < 2 ** 31):
        raise ValueError(f"ticks_per_step = {ticks_per_step!r} must be an int in [1, 2147483647]")
    for name, value in (("action_scale", action_scale), ("target_range", target_range)):
        if isinstance(value, bool) or not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise ValueError(f"{name} = {value!r} must be a finite number >= 0")
    if action_scale == 0:
        raise ValueError("action_scale = 0 must be positive")
    return _core.EnvSettings(task=getattr(_core.EnvTask, task.capitalize()),
                             action=getattr(_core.EnvAction, action.capitalize()), episode_time=float(episode_time),
                             ticks_per_step=ticks_per_step, action_scale=float(action_scale),
                             target_range=float(target_range), randomize=randomization(dict(randomize or {})))


def spaces_of(env):
    """(action space, observation space) of a _core.TaskEnv, from the bounds it clips to."""
    return (spaces.Box(np.asarray(env.action_low), np.asarray(env.action_high), dtype=np.float64),
            spaces.Box(np.asarray(env.observation_low), np.asarray(env.observation_high), dtype=np.float64))


class SpidarEnv(gym.Env):
    """One SPIDAR task on the closed loop; see the module's docstring."""

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 100}

    def __init__(self, task="hover", action="wrench", episode_time=5.0, ticks_per_step=1, action_scale=0.1,
                 target_range=0.3, randomize=None, urdf=None, render_mode=None, **settings):
        self.model = load_model(urdf)
        self.settings = settings
        self.task, self.kind = task, action
        # Walk starts from the walk preset's terrestrial settings (Sec. V-C), the others from a mission's.
        self.scenario = experiments.make_scenario("walk" if task == "walk" else experiments.MISSION, **settings)
        self.env_settings = env_settings(task, action, episode_time, ticks_per_step, action_scale, target_range,
                                         randomize)
        self.episode_time, self.ticks_per_step = float(episode_time), ticks_per_step
        self.target_range = float(target_range)
        self.randomize = dict(randomize or {})
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(f"render_mode {render_mode!r}: None or one of {', '.join(RENDER_MODES)}")
        self.render_mode = render_mode
        # The task's steps, rewards and episodes run in C++ (_core.TaskEnv), as in the batch of
        # spidar.envs_vector, so that both give the same episodes for the same seeds.
        self._env = _core.TaskEnv(self.model, self.scenario, self.env_settings)
        self.action_space, self.observation_space = spaces_of(self._env)
        self.wrench_limit = np.asarray(self._env.wrench_limit)
        self.metadata = {**self.metadata, "render_fps": 1.0 / self._env.step_period}
        self._seeded = False

    @property
    def loop(self):
        """The current episode's ClosedLoop (None before the first reset); a reset rebuilds it
        in place, so a reference to it follows the episodes."""
        return self._env.loop

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        # The episodes draw from the C++ env's own stream: seeded by `seed`, or once from
        # np_random (itself seeded from entropy) when the first reset has none.
        if seed is not None:
            self._env.seed(seed)
        elif not self._seeded:
            self._env.seed(int(self.np_random.integers(2**63)))
        self._seeded = True
        chosen = None if options is None else randomization({**self.randomize, **options})
        obs, info = self._env.reset(chosen)
        return obs, info

    def step(self, action):
        if self._env.loop is None:
            raise RuntimeError("SpidarEnv.step before reset")
        if not self._env.running:
            raise RuntimeError("SpidarEnv.step after the simulation diverged (terminated): call reset()")
        a = np.asarray(action, dtype=np.float64)
        if a.size != self.action_space.shape[0]:
            raise ValueError(f"action has shape {a.shape}; the {self.kind} action space has shape "
                             f"{self.action_space.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action has non-finite entries: {a}")
        return self._env.step(a.reshape(-1))

    def render(self):
        """"rgb_array": the robot now as an (H, W, 3) uint8 image, drawn as spidar.snapshots
        draws a run (thrust arrows, ground forces, CoG and target); None without a render mode."""
        if self.render_mode is None:
            return None
        if self._env.loop is None:
            raise RuntimeError("SpidarEnv.render before reset")
        from . import snapshots

        terrain = self._env.loop.scenario.terrain  # the episode's ground (randomize "terrain")
        return snapshots.render_frame(self._env.render_row(), self.model, terrain=terrain)

# Each task's registered length in 10 ms steps (the episode_time it registers with).
EPISODE_STEPS = {"Hover": 500, "Track": 1000, "Land": 3000, "Transform": 1000, "Walk": 4000}


def register_envs():
    """Registers spidar/Hover-v0, Track-v0, Land-v0, Transform-v0 and Walk-v0 (done on import), each
    with its max_episode_steps and the C++ batch as its vector entry point
    (gymnasium.make_vec(id, num_envs=N); spidar.envs_vector)."""
    for task, steps in EPISODE_STEPS.items():
        env_id = f"spidar/{task}-v0"
        if env_id not in gym.envs.registry:
            gym.register(id=env_id, entry_point="spidar.envs:SpidarEnv",
                         vector_entry_point="spidar.envs_vector:SpidarVectorEnv", max_episode_steps=steps,
                         kwargs={"task": task.lower(), "episode_time": steps / 100.0})


register_envs()
