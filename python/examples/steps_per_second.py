"""Environment steps per second on CrowdNav's circle crossing (5 ORCA humans, 0.25 s steps,
random holonomic actions, episodes reset when they end): socnav's `SocNavEnv`, its
`VecEnv(8)`, and — with `--crowdnav DIR`, a CrowdNav checkout whose `rvo2` (Python-RVO2) this
Python imports — CrowdNav's own `CrowdSim.step` on its `env.config`, the same scenario.

Rounds are interleaved (socnav, socnav VecEnv, CrowdNav, then again) and the median of each
is printed, so a busy machine slows every contender alike.

    .venv/bin/python python/examples/steps_per_second.py [--crowdnav DIR] [--steps 4000] [--rounds 3]
"""

from __future__ import annotations

import argparse
import configparser
import os
import pathlib
import statistics
import sys
import time

import numpy as np
import socnav

REPO = pathlib.Path(__file__).resolve().parents[2]
SCENARIO = REPO / "configs/scenarios/crowdnav_circle_crossing.toml"


def time_single(steps: int, observation: str) -> float:
    env = socnav.SocNavEnv(SCENARIO, observation=observation)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(steps, 2))
    env.reset(seed=1)
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def time_vector(steps: int, n: int, observation: str) -> float:
    env = socnav.VecEnv(n, SCENARIO, observation=observation)
    rng = np.random.default_rng(0)
    calls = steps // n
    actions = rng.uniform(-1, 1, size=(calls, n, 2))
    env.reset(seed=1)
    start = time.perf_counter()
    for a in actions:
        env.step(a)
    return calls * n / (time.perf_counter() - start)


def crowdnav_stepper(folder: pathlib.Path):
    sys.path.insert(0, str(folder))
    from crowd_sim.envs.crowd_sim import CrowdSim
    from crowd_sim.envs.policy.orca import ORCA
    from crowd_sim.envs.utils.action import ActionXY
    from crowd_sim.envs.utils.robot import Robot

    config = configparser.RawConfigParser()
    config.read(folder / "crowd_nav/configs/env.config")

    def run(steps: int) -> float:
        env = CrowdSim()
        env.configure(config)
        robot = Robot(config, "robot")
        robot.set_policy(ORCA())  # only for its kinematics (holonomic); the actions are ours
        env.set_robot(robot)
        rng = np.random.default_rng(0)
        actions = rng.uniform(-1, 1, size=(steps, 2))
        env.reset("test")
        start = time.perf_counter()
        for vx, vy in actions:
            _, _, done, _ = env.step(ActionXY(vx, vy))
            if done:
                env.reset("test")
        return steps / (time.perf_counter() - start)

    return run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--crowdnav", type=pathlib.Path, help="a CrowdNav checkout (needs rvo2 importable)")
    parser.add_argument("--steps", type=int, default=4000)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    contenders = {
        "socnav SocNavEnv (crowdnav observation)": lambda: time_single(args.steps, "crowdnav"),
        "socnav SocNavEnv (tracks observation)": lambda: time_single(args.steps, "tracks"),
        "socnav VecEnv(8) (crowdnav observation)": lambda: time_vector(args.steps, 8, "crowdnav"),
    }
    if args.crowdnav:
        contenders["CrowdNav CrowdSim.step (Python-RVO2)"] = lambda run=crowdnav_stepper(args.crowdnav): run(max(args.steps // 10, 200))
    results = {name: [] for name in contenders}
    for _ in range(args.rounds):
        for name, measure in contenders.items():
            results[name].append(measure())
    print(f"{os.cpu_count()} CPUs; medians of {args.rounds} interleaved rounds, environment steps per second")
    baseline = statistics.median(results.get("CrowdNav CrowdSim.step (Python-RVO2)", [float("nan")]))
    for name, values in results.items():
        m = statistics.median(values)
        ratio = f"  {m / baseline:6.1f}× CrowdNav" if baseline == baseline else ""
        print(f"{name:45s} {m:12,.0f}{ratio}")


if __name__ == "__main__":
    main()
