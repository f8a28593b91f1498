"""What `SocNavEnv` and `VecEnv` share: the native description of an environment, the
observation's parts as the Rust side describes them, their gymnasium spaces, the split of its
two flat arrays (floats, bytes) into those parts as numpy views, and episode seeds."""

from __future__ import annotations

import os

import numpy as np
from gymnasium import spaces

from . import _native

# Episode seeds drawn from an environment's generator lie in [0, 2**63 - 1).
SEED_LIMIT = 2**63 - 1


def make_spec(scenario, pipeline, agent, observation, reward, max_people, terminate_on_collision):
    """The native description of an environment (checked: a bad name is a ValueError)."""
    return _native.Spec(
        os.fspath(scenario),
        None if pipeline is None else os.fspath(pipeline),
        agent,
        observation,
        reward,
        max_people,
        terminate_on_collision,
    )


def draw_seed(rng: np.random.Generator) -> int:
    """The next episode's seed from an environment's generator (gymnasium's np_random)."""
    return int(rng.integers(0, SEED_LIMIT))


class Layout:
    """`[(name, shape, dtype)]` with dtype "float32", "uint8" or "mask"; `single_array`: the
    observation is its one part's array rather than a dictionary."""

    def __init__(self, parts, single_array: bool):
        self.parts = [(name, tuple(shape), dtype) for name, shape, dtype in parts]
        self.single_array = single_array

    def space(self) -> spaces.Space:
        """The gymnasium space of one observation."""
        made = {name: _space(shape, dtype) for name, shape, dtype in self.parts}
        if self.single_array:
            return next(iter(made.values()))
        return spaces.Dict(made)

    def split(self, floats: np.ndarray, bytes_: np.ndarray, batch: int | None = None):
        """The parts of one observation, or of `batch` stacked ones, as views of the arrays."""
        if batch is not None:
            floats = floats.reshape(batch, -1)
            bytes_ = bytes_.reshape(batch, -1)
        lead = () if batch is None else (batch,)
        out = {}
        f = b = 0
        for name, shape, dtype in self.parts:
            n = int(np.prod(shape))
            if dtype == "float32":
                part, f = floats[..., f : f + n], f + n
            else:
                part, b = bytes_[..., b : b + n], b + n
                if dtype == "mask":
                    part = part.view(np.int8)
            out[name] = part.reshape(lead + shape)
        if self.single_array:
            return next(iter(out.values()))
        return out


def _space(shape, dtype) -> spaces.Space:
    if dtype == "float32":
        return spaces.Box(-np.inf, np.inf, shape=shape, dtype=np.float32)
    if dtype == "uint8":
        return spaces.Box(0, 255, shape=shape, dtype=np.uint8)
    return spaces.MultiBinary(shape)
