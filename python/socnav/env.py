"""`SocNavEnv`: a socnav scenario as a `gymnasium.Env`, stepped by the Rust simulator.

The agent drives the base (`pipeline=None`), or replaces one stage of a pipeline: with
`pipeline=` the pipeline's perception and forecaster run before the agent, and as the social
planner (`agent="social"`, the default) its action is a sub-goal that the pipeline's kinematic
planner tracks; as the kinematic planner (`agent="kinematic"`) its action is the velocity and it
also sees the pipeline's plan. See `gym/src/observation.rs` for every observation layout and
`gym/src/reward.rs` for the rewards.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _native
from ._layout import Layout, draw_seed, make_spec


class SocNavEnv(gym.Env):
    """One socnav environment.

    Args:
        scenario: a scenario file (`configs/scenarios/*.toml`).
        pipeline: a pipeline file whose stages run around the agent; None: the agent drives.
        agent: "base" (no pipeline), "social" or "kinematic" (with one; "social" by default).
        observation: "tracks", "crowdnav", "image" or "scan".
        reward: "crowdnav" or "social".
        seed: the first episode's seed when `reset` is called without one.
        max_people: people in the "tracks" and "crowdnav" observations (nearest first).
        terminate_on_collision: the episode ends at the first collision (CrowdNav's rule).
        render_mode: None or "rgb_array".
        render_size: side of the rendered picture, pixels.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        scenario,
        *,
        pipeline=None,
        agent: str | None = None,
        observation: str = "tracks",
        reward: str = "crowdnav",
        seed: int | None = None,
        max_people: int = 10,
        terminate_on_collision: bool = True,
        render_mode: str | None = None,
        render_size: int = 480,
    ):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode = {render_mode!r}: expected None or 'rgb_array'")
        self._native = _native.Env(
            make_spec(scenario, pipeline, agent, observation, reward, max_people, terminate_on_collision)
        )
        self._layout = Layout(self._native.layout(), self._native.single_array())
        self.observation_space = self._layout.space()
        low, high, names = self._native.action_box()
        self.action_space = spaces.Box(np.array(low), np.array(high), dtype=np.float64)
        self.action_names = tuple(names)
        self.step_s = self._native.step_s()
        self.max_episode_steps = self._native.max_episode_steps()
        self.metadata = {**self.metadata, "render_fps": max(1, round(1.0 / self.step_s))}
        self.render_mode = render_mode
        self.render_size = int(render_size)
        self._first_seed = seed
        self._started = False

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if seed is None and not self._started:
            seed = self._first_seed
        super().reset(seed=seed)
        self._started = True
        episode_seed = seed if seed is not None else draw_seed(self.np_random)
        floats, bytes_ = self._native.reset(episode_seed)
        return self._layout.split(floats, bytes_), {"seed": episode_seed}

    def step(self, action):
        action = np.asarray(action, dtype=np.float64).reshape(-1)
        floats, bytes_, reward, terminated, truncated, info = self._native.step(action)
        return self._layout.split(floats, bytes_), float(reward), terminated, truncated, info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        side = self.render_size
        return self._native.render(side).reshape(side, side, 3)

    def metrics(self) -> dict | None:
        """Every metric of the episode so far, as `socnav eval` computes it."""
        return self._native.metrics()

    def save_recording(self, path) -> None:
        """Writes the episode so far: `.jsonl` (`socnav render` reads it) or `.mcap`."""
        self._native.save_recording(str(path))
