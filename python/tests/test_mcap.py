"""A recording written as MCAP reads back with Python's `mcap` reader (the one Foxglove users
script with): Foxglove's schema names, message counts, monotonic timestamps, the stages'
outputs at every tick, and a channel for every topic the layout file names. The lossless
`/socnav/frame` channel is CBOR (MCAP's well-known `cbor` encoding), read with `cbor2`, and
`socnav.read_recording` gives the recording back as JSON Lines holds it."""

import json
from collections import Counter

import pytest
import socnav

from conftest import CIRCLE, REPO

reader = pytest.importorskip("mcap.reader")
cbor2 = pytest.importorskip("cbor2")

DECODE = {"json": json.loads, "cbor": cbor2.loads}


def read(path):
    counts, schemas, times, frames = Counter(), {}, {}, []
    with open(path, "rb") as f:
        for schema, channel, message in reader.make_reader(f).iter_messages():
            counts[channel.topic] += 1
            schemas[channel.topic] = schema.name if schema else ""
            assert message.log_time >= times.get(channel.topic, 0), channel.topic
            times[channel.topic] = message.log_time
            decoded = DECODE[channel.message_encoding](message.data)
            if channel.topic == "/socnav/frame":
                frames.append(decoded)
    return counts, schemas, frames


def test_a_lidar_pipelines_recording_reads_back_with_foxglove_schemas(tmp_path):
    path = tmp_path / "x.mcap"
    socnav.run(REPO / "configs/pipelines/lidar_dwa.toml", CIRCLE, seed=1, record=path)
    counts, schemas, frame_messages = read(path)
    frames = counts["/socnav/frame"]
    assert frames > 10
    # The lossless frames, as CBOR: the simulation time (in ns on the log), the robot, the
    # people (packed as arrays: id, x, y, vx, vy, radius, whether they see the robot).
    first = frame_messages[1]
    assert first["t_s"] > 0 and {"x", "y", "theta"} <= first["robot"].keys()
    assert all(len(p) == 7 for p in first["pedestrians_packed"])
    # socnav.read_recording gives them back as JSON Lines writes them, stages included.
    rec = socnav.read_recording(path)
    assert len(rec["frames"]) == frames and rec["header"]["pipeline"] == "lidar_dwa"
    second = rec["frames"][1]
    assert second["t_s"] == first["t_s"]
    assert all({"id", "x", "y", "radius_m"} <= p.keys() for p in second["pedestrians"])
    # Once the lidar tracks someone: their forecast, the plan and the scan, every point whole.
    ticked = [f["stages"] for f in rec["frames"] if f.get("stages", {}).get("forecast")]
    assert len(ticked) > frames // 2
    for stages in ticked:
        assert all(len(point) == 4 for f in stages["forecast"] for point in f["points"])
        assert stages["plan"] and stages["scan"]["ranges_m"]
    for topic, schema in [
        ("/scene", "foxglove.SceneUpdate"),
        ("/tf", "foxglove.FrameTransforms"),
        ("/forecast", "foxglove.SceneUpdate"),
        ("/plan", "foxglove.SceneUpdate"),
        ("/scan", "foxglove.LaserScan"),
        ("/robot/path", "foxglove.PosesInFrame"),
    ]:
        assert schemas[topic] == schema, topic
    assert counts["/scene"] == counts["/tf"] == frames
    # The pipeline ticks every step of this scenario (10 Hz at 0.1 s), the last frame excepted.
    assert counts["/forecast"] == counts["/plan"] == counts["/scan"] == frames - 1
    assert any(t.startswith("/person/") for t in counts)


def test_the_foxglove_layout_names_only_topics_a_recording_has(tmp_path):
    path = tmp_path / "x.mcap"
    socnav.run(REPO / "configs/pipelines/default.toml", CIRCLE, seed=2, record=path)
    with open(path, "rb") as f:
        channels = {c.topic for c in reader.make_reader(f).get_summary().channels.values()}
    layout = json.loads((REPO / "docs/foxglove/socnav-layout.json").read_text())
    topics = set()
    for config in layout["configById"].values():
        topics.update(config.get("topics", {}))
        for series in config.get("paths", []):
            topics.add(series["value"].split(".")[0])
        if "topicPath" in config:
            topics.add(config["topicPath"].split(".")[0])
    assert topics, "the layout names topics"
    missing = {t for t in topics if t not in channels}
    assert not missing, missing


def test_read_recording_refuses_a_missing_or_foreign_file_by_name(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.mcap"):
        socnav.read_recording(tmp_path / "nope.mcap")
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"not an mcap")
    with pytest.raises(ValueError, match="bad.mcap"):
        socnav.read_recording(bad)
