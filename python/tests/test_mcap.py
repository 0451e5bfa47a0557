"""`safetrack run --mcap` read by the robotics ecosystem's own readers: the PyPI packages
`mcap` and `mcap-ros2-support` decode every topic of `log.mcap` with no code of ours
(CDR messages, `ros2msg` schemas), and `/joint_states` and `/contacts` agree with
`log.csv` sample for sample. A run killed with kill -9 leaves no `log.mcap`, only a
`log.mcap.partial` in its staging folder that a streaming reader reads up to the cut."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import time
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np
import pytest

from conftest import run_cli

mcap_reader = pytest.importorskip("mcap.reader")
mcap_ros2_decoder = pytest.importorskip("mcap_ros2.decoder")

PER_TICK = [
    "/joint_states",
    "/joint_states_desired",
    "/tf",
    "/obstacles",
    "/safetrack/signals",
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
    assert counts["/tf_static"] == 1
    assert counts["/safetrack/verdicts"] == 1 + len(rows) // 10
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
    # One frame a moving body on /tf (the Sawyer's seven links), the rest on /tf_static.
    assert tf_children == {f"right_l{i}" for i in range(7)}
    assert frames == {"right_hand"}  # the seed's one contact: the hand sphere on the wall
    signals = [m for _, c, _, m in decoded(run_dir / "log.mcap") if c.topic == "/safetrack/signals"]
    for row, js, jd, sig in zip(rows, states, desired, signals):
        assert sig.s == row["s"] and sig.fs == row["fs"]
        assert sig.normal_force == row["normal_force"]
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
    # Over 1 MB of zstd chunks: some 1 500 ticks of about six messages each.
    assert decoded_count > 5_000, decoded_count


def quat_matrix(q) -> "np.ndarray":
    x, y, z, w = q.x, q.y, q.z, q.w
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def test_tf_and_tf_static_place_every_link_as_pinocchio_does(run_dir, tmp_path):
    """/tf (the moving links) composed with /tf_static (the frames fixed to them or to the
    world) gives each link's world pose; Pinocchio, from /robot_description's URDF and the
    q of /joint_states at the same tick, gives the same."""
    from pinocchio_oracle import Oracle
    import pinocchio as pin

    description = static = None
    states, tfs = {}, {}
    for _, channel, message, msg in decoded(run_dir / "log.mcap"):
        if channel.topic == "/robot_description":
            description = msg.data
        elif channel.topic == "/tf_static":
            static = msg
        elif channel.topic == "/joint_states":
            states[message.log_time] = msg
        elif channel.topic == "/tf":
            tfs[message.log_time] = msg
    # The head the seed removes is cut from the description: the model that ran.
    assert 'name="head"' not in description and 'name="right_l6"' in description
    urdf = tmp_path / "robot_description.urdf"
    urdf.write_text(description)
    oracle = Oracle(urdf, [])
    edges = {}
    for t in static.transforms:
        edges[t.child_frame_id] = (t.header.frame_id, t.transform)
    # A late tick (the arm moved, in contact) and an early one.
    for ns in [sorted(states)[-1], sorted(states)[100]]:
        js = states[ns]
        tree = dict(edges)
        for t in tfs[ns].transforms:
            assert t.header.stamp.sec * 10**9 + t.header.stamp.nanosec == ns
            tree[t.child_frame_id] = (t.header.frame_id, t.transform)

        def world(frame):
            if frame == "world":
                return np.eye(3), np.zeros(3)
            parent, tr = tree[frame]
            r0, p0 = world(parent)
            v = tr.translation
            return r0 @ quat_matrix(tr.rotation), r0 @ np.array([v.x, v.y, v.z]) + p0

        q = np.zeros(oracle.dof)
        for name, value in zip(js.name, js.position):
            q[oracle.model.getJointId(name) - 1] = value
        pin.framesForwardKinematics(oracle.model, oracle.data, q)
        assert set(tree) == set(oracle.link_names) - {"world"}
        for link in oracle.link_names:
            expected = oracle.data.oMf[oracle.frame_ids[link]]
            r, p = world(link)
            assert np.allclose(p, expected.translation, atol=1e-12), link
            assert np.allclose(r, expected.rotation, atol=1e-12), link


def test_the_verdict_topic_goes_from_pass_to_the_summarys_fail(cli, tmp_path):
    """The wall taken as a face (no contact permissible): the verdict so far is pass
    until the hand touches (about 1.45 s), then fail; the last one is summary.json's."""
    out = tmp_path / "face"
    res = run_cli(cli, "run", "--mcap", "--set", "simulation.duration=2.0",
                  "--set", 'obstacle.region="face"', "--out", str(out))
    assert res.returncode == 0, res.stderr
    summary = json.loads((out / "summary.json").read_text())
    verdicts = [(message.log_time, msg) for _, channel, message, msg in decoded(out / "log.mcap")
                if channel.topic == "/safetrack/verdicts"]
    words = [(t, m.overall) for t, m in verdicts]
    assert words[0] == (0, "pass")
    first_fail = next(t for t, w in words if w == "fail")
    assert 1.3e9 < first_fail < summary["first_contact_time"] * 1e9 + 10_000_001
    assert all(w == "pass" for t, w in words if t < first_fail)
    assert all(w == "fail" for t, w in words if t >= first_fail)
    t_end, last = verdicts[-1]
    last_tick = max(message.log_time for _, channel, message, _ in decoded(out / "log.mcap")
                    if channel.topic == "/joint_states")
    assert t_end == last_tick
    assert last.overall == summary["iso_verdict"] == "fail"
    assert [o.name for o in last.obstacles] == [o["name"] for o in summary["obstacles"]]
    for o, s in zip(last.obstacles, summary["obstacles"]):
        assert (o.region, o.verdict) == (s["region"], s["verdict"])
        assert o.peak_contact_force == s["peak_contact_force"]
        assert o.transient_limit == s["transient_limit"] == 0.0


