"""`SB3VecEnv` equals SB3's `DummyVecEnv` over `SocNavEnv`s step for step, and PPO trains on it."""

import numpy as np
import pytest

sb3 = pytest.importorskip("stable_baselines3")

import socnav  # noqa: E402
from socnav.sb3 import SB3VecEnv  # noqa: E402
from stable_baselines3.common.logger import Logger  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv  # noqa: E402

from conftest import CROWDNAV  # noqa: E402


@pytest.mark.parametrize("observation", ["crowdnav", "tracks"])
def test_sb3_vec_env_equals_dummy_vec_env(observation):
    n = 3
    ours = SB3VecEnv(n, CROWDNAV, observation=observation)
    theirs = DummyVecEnv([lambda: socnav.SocNavEnv(CROWDNAV, observation=observation) for _ in range(n)])
    ours.seed(7)
    theirs.seed(7)
    same = lambda a, b: all(np.array_equal(a[k], b[k]) for k in a) if isinstance(a, dict) else np.array_equal(a, b)
    assert same(ours.reset(), theirs.reset())
    rng = np.random.default_rng(3)
    ended = 0
    for step in range(160):
        actions = rng.uniform(-1, 1, size=(n, 2))
        oa, ra, da, ia = ours.step(actions)
        ob, rb, db, ib = theirs.step(actions)
        assert same(oa, ob) and np.array_equal(ra, rb) and np.array_equal(da, db), step
        for i in np.flatnonzero(da):
            assert same(ia[i]["terminal_observation"], ib[i]["terminal_observation"])
            assert ia[i]["TimeLimit.truncated"] == ib[i].get("TimeLimit.truncated", False)
            assert "success" in ia[i]["metrics"]
        ended += int(da.sum())
    assert ended >= n


def test_ppo_trains_on_sb3_vec_env():
    env = SB3VecEnv(4, CROWDNAV, observation="crowdnav")
    model = sb3.PPO("MlpPolicy", env, n_steps=128, batch_size=128, n_epochs=1, seed=0, device="cpu")
    # A logger that writes nowhere: SB3's default makes a folder SB3-<time> in /tmp on every learn().
    model.set_logger(Logger(folder=None, output_formats=[]))
    model.learn(total_timesteps=1024)
