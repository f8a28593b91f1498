"""A Stable-Baselines3 PPO smoke run: a few thousand steps train without error."""

import pytest

sb3 = pytest.importorskip("stable_baselines3")

import socnav  # noqa: E402
from stable_baselines3.common.logger import Logger  # noqa: E402

from conftest import CROWDNAV  # noqa: E402


def test_ppo_trains_a_few_thousand_steps():
    env = socnav.SocNavEnv(CROWDNAV, seed=0)
    model = sb3.PPO("MultiInputPolicy", env, n_steps=512, batch_size=128, n_epochs=2, seed=0, device="cpu")
    # A logger that writes nowhere: SB3's default makes a folder SB3-<time> in /tmp on every learn().
    model.set_logger(Logger(folder=None, output_formats=[]))
    model.learn(total_timesteps=2048)
    obs, _ = env.reset(seed=100)
    action, _ = model.predict(obs, deterministic=True)
    assert env.action_space.contains(action.astype(env.action_space.dtype))
