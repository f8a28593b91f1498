"""`VecEnv(n)` equals gymnasium's SyncVectorEnv over n `SocNavEnv`s, auto-resets included."""

import gymnasium
import numpy as np
import pytest
import socnav

from conftest import CROWDNAV


@pytest.mark.parametrize("observation", ["tracks", "crowdnav"])
def test_vec_env_equals_sync_vector_env_of_single_envs(observation):
    n = 3
    ours = socnav.VecEnv(n, CROWDNAV, observation=observation)
    theirs = gymnasium.vector.SyncVectorEnv(
        [lambda: socnav.SocNavEnv(CROWDNAV, observation=observation) for _ in range(n)]
    )
    assert ours.single_observation_space == theirs.single_observation_space
    a, _ = ours.reset(seed=21)
    b, _ = theirs.reset(seed=21)
    same = lambda x, y: all(np.array_equal(x[k], y[k]) for k in x) if isinstance(x, dict) else np.array_equal(x, y)
    assert same(a, b)
    rng = np.random.default_rng(1)
    ended = 0
    for step in range(160):
        actions = rng.uniform(-1, 1, size=(n, 2))
        oa, ra, ta, ua, _ = ours.step(actions)
        ob, rb, tb, ub, _ = theirs.step(actions)
        assert same(oa, ob), step
        assert np.array_equal(ra, rb) and np.array_equal(ta, tb) and np.array_equal(ua, ub), step
        ended += int((ta | ua).sum())
    assert ended >= n, "the run covered auto-resets"


def test_vec_env_reports_final_metrics_and_refuses_bad_batches():
    env = socnav.VecEnv(2, CROWDNAV)
    env.reset(seed=1)
    with pytest.raises(ValueError):
        env.step(np.zeros((3, 2)))
    while True:
        _, _, terminated, truncated, info = env.step(np.zeros((2, 2)))
        if (terminated | truncated).any():
            assert "metrics" in info and info["_metrics"].any()
            done = np.flatnonzero(terminated | truncated)
            assert not np.isnan(info["metrics"]["path_length_m"][done]).any()
            break
