"""Same seed, same episode: as `socnav run`, and from one reset to the next."""

import json

import numpy as np
import socnav

from conftest import CIRCLE, CROWDNAV, DEFAULT_PIPELINE


def frames(path):
    lines = path.read_text().splitlines()
    return [json.loads(line) for line in lines[1:]]


def test_replaying_socnav_runs_commands_gives_its_episode(tmp_path):
    run = socnav.run(DEFAULT_PIPELINE, CIRCLE, seed=5, record=tmp_path / "run.jsonl")
    theirs = frames(tmp_path / "run.jsonl")
    env = socnav.SocNavEnv(CIRCLE, terminate_on_collision=False)
    env.reset(seed=5)
    for frame in theirs[1:]:
        vx, _, omega = frame["cmd"]
        env.step([vx, omega])
    env.save_recording(tmp_path / "env.jsonl")
    ours = frames(tmp_path / "env.jsonl")
    assert len(ours) == len(theirs)
    for a, b in zip(ours, theirs):
        assert a["robot"] == b["robot"] and a["pedestrians"] == b["pedestrians"], a["t_s"]
    assert env.metrics()["success"] == run["metrics"]["success"]
    assert env.metrics()["path_length_m"] == run["metrics"]["path_length_m"]


def test_the_same_seed_gives_the_same_episode_and_seeds_follow_on():
    env = socnav.SocNavEnv(CROWDNAV, observation="crowdnav")
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(30, 2))

    def episode(seed):
        obs, info = env.reset(seed=seed)
        out = [obs.copy()]
        for a in actions:
            obs, reward, terminated, truncated, _ = env.step(a)
            out.append((obs.copy(), reward))
            if terminated or truncated:
                break
        return info["seed"], out

    s1, first = episode(9)
    s2, again = episode(9)
    assert s1 == s2 == 9
    assert all(np.array_equal(a[0], b[0]) if isinstance(a, tuple) else np.array_equal(a, b) for a, b in zip(first, again))
    # A reset without a seed continues the seeded sequence: the same on a fresh environment.
    env.reset(seed=9)
    _, info = env.reset()
    other = socnav.SocNavEnv(CROWDNAV, observation="crowdnav")
    other.reset(seed=9)
    assert other.reset()[1]["seed"] == info["seed"] != 9


def test_eval_from_python_matches_single_runs():
    orca = CROWDNAV.parent.parent / "pipelines/crowdnav_orca.toml"
    suite = socnav.eval(orca, CROWDNAV.parent.parent / "suites/crowdnav_circle.toml", episodes=2, seed=4)
    assert suite["scenario"] == ["crowdnav_circle_crossing"] * 2
    assert list(suite["seed"]) == [4, 5]
    for k, seed in enumerate(suite["seed"]):
        one = socnav.run(orca, CROWDNAV, seed=int(seed))
        for name in ("success", "path_length_m", "min_dist_to_human_m"):
            a, b = suite[name][k], one["metrics"][name]
            assert a == b or (np.isnan(a) and np.isnan(b)), name
