"""`SB3VecEnv`: socnav's batched environments as a Stable-Baselines3 `VecEnv`, so SB3's
algorithms step n environments in Rust threads in one call, with SB3's own auto-reset (an
episode that ends is reset in the same step; its last observation is in
`info["terminal_observation"]`, a time-out flagged `info["TimeLimit.truncated"]`, and the
episode's metrics in `info["metrics"]`).

Step for step it equals `DummyVecEnv` over n `SocNavEnv`s seeded alike (`python/tests`).
Needs stable-baselines3 (`pip install ./python[rl]`).

    from socnav.sb3 import SB3VecEnv
    env = SB3VecEnv(8, "configs/scenarios/crowdnav_circle_crossing.toml", observation="crowdnav")
    model = PPO("MlpPolicy", env)
"""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv as _SB3VecEnv

from .vector import VecEnv


def _take(obs, i):
    if isinstance(obs, dict):
        return {k: v[i].copy() for k, v in obs.items()}
    return obs[i].copy()


class SB3VecEnv(_SB3VecEnv):
    """n socnav environments (the keyword arguments of `socnav.VecEnv`) for Stable-Baselines3."""

    def __init__(self, n: int, scenario, **kwargs):
        self._venv = VecEnv(n, scenario, **kwargs)
        self.render_mode = None
        super().__init__(n, self._venv.single_observation_space, self._venv.single_action_space)
        self._actions = None

    def reset(self):
        obs, _ = self._venv.reset(seed=list(self._seeds))
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        obs, rewards, terminated, truncated, _ = self._venv.step(self._actions)
        done = terminated | truncated
        infos = [{} for _ in range(self.num_envs)]
        if done.any():
            for i in np.flatnonzero(done):
                infos[i]["terminal_observation"] = _take(obs, i)
                infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
                infos[i]["metrics"] = self._venv.metrics(i)
            obs, _ = self._venv.reset_done(done)
        return obs, rewards.astype(np.float32), done, infos

    def close(self) -> None:
        pass

    def get_attr(self, attr_name, indices=None):
        return [getattr(self, attr_name, None) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name, value, indices=None) -> None:
        raise AttributeError(f"socnav's SB3VecEnv has no per-environment attribute {attr_name!r} to set")

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        raise AttributeError(f"socnav's SB3VecEnv environments live in Rust: no method {method_name!r} to call")

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._get_indices(indices)]
