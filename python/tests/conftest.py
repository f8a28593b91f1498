"""Paths into the repository, and the quiet gymnasium checker the tests share."""

import pathlib
import warnings

import gymnasium
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
CROWDNAV = REPO / "configs/scenarios/crowdnav_circle_crossing.toml"
CIRCLE = REPO / "configs/scenarios/circle_crossing.toml"
DEFAULT_PIPELINE = REPO / "configs/pipelines/default.toml"


def check(env) -> None:
    """gymnasium's env_checker, its advice (warnings about unbounded boxes) silenced."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        gymnasium.utils.env_checker.check_env(env, skip_render_check=env.render_mode is None)


@pytest.fixture
def crowdnav():
    return CROWDNAV
