"""PPO on CrowdNav's circle crossing, socnav stepping the crowd (the README's example).

    .venv/bin/python python/examples/ppo_crowdnav.py [--steps 20000]
"""

import argparse

import socnav
from socnav.sb3 import SB3VecEnv
from stable_baselines3 import PPO
from stable_baselines3.common.logger import Logger

parser = argparse.ArgumentParser()
parser.add_argument("--steps", type=int, default=20_000)
args = parser.parse_args()

scenario = "configs/scenarios/crowdnav_circle_crossing.toml"
env = SB3VecEnv(4, scenario, observation="crowdnav")
env.seed(0)
model = PPO("MlpPolicy", env, n_steps=256, batch_size=256, seed=0, device="cpu", verbose=0)
model.set_logger(Logger(folder=None, output_formats=[]))  # SB3's default leaves a folder in /tmp
model.learn(total_timesteps=args.steps, progress_bar=False)
test = socnav.VecEnv(8, scenario, observation="crowdnav")
obs, _ = test.reset(seed=1000)
done_metrics = []
while len(done_metrics) < 40:
    obs, _, terminated, truncated, info = test.step(model.predict(obs, deterministic=True)[0])
    if "metrics" in info:
        done_metrics += [info["metrics"]["success"][i] for i in info["_metrics"].nonzero()[0]]
print(f"PPO after {args.steps} steps: success {sum(done_metrics) / len(done_metrics):.2f} over {len(done_metrics)} test episodes (seeds from 1000)")
