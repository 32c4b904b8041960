"""Gymnasium environments on the steppable closed loop (needs `pip install 'spidar-testbed[gym]'`).

    import gymnasium as gym
    import spidar.envs                                   # registers spidar/Hover-v0, ...
    env = gym.make("spidar/Hover-v0", action="wrench")   # or "rotors", "gains"
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

Tasks: Hover (reach and hold a target near the start), Track (follow a target moving on a
circle), Land (touch down from a hover into a stable stance), Transform (fold the legs to the
standing pose in flight while holding position). Physics, control and allocation stay in C++:
one `env.step` is one call into the loop (`ClosedLoop.step_env`) that runs `ticks_per_step`
control ticks (100 Hz by default).

Actions (constructor argument `action`):
- "wrench" (default): a residual on the desired wrench of eq 15 (CoG axes), which the C++
  allocation turns into rotor commands; in [-1, 1]^6, scaled by `action_scale` times the
  URDF's limits: the thrust margin N_r lambda_bar - m g for the force, lambda_bar times the
  largest rotor distance from the CoG for the torque.
- "rotors": every rotor's thrust [0, lambda_bar] and vectoring angles (the URDF's gimbal
  ranges), in physical units, replacing the allocation.
- "gains": the 18 diagonal gains of eqs 11-12 (kf_p, kf_i, kf_d, kt_p, kt_i, kt_d), scheduled
  per step, in [0, 4 x the paper's aerial-transformation gains].

Observation (from the sensors, as the robot's controller sees it): base position in W (3),
orientation quaternion [x, y, z, w] (4), base velocity in W (3), body rate in base axes (3),
joint angles (N_J), vectoring roll and pitch (N_r each), the CoG target minus the base
position in W (3), then the last action (normalised to [-1, 1] for "wrench", as given
otherwise). Reward: exp(-|CoG - target| / 0.05) per step minus 0.01 |a|^2 for normalised
actions (Land: also a bonus of 10 for a steady stance at the end, minus 10 per m/s of
touchdown speed). Terminated: a fall or crash (tilt > 60 deg, base below 0.15 m, or ground
contact in a flying task), a diverged simulation (reward -10), or a finished Land. Truncated
at `episode_time`.

Domain randomisation (`reset(options=...)` or the constructor's `randomize`), each drawn from
the episode's seed: "mass" (std of the per-link mass and inertia scale), "com" (std of the
COM offsets, m), "sensor_noise" (motion capture and encoder noise on), "rotor_noise" (thrust
noise and lag on), "rotor_spread" (std of each rotor's thrust coefficient, drawn once per
episode), "push" (largest force of a push on the torso at a random time, N).
"""
import math

import numpy as np

try:
    import gymnasium as gym
    from gymnasium import spaces
except ModuleNotFoundError as err:  # pragma: no cover - the extra is not installed
    raise ModuleNotFoundError(f"{err}: spidar.envs needs gymnasium: pip install 'spidar-testbed[gym]'") from None

from . import _core, experiments, load_model
from .missions import Hover, Land, Transform

TASKS = ("hover", "track", "land", "transform")
ACTIONS = ("wrench", "rotors", "gains")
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


