"""N SPIDAR environments stepped in one call into C++: the vector entry point of the tasks
spidar.envs registers (needs `pip install 'spidar-testbed[gym]'`).

    import gymnasium as gym
    import spidar.envs
    envs = gym.make_vec("spidar/Hover-v0", num_envs=4, vectorization_mode="vector_entry_point")
    obs, info = envs.reset(seed=0)                   # env i seeded with 0 + i
    obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())

The N closed loops are a `_core.EnvBatch`: one `step` is one call that steps them all on a
thread pool with the GIL released, with no Python per environment (resets included). Env i's
episodes are exactly those of `gym.make(id)` reset with the same seed and then reset without
one after each episode (the same observations and rewards, bit for bit).

Autoreset as Gymnasium's vector API defines it (metadata["autoreset_mode"]): next step by
default (an episode's end is reported, and the next step resets that env, ignores its
action and gives reward 0); `autoreset_mode=AutoresetMode.SAME_STEP` resets in the same step
(info["final_obs"], info["final_info"]); `DISABLED` leaves it to
`reset(options={"reset_mask": mask})`. Info: "cog", "target" (m, W), "position_error" (m),
"tilt_deg", "landed" (Land's last step), "error" (a diverged simulation), each with its
"_key" mask. `threads` (0: one per env up to the machine's cores) sets the pool's size.
"""
import numpy as np

try:
    import gymnasium as gym
    from gymnasium.vector.utils import batch_space
except ModuleNotFoundError as err:  # pragma: no cover - the extra is not installed
    raise ModuleNotFoundError(f"{err}: spidar.envs_vector needs gymnasium: pip install 'spidar-testbed[gym]'") from None

from . import _core
from .envs import RENDER_MODES, SpidarEnv, randomization

# Gymnasium 1.1 named the modes; 1.0 knows only the next-step one.
AutoresetMode = getattr(gym.vector, "AutoresetMode", None)
_MODES = {"NextStep": "next_step", "SameStep": "same_step", "Disabled": "disabled"}


def _mode_name(mode):
    value = getattr(mode, "value", mode)
    if value not in _MODES:
        raise ValueError(f"autoreset_mode {mode!r}: one of {', '.join(_MODES)} (gymnasium.vector.AutoresetMode)")
    return value


class SpidarVectorEnv(gym.vector.VectorEnv):
    """`num_envs` copies of one SPIDAR task in a C++ batch; the other arguments are
    SpidarEnv's (see spidar.envs) and max_episode_steps (the registered one by default)."""

    metadata = {"render_modes": list(RENDER_MODES),
                "autoreset_mode": AutoresetMode.NEXT_STEP if AutoresetMode else "NextStep"}

    def __init__(self, num_envs=1, max_episode_steps=None, autoreset_mode=None, threads=0, render_mode=None,
                 **env_kwargs):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs = {num_envs!r} must be an int >= 1")
        if max_episode_steps is not None and (isinstance(max_episode_steps, bool) or
                                              not isinstance(max_episode_steps, (int, np.integer)) or
                                              max_episode_steps < 1):
            raise ValueError(f"max_episode_steps = {max_episode_steps!r} must be None or an int >= 1")
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 0:
            raise ValueError(f"threads = {threads!r} must be an int >= 0 (0: one per env up to the cores)")
        mode = _mode_name(autoreset_mode or "NextStep")
        # One env of the task: its model, settings and spaces; the batch builds its own N.
        self._single = SpidarEnv(render_mode=render_mode, **env_kwargs)
        settings = self._single.env_settings
        settings.max_episode_steps = int(max_episode_steps or 0)
        self._batch = _core.EnvBatch(self._single.model, self._single.scenario, settings, int(num_envs),
                                     _MODES[mode], int(threads))
        self.num_envs = int(num_envs)
        self.autoreset_mode = AutoresetMode(mode) if AutoresetMode else mode
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode,
                         "render_fps": self._single.metadata["render_fps"]}
        self.render_mode = render_mode
        self.single_action_space = self._single.action_space
        self.single_observation_space = self._single.observation_space
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._seeded = False

    @property
    def threads(self):
        """Threads that step the envs (the calling one included)."""
        return self._batch.threads

    def reset(self, *, seed=None, options=None):
        """Resets every env (or those of options["reset_mask"]): seed None (a stream each,
        from entropy at the first reset, then going on), an int (env i gets seed + i) or a list
        of one int or None per env; other options are the randomisation of spidar.envs."""
        n = self.num_envs
        if seed is None:
            seeds = None if self._seeded else [int(s) for s in np.random.SeedSequence().generate_state(n, np.uint64)]
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            super().reset(seed=int(seed))
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"reset: {len(seeds)} seeds for num_envs = {n}")
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is not None:
            if not (isinstance(mask, np.ndarray) and mask.dtype == np.bool_ and mask.shape == (n,)):
                raise ValueError(f"options['reset_mask'] must be a numpy bool array of shape ({n},), got {mask!r}")
            if not mask.any():
                raise ValueError("options['reset_mask'] selects no env")
            mask = [bool(m) for m in mask]
        chosen = randomization({**self._single.randomize, **options}) if options else None
        r = self._batch.reset(seeds, mask, chosen)
        self._seeded = True
        done = r["reset"]
        return r["obs"], {"cog": r["reset_cog"], "_cog": done.copy(), "target": r["reset_target"],
                          "_target": done.copy()}

    def step(self, actions):
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != self.action_space.shape:
            raise ValueError(f"actions have shape {a.shape}; this vector env needs {self.action_space.shape}")
        # One call: the C++ batch checks the actions (naming a non-finite entry), steps, and
        # builds the arrays and the info of the autoreset mode.
        return self._batch.vector_step(a)

    def render(self):
        """"rgb_array": one (H, W, 3) uint8 image per env (spidar.snapshots' drawing of the
        robot now); None without a render mode."""
        if self.render_mode is None:
            return None
        from . import snapshots

        return tuple(snapshots.render_frame(self._batch.render_row(i), self._single.model)
                     for i in range(self.num_envs))

    def close_extras(self, **kwargs):
        self._batch = None  # joins the pool's threads
