"""Bad input is a clear Python exception, never a crash, and loses nothing."""

import numpy as np
import pytest
import socnav

from conftest import CIRCLE, CROWDNAV, DEFAULT_PIPELINE


def test_unknown_names_and_missing_files():
    with pytest.raises(ValueError, match="observation"):
        socnav.SocNavEnv(CROWDNAV, observation="lidar")
    with pytest.raises(ValueError, match="agent"):
        socnav.SocNavEnv(CROWDNAV, agent="perception", pipeline=DEFAULT_PIPELINE)
    with pytest.raises(ValueError, match="give pipeline"):
        socnav.SocNavEnv(CROWDNAV, agent="social")
    # CrowdNav's scenario gives the robot no map image (`[map] image_cells = 0`).
    with pytest.raises(ValueError, match="image_cells = 0"):
        socnav.SocNavEnv(CROWDNAV, observation="image")
    with pytest.raises(FileNotFoundError):
        socnav.SocNavEnv(CROWDNAV.with_name("no-such.toml"))
    with pytest.raises(FileNotFoundError):
        socnav.run(DEFAULT_PIPELINE.with_name("no-such.toml"), CIRCLE)


def test_bad_actions_and_calls_out_of_order():
    env = socnav.SocNavEnv(CROWDNAV)
    with pytest.raises(RuntimeError, match="reset"):
        env.step([0.0, 0.0])
    obs, _ = env.reset(seed=1)
    with pytest.raises(ValueError, match="finite"):
        env.step([np.nan, 0.0])
    with pytest.raises(ValueError, match="2 values"):
        env.step([0.0, 0.0, 0.0])
    # Nothing was lost: the episode is where it was and goes on.
    obs2, *_ = env.step([0.0, 0.0])
    assert obs2["robot"].shape == obs["robot"].shape