class SpidarEnv(gym.Env):
    """One SPIDAR task on the closed loop; see the module's docstring."""

    metadata = {"render_modes": []}

    def __init__(self, task="hover", action="wrench", episode_time=5.0, ticks_per_step=1, action_scale=0.1,
                 target_range=0.3, randomize=None, urdf=None, **settings):
        if task not in TASKS:
            raise ValueError(f"task {task!r}: one of {', '.join(TASKS)}")
        if action not in ACTIONS:
            raise ValueError(f"action {action!r}: one of {', '.join(ACTIONS)}")
        if not (episode_time > 0 and math.isfinite(episode_time)):
            raise ValueError(f"episode_time = {episode_time} s must be positive and finite")
        if not (isinstance(ticks_per_step, int) and ticks_per_step >= 1):
            raise ValueError(f"ticks_per_step = {ticks_per_step!r} must be an int >= 1")
        self.task, self.kind = task, action
        self.episode_time, self.ticks_per_step = float(episode_time), ticks_per_step
        self.target_range = float(target_range)
        self.randomize = dict(randomize or {})
        self.model = load_model(urdf)
        self.settings = settings
        self.scenario = experiments.make_scenario(experiments.MISSION, **settings)
        m = self.model
        weight = m.total_mass * 9.80665
        data = m.compute(m.neutral_state())
        reach = float(np.linalg.norm(data.rotor_position, axis=1).max())
        lam = m.max_thrust
        self.wrench_limit = np.concatenate([np.full(3, m.num_rotors * lam.min() - weight),
                                            np.full(3, lam.min() * reach)]) * action_scale
        nr = m.num_rotors
        if action == "wrench":
            self.action_space = spaces.Box(-1.0, 1.0, shape=(6,), dtype=np.float64)
        elif action == "rotors":
            lo, hi = gimbal_limits(m)
            self.action_space = spaces.Box(np.concatenate([np.zeros(nr), lo[0], lo[1]]),
                                           np.concatenate([lam, hi[0], hi[1]]), dtype=np.float64)
        else:
            self.action_space = spaces.Box(np.zeros(18), 4.0 * PAPER_GAINS, dtype=np.float64)
        # Bounds: the simulation's divergence limits (it stops before them), the quaternion's
        # unit ball, the URDF's joint and gimbal ranges, the action space.
        cfg = self.scenario.sim
        g_lo, g_hi = gimbal_limits(m)
        a_lo = self.action_space.low if action != "wrench" else -np.ones(6)
        a_hi = self.action_space.high if action != "wrench" else np.ones(6)
        far = 1e3
        low = np.concatenate([np.full(3, -far), -np.ones(4), np.full(3, -cfg.max_base_speed),
                              np.full(3, -cfg.max_base_angular_speed), m.joint_lower, g_lo[0], g_lo[1],
                              np.full(3, -far), a_lo])
        high = np.concatenate([np.full(3, far), np.ones(4), np.full(3, cfg.max_base_speed),
                               np.full(3, cfg.max_base_angular_speed), m.joint_upper, g_hi[0], g_hi[1],
                               np.full(3, far), a_hi])
        self.observation_space = spaces.Box(low, high, dtype=np.float64)
        self.loop = None
        self._last_action = np.zeros(self.action_space.shape)

    # ---------------------------------------------------------------------------------------

    def _neutral_action(self):
        if self.kind == "wrench":
            return np.zeros(6)
        if self.kind == "gains":
            return PAPER_GAINS.copy()
        hover = np.full(self.model.num_rotors, self.model.total_mass * 9.80665 / self.model.num_rotors)
        return np.concatenate([hover, np.zeros(2 * self.model.num_rotors)])

    def _mission_and_start(self, rng):
        m, sc = self.model, self.scenario
        if self.task == "land":
            # Hovering in the standing pose at the scenario's height, then the built-in landing.
            state = m.neutral_state()
            state.q = np.asarray(_core.standing_pose(m, sc))
            data = m.compute(state)
            state.base_position = [0.0, 0.0, sc.hover_height - data.cog_world[2]]
            return [Land(), _core.Stand(duration=1.0)], state
        if self.task == "transform":
            return [Hover(duration=0.5), Transform(pose="standing", time=8.0), Hover(duration=self.episode_time)], None
        return [Hover(duration=self.episode_time + 1.0)], None

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        rng = self.np_random
        options = {**self.randomize, **(options or {})}
        unknown = sorted(set(options) - {"mass", "com", "sensor_noise", "rotor_noise", "rotor_spread", "push"})
        if unknown:
            raise ValueError(f"unknown randomisation option(s) {', '.join(unknown)}; "
                             f"known: mass, com, sensor_noise, rotor_noise, rotor_spread, push")
        sc = experiments.make_scenario(experiments.MISSION, **self.settings)
        sc.duration = self.episode_time
        sc.sim.seed = int(rng.integers(2**31))
        sc.sim.mass_error_std = float(options.get("mass", 0.0))
        sc.sim.com_error_std = float(options.get("com", 0.0))
        if options.get("sensor_noise"):
            sc.sim.mocap_noise = sc.sim.encoder_noise = True
            sc.sim.mocap_rate = 100.0
        if options.get("rotor_noise"):
            sc.sim.rotor_noise = sc.sim.rotor_lag = True
        sc.sim.thrust_spread_std = float(options.get("rotor_spread", 0.0))
        if options.get("push"):
            force = rng.uniform(-1.0, 1.0, 3) * float(options["push"])
            start = float(rng.uniform(0.2, 0.8) * self.episode_time)
            sc.external_wrenches = [_core.ExternalWrench(self.model.link_names[0], force=force, start=start,
                                                         stop=start + 0.2)]
        mission, state = self._mission_and_start(rng)
        self.loop = _core.ClosedLoop(self.model, sc, mission)
        if state is not None:
            self.loop.reset(state=state)
        self._t = 0.0
        target = self.loop.cog_target
        self._start = np.array(target.position)
        offset = rng.uniform(-1.0, 1.0, 3) * self.target_range if self.task == "hover" else np.zeros(3)
        self._target = self._start + offset
        self._touchdown_speed = None
        self._last_action = self._normalized(self._neutral_action())
        obs, priv, _ = self.loop.step_env("none", np.zeros(0), 0, self._target_now())
        return self._observation(obs), {"cog": priv[0:3], "target": priv[3:6]}

    def _target_now(self):
        if self.task == "track":  # a circle of target_range m at 0.1 Hz around the start
            w = 2.0 * math.pi * 0.1
            r = self.target_range
            p = self._start + r * np.array([math.cos(w * self._t) - 1.0, math.sin(w * self._t), 0.0])
            v = r * w * np.array([-math.sin(w * self._t), math.cos(w * self._t), 0.0])
            return np.concatenate([p, v])
        if self.task == "hover":
            return np.concatenate([self._target, np.zeros(3)])
        return None  # the mission's phases set the target

    def _normalized(self, action):
        return action / self.wrench_limit if self.kind == "wrench" else np.asarray(action, dtype=float)

    def _observation(self, obs):
        # Encoders may read a hair beyond a range (noise): the observation stays in its space.
        obs = np.concatenate([obs, self._last_action]).astype(np.float64)
        return np.clip(obs, self.observation_space.low, self.observation_space.high)

    def step(self, action):
        if self.loop is None:
            raise RuntimeError("SpidarEnv.step before reset")
        a = np.asarray(action, dtype=np.float64).reshape(self.action_space.shape)
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action has non-finite entries: {a}")
        a = np.clip(a, self.action_space.low, self.action_space.high)
        command = a * self.wrench_limit if self.kind == "wrench" else a
        self._last_action = a.copy()
        try:
            obs, priv, ran = self.loop.step_env(self.kind, command, self.ticks_per_step, self._target_now())
        except _core.SimulationError as err:
            return self._observation(np.zeros(self.observation_space.shape[0] - a.size)), -10.0, True, False, {
                "error": str(err)}  # the zero observation stands for the diverged state
        self._t += ran * self.loop.tick_period
        cog, target, rpy, base_z, ground, speed = priv[0:3], priv[3:6], priv[6:9], priv[9], priv[10], priv[11]
        error = float(np.linalg.norm(cog - target))
        effort = float(np.sum(np.square(a))) if self.kind == "wrench" else 0.0
        reward = math.exp(-error / 0.05) - 0.01 * effort
        tilt = float(np.degrees(np.abs(rpy[:2]).max()))
        flying = self.task != "land"
        fell = tilt > 60.0 or base_z < 0.15 or (flying and ground > 1.0)
        terminated, truncated = fell, False
        info = {"cog": cog, "target": target, "position_error": error, "tilt_deg": tilt}
        if self.task == "land":
            if self._touchdown_speed is None and ground > 1.0:
                self._touchdown_speed = speed
                reward -= 10.0 * speed
            if self.loop.done:
                steady = self.loop.phase_index >= 2 and speed < 0.02 and tilt < 5.0
                reward += 10.0 if steady else 0.0
                terminated = True
                info["landed"] = steady
        elif self.loop.done:
            truncated = True
        if fell:
            reward = -10.0
        return self._observation(obs), float(reward), bool(terminated), bool(truncated), info


def register_envs():
    """Registers spidar/Hover-v0, Track-v0, Land-v0 and Transform-v0 (done on import)."""
    for task, steps in (("Hover", 500), ("Track", 1000), ("Land", 3000), ("Transform", 1000)):
        env_id = f"spidar/{task}-v0"
        if env_id not in gym.envs.registry:
            gym.register(id=env_id, entry_point="spidar.envs:SpidarEnv",
                         kwargs={"task": task.lower(), "episode_time": steps / 100.0})


register_envs()
