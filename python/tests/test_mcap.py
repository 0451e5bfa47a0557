"""`safetrack run --mcap` read by the robotics ecosystem's own readers: the PyPI packages
`mcap` and `mcap-ros2-support` decode every topic of `log.mcap` with no code of ours
(CDR messages, `ros2msg` schemas), and `/joint_states` and `/contacts` agree with
`log.csv` sample for sample. A run killed with kill -9 leaves no `log.mcap`, only a
`log.mcap.partial` in its staging folder that a streaming reader reads up to the cut."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import time
from collections import Counter, defaultdict
from pathlib import Path

import pytest

from conftest import run_cli

mcap_reader = pytest.importorskip("mcap.reader")
mcap_ros2_decoder = pytest.importorskip("mcap_ros2.decoder")

PER_TICK = [
    "/joint_states",
    "/joint_states_desired",
    "/tf",
    "/obstacles",
    "/safetrack/s",
    "/safetrack/fs",
    "/safetrack/normal_force",
    "/safetrack/tau_ext_norm",
    "/safetrack/tau_low",
    "/safetrack/tau_stop",
]


@pytest.fixture(scope="module")
def run_dir(cli, tmp_path_factory) -> Path:
    """The seed for 2.5 s: the hand reaches the wall at 1.45 s, so /contacts has data."""
    out = tmp_path_factory.mktemp("mcap") / "run"
    res = run_cli(cli, "run", "--mcap", "--set", "simulation.duration=2.5", "--out", str(out))
    assert res.returncode == 0, res.stderr
    return out


def read_csv(path: Path) -> list[dict[str, float]]:
    with open(path, newline="") as f:
        return [
            {k: float(v) if v else float("nan") for k, v in row.items()}
            for row in csv.DictReader(f)
        ]


def decoded(path: Path):
    with open(path, "rb") as f:
        reader = mcap_reader.make_reader(
            f, decoder_factories=[mcap_ros2_decoder.DecoderFactory()]
        )
        for schema, channel, message, msg in reader.iter_decoded_messages():
            yield schema, channel, message, msg


def test_every_topic_decodes_with_the_ros2_readers(run_dir):
    rows = read_csv(run_dir / "log.csv")
    counts: Counter[str] = Counter()
    schemas = {}
    for schema, channel, message, msg in decoded(run_dir / "log.mcap"):
        counts[channel.topic] += 1
        schemas[channel.topic] = (schema.name, schema.encoding, channel.message_encoding)
        assert message.log_time == message.publish_time
    for topic in PER_TICK:
        assert counts[topic] == len(rows), (topic, counts)
    assert counts["/robot_description"] == 1
    assert counts["/contacts"] > 100
    assert schemas["/joint_states"] == ("sensor_msgs/msg/JointState", "ros2msg", "cdr")
    assert schemas["/tf"][0] == "tf2_msgs/msg/TFMessage"
    assert schemas["/obstacles"][0] == "visualization_msgs/msg/MarkerArray"
    assert schemas["/contacts"][0] == "geometry_msgs/msg/WrenchStamped"


def test_the_metadata_states_the_time_base_and_the_scenario(run_dir):
    with open(run_dir / "log.mcap", "rb") as f:
        meta = {m.name: m.metadata for m in mcap_reader.make_reader(f).iter_metadata()}
    assert "simulation time from t = 0" in meta["safetrack"]["time"]
    assert "[trajectory]" in meta["safetrack"]["scenario_toml"]
    assert meta["safetrack"]["safetrack_version"]


def test_joint_states_and_contacts_match_log_csv(run_dir):
    rows = read_csv(run_dir / "log.csv")
    joints = [c[2:] for c in rows[0] if c.startswith("q_") and not c.startswith("q_des")]
    states = []
    desired = []
    force = defaultdict(lambda: [0.0, 0.0, 0.0])
    frames = set()
    tf_children = None
    for _, channel, message, msg in decoded(run_dir / "log.mcap"):
        stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec if hasattr(msg, "header") else None
        if channel.topic == "/joint_states":
            assert stamp == message.log_time
            assert list(msg.name) == joints
            states.append(msg)
        elif channel.topic == "/joint_states_desired":
            desired.append(msg)
        elif channel.topic == "/contacts":
            f = msg.wrench.force
            acc = force[message.log_time]
            acc[0] += f.x
            acc[1] += f.y
            acc[2] += f.z
            frames.add(msg.header.frame_id)
        elif channel.topic == "/tf" and tf_children is None:
            tf_children = {t.child_frame_id for t in msg.transforms}
            assert {t.header.frame_id for t in msg.transforms} == {"world"}
    assert len(states) == len(rows)
    assert "right_hand" in tf_children
    assert frames == {"right_hand"}  # the seed's one contact: the hand sphere on the wall
    for row, js, jd in zip(rows, states, desired):
        ns = round(row["t"] * 1e9)
        assert js.header.stamp.sec * 10**9 + js.header.stamp.nanosec == ns
        for k, j in enumerate(joints):
            # log.csv prints the shortest text that reads back to the same f64: exact.
            assert js.position[k] == row[f"q_{j}"]
            assert js.effort[k] == row[f"u_{j}"]
            assert jd.position[k] == row[f"q_des_{j}"]
            assert jd.velocity[k] == row[f"qdot_des_{j}"]
        assert len(js.velocity) == len(joints)
        f = force.get(ns, [0.0, 0.0, 0.0])
        for axis, v in zip("xyz", f):
            assert v == pytest.approx(row[f"force_{axis}"], abs=1e-9), (row["t"], axis)
        assert (ns in force) == (row["normal_force"] > 0.0)


def test_a_killed_run_leaves_no_log_mcap_and_a_partial_file_that_streams(cli, tmp_path):
    from mcap.exceptions import McapError
    from mcap.records import Message
    from mcap.stream_reader import StreamReader

    out = tmp_path / "run"
    proc = subprocess.Popen(
        [str(cli), "run", "--quiet", "--mcap", "--set", "simulation.duration=600", "--out", str(out)],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    try:
        partial = None
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            found = list(tmp_path.rglob("log.mcap.partial"))
            # A few chunks (about 1 MiB of messages each, zstd about a fifth of it).
            if found and found[0].stat().st_size > 1_000_000:
                partial = found[0]
                break
            time.sleep(0.2)
        assert partial is not None, "no log.mcap.partial grew"
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    assert not list(tmp_path.rglob("log.mcap")), "a killed run leaves no log.mcap"
    decoder = mcap_ros2_decoder.DecoderFactory()
    schemas, channels = {}, {}
    decoded_count = 0
    last = -1
    with open(partial, "rb") as f:
        try:
            for record in StreamReader(f).records:
                kind = type(record).__name__
                if kind == "Schema":
                    schemas[record.id] = record
                elif kind == "Channel":
                    channels[record.id] = record
                elif isinstance(record, Message):
                    ch = channels[record.channel_id]
                    schema = schemas[ch.schema_id]
                    decode = decoder.decoder_for(ch.message_encoding, schema)
                    decode(record.data)
                    assert record.log_time >= last
                    last = record.log_time
                    decoded_count += 1
        except (McapError, EOFError):
            pass  # the cut: every message before it was read
    assert decoded_count > 10_000, decoded_count
