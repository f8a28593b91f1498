"""socnav from Python: the crowd simulator as a Gymnasium environment (`SocNavEnv`, `VecEnv`)
and the command line's results (`run`, `eval`), all running in socnav's Rust core.

    import socnav, gymnasium
    env = socnav.SocNavEnv("configs/scenarios/crowdnav_circle_crossing.toml")
    obs, info = env.reset(seed=1)
"""

from __future__ import annotations

import glob
import importlib.util
import json
import os


def _point_at_onnxruntime() -> None:
    """The learned plugins load ONNX Runtime from ORT_DYLIB_PATH; when it is unset and this
    Python has the `onnxruntime` wheel, point it there (without importing it)."""
    if os.environ.get("ORT_DYLIB_PATH"):
        return
    spec = importlib.util.find_spec("onnxruntime")
    if spec is None or not spec.submodule_search_locations:
        return
    for folder in spec.submodule_search_locations:
        found = sorted(glob.glob(os.path.join(folder, "capi", "libonnxruntime.so*")))
        if found:
            os.environ["ORT_DYLIB_PATH"] = found[0]
            return


_point_at_onnxruntime()

from . import _native  # noqa: E402
from .env import SocNavEnv  # noqa: E402
from .vector import VecEnv  # noqa: E402

METRIC_NAMES = tuple(_native.METRIC_NAMES)


def run(pipeline, scenario, seed: int = 1, record=None) -> dict:
    """One episode, as `socnav run PIPELINE SCENARIO --seed SEED [--record FILE]`:
    `{"scenario", "pipeline", "seed", "ticks", "faults", "metrics"}`."""
    return _native.run(os.fspath(pipeline), os.fspath(scenario), seed, None if record is None else os.fspath(record))


def eval(pipeline, suite, episodes: int | None = None, seed: int = 1) -> dict:  # noqa: A001
    """A suite, as `socnav eval PIPELINE --suite SUITE`: a dictionary of arrays, one entry per
    episode: "scenario" (names), "seed", "faults" and every metric of `METRIC_NAMES`."""
    return _native.eval(os.fspath(pipeline), os.fspath(suite), episodes, seed)


def read_recording(path) -> dict:
    """A recording written by `socnav run --record`, `socnav eval --record-dir` or
    `SocNavEnv.record` (`.mcap`, else JSON Lines): `{"header": {...}, "frames": [...]}`, each
    frame as JSON Lines writes it (`t_s`, `robot`, `cmd`, `pedestrians`, and `stages` with the
    forecasts, plan and scan when kept), whatever compact form the MCAP holds it in."""
    return json.loads(_native.read_recording(os.fspath(path)))


# `gymnasium.utils.env_checker.check_env(env)`, the check this package's README and tests use,
# works after `import socnav, gymnasium`: gymnasium does not import its checker by itself.
import gymnasium.utils.env_checker  # noqa: E402,F401

try:
    import gymnasium as _gymnasium

    _gymnasium.register(id="socnav/SocNav-v0", entry_point="socnav.env:SocNavEnv")
except Exception:  # already registered (a reload)
    pass

__all__ = ["SocNavEnv", "VecEnv", "run", "eval", "METRIC_NAMES"]
