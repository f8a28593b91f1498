"""PySocialForce's social-force step beside socnav's (`socnav bench --sim`, the `sfm` rows), in
one run on one core: the same scene — `n` people on a circle walking to the opposite point,
inside a square room of four walls 1 m outside the circle — timed per step, rounds
interleaved, medians.

PySocialForce (`pip install pysocialforce==1.1.2`, with its numba) runs its own model: the
Helbing–Molnár pedestrian force plus its group forces and walls sampled as points, so the
figure compares what each costs to move a crowd, not two identical force laws. Its numba code
is compiled by a warm-up before timing.

    python python/examples/pysocialforce_side_by_side.py [--socnav target/release/socnav]
        [--people 5,20,50] [--steps 400] [--rounds 3]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import shutil
import statistics
import subprocess
import tempfile
import time

REPO = pathlib.Path(__file__).resolve().parents[2]


def circle_scene(n: int):
    """The bench's scene: radius max(0.3 n, 4) m, people evenly spaced, walls 1 m outside."""
    import numpy as np

    radius = max(0.3 * n, 4.0)
    state = []
    for k in range(n):
        a = 2.0 * math.pi * k / n
        x, y = radius * math.cos(a), radius * math.sin(a)
        state.append([x, y, 0.0, 0.0, -x, -y])
    h = radius + 1.0
    # PySocialForce's walls: (x_min, x_max, y_min, y_max) line segments.
    walls = [[-h, h, -h, -h], [h, h, -h, h], [-h, h, h, h], [-h, -h, -h, h]]
    return np.array(state), walls


def pysocialforce_step_us(n: int, steps: int) -> float:
    """Median µs of one PySocialForce step at `n` people."""
    import pysocialforce as psf

    state, walls = circle_scene(n)
    sim = psf.Simulator(state, groups=[[k] for k in range(n)], obstacles=walls)
    sim.step(5)  # numba compiles here
    times = []
    for _ in range(steps):
        t0 = time.perf_counter()
        sim.step(1)
        times.append((time.perf_counter() - t0) * 1e6)
    return statistics.median(times)


def socnav_step_us(binary: str, people: list[int], steps: int) -> dict[int, float]:
    """socnav's SFM crowd step, median µs, per crowd size (`socnav bench --sim --json`)."""
    out = subprocess.run(
        [binary, "bench", "--sim", "--json", "--ticks", str(steps), "--pedestrians", ",".join(map(str, people))],
        cwd=REPO,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    rows = json.loads(out)
    return {r["pedestrians"]: r["crowd_p50_us"] for r in rows if r["model"] == "sfm"}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--socnav", default=shutil.which("socnav") or str(REPO / "target/release/socnav"))
    ap.add_argument("--people", default="5,20,50")
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    people = [int(p) for p in args.people.split(",")]
    # PySocialForce's logger writes `file.log` into the working directory: not the checkout.
    os.chdir(tempfile.mkdtemp(prefix="pysocialforce-"))
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})  # one core, for both (the child inherits it)
    theirs: dict[int, list[float]] = {n: [] for n in people}
    ours: dict[int, list[float]] = {n: [] for n in people}
    for _ in range(args.rounds):
        for n in people:
            theirs[n].append(pysocialforce_step_us(n, args.steps))
        for n, us in socnav_step_us(args.socnav, people, max(args.steps, 2000)).items():
            ours[n].append(us)
    print("people  PySocialForce step [µs]  socnav SFM crowd step [µs]  ratio")
    for n in people:
        a, b = statistics.median(theirs[n]), statistics.median(ours[n])
        print(f"{n:6d}  {a:23.1f}  {b:26.1f}  {a / b:5.0f}×")


if __name__ == "__main__":
    main()
