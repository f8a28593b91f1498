"""gymnasium's own checker passes for every observation type and every agent role."""

import numpy as np
import pytest
import socnav

from conftest import CIRCLE, CROWDNAV, DEFAULT_PIPELINE, check


@pytest.mark.parametrize("observation", ["tracks", "crowdnav", "image", "scan"])
def test_check_env_passes_for_each_observation(observation):
    # CrowdNav's scenario gives the robot no map image; the circle crossing has one.
    scenario = CIRCLE if observation == "image" else CROWDNAV
    env = socnav.SocNavEnv(scenario, observation=observation)
    check(env)
    obs, _ = env.reset(seed=3)
    assert env.observation_space.contains(obs)


@pytest.mark.parametrize("agent", ["social", "kinematic"])
def test_check_env_passes_with_the_agent_inside_a_pipeline(agent):
    env = socnav.SocNavEnv(CIRCLE, pipeline=DEFAULT_PIPELINE, agent=agent, reward="social", render_mode="rgb_array")
    check(env)
    env.reset(seed=1)
    frame = env.render()
    assert frame.shape == (480, 480, 3) and frame.dtype == np.uint8
    assert (frame != 255).any()


def test_spaces_follow_the_scenario_and_the_role():
    env = socnav.SocNavEnv(CROWDNAV)
    assert env.action_names == ("vx_mps", "vy_mps")
    assert np.allclose(env.action_space.low, -1.0) and np.allclose(env.action_space.high, 1.0)
    assert env.step_s == 0.25 and env.max_episode_steps == 96
    assert set(env.observation_space.spaces) == {"robot", "people", "mask"}
    social = socnav.SocNavEnv(CIRCLE, pipeline=DEFAULT_PIPELINE)
    assert social.action_names == ("subgoal_dx_m", "subgoal_dy_m")
    kinematic = socnav.SocNavEnv(CIRCLE, pipeline=DEFAULT_PIPELINE, agent="kinematic")
    assert kinematic.action_names == ("v_mps", "omega_rad_s")
    assert kinematic.observation_space["plan"].shape == (12, 2)


def test_gymnasium_make_finds_the_registered_id():
    import gymnasium

    env = gymnasium.make("socnav/SocNav-v0", scenario=str(CROWDNAV), observation="crowdnav")
    obs, _ = env.reset(seed=2)
    assert obs.shape == (10, 13)
