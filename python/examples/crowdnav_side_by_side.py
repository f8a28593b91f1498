"""CrowdNav's own ORCA baseline (`crowd_nav/test.py --policy orca --phase test`: 500 test
episodes of its circle crossing) beside socnav's (`configs/pipelines/crowdnav_orca.toml` on
`configs/suites/crowdnav_circle.toml`), in one run, one core each (RAYON_NUM_THREADS=1):
outcomes and wall time, rounds interleaved, medians.

socnav runs as the Python package's `socnav.eval` (in this process) when it is importable, and
with `--socnav BIN` also as the command `BIN eval ... --threads 1` (a process per round, its
start and its output files timed with it, as a user runs it). Run the whole script under
`taskset -c 0` for one core.

Needs a CrowdNav checkout (vita-epfl/CrowdNav) and its `rvo2` (Python-RVO2) importable by this
Python; CrowdNav's torch-based policies are not imported. The two draw their episodes from
different random generators, so outcomes agree as rates over 500 episodes, not episode by
episode.

    python python/examples/crowdnav_side_by_side.py --crowdnav DIR [--episodes 500] [--rounds 3]
        [--socnav target/release/socnav]
"""

from __future__ import annotations

import argparse
import configparser
import os
import pathlib
import csv
import statistics
import subprocess
import sys
import tempfile
import time

os.environ.setdefault("RAYON_NUM_THREADS", "1")

import numpy as np  # noqa: E402

try:
    import socnav  # noqa: E402
except ImportError:  # the command alone (--socnav) is timed
    socnav = None

REPO = pathlib.Path(__file__).resolve().parents[2]


def crowdnav_runner(folder: pathlib.Path, episodes: int):
    sys.path.insert(0, str(folder))
    from crowd_sim.envs.crowd_sim import CrowdSim
    from crowd_sim.envs.policy.orca import ORCA
    from crowd_sim.envs.utils.info import Collision, ReachGoal, Timeout
    from crowd_sim.envs.utils.robot import Robot

    config = configparser.RawConfigParser()
    config.read(folder / "crowd_nav/configs/env.config")

    def run() -> dict:
        env = CrowdSim()
        env.configure(config)
        robot = Robot(config, "robot")
        policy = ORCA()
        policy.set_phase("test")
        robot.set_policy(policy)
        env.set_robot(robot)
        policy.safety_space = 0  # as test.py sets it
        outcomes = {"success": 0, "collision": 0, "timeout": 0}
        nav_times = []
        start = time.perf_counter()
        for _ in range(episodes):
            ob = env.reset("test")
            done = False
            while not done:
                ob, _, done, info = env.step(robot.act(ob))
            if isinstance(info, ReachGoal):
                outcomes["success"] += 1
                nav_times.append(env.global_time)
            elif isinstance(info, Collision):
                outcomes["collision"] += 1
            elif isinstance(info, Timeout):
                outcomes["timeout"] += 1
        seconds = time.perf_counter() - start
        rates = {k: v / episodes for k, v in outcomes.items()}
        return {**rates, "nav_time_s": float(np.mean(nav_times)) if nav_times else float("nan"), "seconds": seconds}

    return run


def socnav_runner(episodes: int):
    pipeline = REPO / "configs/pipelines/crowdnav_orca.toml"
    suite = REPO / "configs/suites/crowdnav_circle.toml"

    def run() -> dict:
        start = time.perf_counter()
        r = socnav.eval(pipeline, suite, episodes=episodes, seed=1)
        seconds = time.perf_counter() - start
        success = r["success"]
        times = r["time_to_goal_s"][success > 0.5]
        return {
            "success": float(success.mean()),
            "collision": float((r["human_collision"] > 0).mean()),
            "timeout": float(r["timeout"].mean()),
            "nav_time_s": float(times.mean()) if len(times) else float("nan"),
            "seconds": seconds,
        }

    return run


def socnav_command_runner(binary: pathlib.Path, episodes: int):
    """`socnav eval` as a process; outcomes read back from its `episodes.csv`."""
    pipeline = REPO / "configs/pipelines/crowdnav_orca.toml"
    suite = REPO / "configs/suites/crowdnav_circle.toml"

    def run() -> dict:
        with tempfile.TemporaryDirectory() as out:
            command = [str(binary), "eval", str(pipeline), "--suite", str(suite), "--threads", "1"]
            command += ["--episodes", str(episodes), "--out", out]
            start = time.perf_counter()
            done = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            seconds = time.perf_counter() - start
            if done.returncode != 0:
                sys.exit(f"{' '.join(command)} failed ({done.returncode}):\n{done.stderr}")
            with open(pathlib.Path(out) / "episodes.csv", newline="") as f:
                rows = list(csv.DictReader(f))
        success = [float(r["success"]) > 0.5 for r in rows]
        times = [float(r["time_to_goal_s"]) for r, s in zip(rows, success) if s]
        return {
            "success": sum(success) / len(rows),
            "collision": sum(float(r["human_collision"]) > 0 for r in rows) / len(rows),
            "timeout": sum(float(r["timeout"]) for r in rows) / len(rows),
            "nav_time_s": statistics.fmean(times) if times else float("nan"),
            "seconds": seconds,
        }

    return run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--crowdnav", type=pathlib.Path, required=True)
    parser.add_argument("--episodes", type=int, default=500)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--socnav", type=pathlib.Path, help="also time this socnav binary's `eval` as a process")
    args = parser.parse_args()
    runners = {"CrowdNav (Python, Python-RVO2)": crowdnav_runner(args.crowdnav, args.episodes)}
    if socnav is not None:
        runners["socnav (Python package)"] = socnav_runner(args.episodes)
    if args.socnav is not None:
        runners["socnav eval (command)"] = socnav_command_runner(args.socnav, args.episodes)
    if len(runners) == 1:
        parser.error("socnav is not importable here: pass --socnav BIN to time the command")
    results = {name: [] for name in runners}
    for _ in range(args.rounds):
        for name, run in runners.items():
            results[name].append(run())
    print(f"{args.episodes} episodes, medians of {args.rounds} interleaved rounds, one core each")
    print(f"{'':32s} {'success':>8s} {'collision':>9s} {'timeout':>8s} {'nav time':>9s} {'wall':>9s}")
    for name, rows in results.items():
        m = {k: statistics.median(r[k] for r in rows) for k in rows[0]}
        print(f"{name:32s} {m['success']:8.3f} {m['collision']:9.3f} {m['timeout']:8.3f} {m['nav_time_s']:8.2f}s {m['seconds']:8.3f}s")
    crowdnav_s = statistics.median(r["seconds"] for r in next(iter(results.values())))
    for name, rows in list(results.items())[1:]:
        seconds = statistics.median(r["seconds"] for r in rows)
        print(f"{name}: {crowdnav_s / seconds:.1f}x CrowdNav's wall time, {args.episodes / seconds:.0f} episodes/s")


if __name__ == "__main__":
    main()