def test_a_python_simulation_writes_its_run_as_mcap(tmp_path):
    import safetrack as st

    sim = st.Simulation(st.Scenario.load(overrides={"simulation.duration": 0.3}))
    path = tmp_path / "sim.mcap"
    with pytest.raises(ValueError, match="start_mcap"):
        sim.finish_mcap()
    sim.start_mcap(path)
    with pytest.raises(ValueError, match="being written already"):
        sim.start_mcap(tmp_path / "other.mcap")
    sim.tick()
    sim.run(100)
    with pytest.raises(ValueError, match="finish_mcap"):
        sim.reset()
    sim.run()
    assert not path.exists() and (tmp_path / "sim.mcap.partial").exists()
    assert sim.finish_mcap() == path
    assert path.exists() and not (tmp_path / "sim.mcap.partial").exists()
    log = sim.log()
    q = [m.position for _, c, _, m in decoded(path) if c.topic == "/joint_states"]
    assert len(q) == len(log["t"]) == 300
    names = [c[2:] for c in log if c.startswith("q_") and not c.startswith("q_des")]
    for k, name in enumerate(names):
        assert [row[k] for row in q] == list(log[f"q_{name}"])
    # Finished, the simulation resets and could write another.
    sim.reset()


def test_sweep_keep_logs_mcap_from_python(tmp_path):
    import safetrack as st

    spec = tmp_path / "s.toml"
    spec.write_text('[axes]\n"simulation.duration" = [0.05, 0.1]\n')
    with pytest.raises(ValueError, match="keep_logs=True"):
        st.sweep(spec, tmp_path / "no", mcap=True)
    st.sweep(spec, tmp_path / "o", jobs=1, keep_logs=True, mcap=True)
    for case, ticks in [(0, 50), (1, 100)]:
        topics = Counter(c.topic for _, c, _, _ in decoded(tmp_path / "o" / "cases" / str(case) / "log.mcap"))
        assert topics["/joint_states"] == ticks


def test_the_mcap_view_draws_the_run_from_the_file_alone(run_dir, tmp_path):
    """tools/mcap_view.py (the guide's picture of a run in place of Foxglove's) reads only
    the MCAP: its instant is the summary's peak, and the hand frame it composes from
    /tf and /tf_static is one sphere radius from log.csv's contact point there."""
    import importlib.util

    path = Path(__file__).resolve().parents[2] / "tools" / "mcap_view.py"
    spec = importlib.util.spec_from_file_location("mcap_view", path)
    view = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(view)
    png = tmp_path / "view.png"
    at = view.draw(str(run_dir / "log.mcap"), str(png))
    summary = json.loads((run_dir / "summary.json").read_text())
    assert at == pytest.approx(summary["obstacles"][0]["peak_time"], abs=1e-9)
    assert png.stat().st_size > 20_000
    topics = view.read(str(run_dir / "log.mcap"))
    static = [view.transform(tf) for _, m in topics["/tf_static"] for tf in m.transforms]
    moving = [view.transform(tf) for m in view.at_tick(topics["/tf"], at) for tf in m.transforms]
    hand = view.world_poses(static, moving)["right_hand"][1]
    row = next(r for r in read_csv(run_dir / "log.csv") if abs(r["t"] - at) < 1e-9)
    point = np.array([row["contact_point_x"], row["contact_point_y"], row["contact_point_z"]])
    import tomllib

    contact = tomllib.loads((run_dir / "scenario.toml").read_text())["contact"]
    assert contact["offset"] == [0.0, 0.0, 0.0], "the sphere is centred on right_hand"
    radius = contact["radius"]
    assert np.linalg.norm(hand - point) == pytest.approx(radius, abs=1e-9)
