"""`VecEnv`: n socnav environments stepped in Rust threads in one call, the GIL released; a
`gymnasium.vector.VectorEnv` with `autoreset_mode = NEXT_STEP`, equal step for step to
`gymnasium.vector.SyncVectorEnv` over n `SocNavEnv`s with the same seeds."""

from __future__ import annotations

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from gymnasium import spaces

from . import _native
from ._layout import Layout, draw_seed, make_spec


class VecEnv(VectorEnv):
    """n environments of one description (the arguments of `SocNavEnv`, but rendering).

    `reset(seed=s)` seeds environment i with `s + i`, as gymnasium's vector environments do; an
    environment whose episode ended is reset by the next `step` (its action ignored, reward 0).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        n: int,
        scenario,
        *,
        pipeline=None,
        agent: str | None = None,
        observation: str = "tracks",
        reward: str = "crowdnav",
        max_people: int = 10,
        terminate_on_collision: bool = True,
    ):
        self._native = _native.VecEnv(
            int(n), make_spec(scenario, pipeline, agent, observation, reward, max_people, terminate_on_collision)
        )
        self.num_envs = int(n)
        self._layout = Layout(self._native.layout(), self._native.single_array())
        self.single_observation_space = self._layout.space()
        low, high, _ = self._native.action_box()
        self.single_action_space = spaces.Box(np.array(low), np.array(high), dtype=np.float64)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.step_s = self._native.step_s()
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self._needs_reset = np.zeros(self.num_envs, dtype=bool)
        self._idle = np.zeros((self.num_envs, 2), dtype=np.float64)

    def reset(self, *, seed=None, options=None):
        if seed is None:
            seeds = [None] * self.num_envs
        elif isinstance(seed, int):
            seeds = [seed + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"{len(seeds)} seeds for {self.num_envs} environments")
        episode_seeds = []
        for i, s in enumerate(seeds):
            if s is not None:
                self._rngs[i], _ = seeding.np_random(s)
                episode_seeds.append(s)
            else:
                if self._rngs[i] is None:
                    self._rngs[i], _ = seeding.np_random()
                episode_seeds.append(draw_seed(self._rngs[i]))
        floats, bytes_, *_ = self._native.run(self._idle, episode_seeds)
        self._needs_reset[:] = False
        return self._layout.split(floats, bytes_, self.num_envs), {"seed": np.array(episode_seeds, dtype=np.uint64)}

    def reset_done(self, done: np.ndarray):
        """Resets now the environments `done` marks (each with the next seed of its generator),
        leaving the others as they are: Stable-Baselines3's same-step auto-reset. Returns the
        batch's observations and the seeds used (None where not reset)."""
        resets = [draw_seed(self._rngs[i]) if d else None for i, d in enumerate(done)]
        floats, bytes_, *_ = self._native.run(self._idle, resets, [False] * self.num_envs)
        self._needs_reset[np.asarray(done, dtype=bool)] = False
        return self._layout.split(floats, bytes_, self.num_envs), resets

    def metrics(self, i: int) -> dict | None:
        """Every metric of environment i's episode so far."""
        return self._native.metrics(i)

    def step(self, actions):
        actions = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1)
        resets = [draw_seed(self._rngs[i]) if self._needs_reset[i] else None for i in range(self.num_envs)]
        floats, bytes_, rewards, terminated, truncated, collided, at_goal, faults = self._native.run(actions, resets)
        done = terminated | truncated
        infos = {"collided": collided, "at_goal": at_goal}
        if done.any():
            metrics = [self._native.metrics(i) if d else None for i, d in enumerate(done)]
            names = _native.METRIC_NAMES
            infos["metrics"] = {
                name: np.array([m[name] if m is not None else np.nan for m in metrics]) for name in names
            }
            infos["_metrics"] = done.copy()
        if any(f is not None for f in faults):
            infos["fault"] = np.array([f or "" for f in faults], dtype=object)
        self._needs_reset = done
        return self._layout.split(floats, bytes_, self.num_envs), rewards, terminated, truncated, infos
