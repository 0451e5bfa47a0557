#!/usr/bin/env python3
"""Draws a safetrack run from its log.mcap alone, as Foxglove's layout
(docs/foxglove-layout.json) shows it: the robot, the obstacles and the contact forces in 3D
at one instant, and the plots beside it. Only the MCAP readers (mcap, mcap-ros2-support),
numpy and matplotlib are used, never safetrack's own code: what it draws is what any
reader of the file gets.

    python3 tools/mcap_view.py RUN/log.mcap OUT.png [--at T]

T (s) is the instant drawn in 3D; by default the tick of the largest contact force.
"""

import argparse
import sys
import xml.etree.ElementTree as ET

import numpy as np


def quat_matrix(x, y, z, w):
    """Rotation matrix of the unit quaternion (x, y, z, w)."""
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def transform(tf):
    """(parent, child, R, p) of a geometry_msgs/TransformStamped."""
    t, q = tf.transform.translation, tf.transform.rotation
    return (
        tf.header.frame_id,
        tf.child_frame_id,
        quat_matrix(q.x, q.y, q.z, q.w),
        np.array([t.x, t.y, t.z]),
    )


def read(path):
    """Every topic's decoded messages as (t in s, message) lists."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    topics = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, message, msg in reader.iter_decoded_messages():
            topics.setdefault(channel.topic, []).append((message.log_time / 1e9, msg))
    return topics


def at_tick(messages, t):
    """The messages of the tick at or just before t (s)."""
    times = sorted({m[0] for m in messages})
    if not times:
        return []
    i = max(0, np.searchsorted(times, t + 1e-12) - 1)
    return [m for tm, m in messages if tm == times[i]]


def world_poses(static, moving):
    """Each frame's world position from /tf_static and one tick of /tf."""
    poses = {"world": (np.eye(3), np.zeros(3))}
    for parent, child, r, p in moving:
        if parent == "world":
            poses[child] = (r, p)
    pending = list(static)
    while pending:
        left = []
        for parent, child, r, p in pending:
            if parent in poses:
                rp, pp = poses[parent]
                poses[child] = (rp @ r, rp @ p + pp)
            else:
                left.append((parent, child, r, p))
        if len(left) == len(pending):
            break
        pending = left
    return poses


def draw(path, out, at=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    topics = read(path)
    for needed in ("/joint_states", "/tf", "/tf_static", "/robot_description", "/safetrack/signals"):
        if needed not in topics:
            sys.exit(f"{path}: no {needed} topic: not a safetrack run's log.mcap")
    contacts = topics.get("/contacts", [])
    if at is None:
        if contacts:
            at = max(contacts, key=lambda m: np.linalg.norm([m[1].wrench.force.x, m[1].wrench.force.y, m[1].wrench.force.z]))[0]
        else:
            at = topics["/joint_states"][-1][0]

    urdf = ET.fromstring(topics["/robot_description"][0][1].data)
    edges = [(j.find("parent").get("link"), j.find("child").get("link")) for j in urdf.iter("joint")]
    static = [transform(tf) for _, m in topics["/tf_static"] for tf in m.transforms]
    moving = [transform(tf) for m in at_tick(topics["/tf"], at) for tf in m.transforms]
    poses = world_poses(static, moving)

    fig = plt.figure(figsize=(13, 7))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    for a, b in edges:
        if a in poses and b in poses:
            pa, pb = poses[a][1], poses[b][1]
            ax.plot([pa[0], pb[0]], [pa[1], pb[1]], [pa[2], pb[2]], color="0.25", lw=3)
    pts = np.array([p for _, p in poses.values()])
    ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], color="0.1", s=8)
    for m in at_tick(topics.get("/obstacles", []), at):
        for mk in m.markers:
            c = np.array([mk.pose.position.x, mk.pose.position.y, mk.pose.position.z])
            q = mk.pose.orientation
            r = quat_matrix(q.x, q.y, q.z, q.w)
            h = np.array([mk.scale.x, mk.scale.y, mk.scale.z]) / 2
            colour = (mk.color.r, mk.color.g, mk.color.b, max(0.3, min(mk.color.a, 0.6)))
            corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
            w = corners @ r.T + c
            for i in range(8):
                for j in range(i + 1, 8):
                    if bin(i ^ j).count("1") == 1:
                        ax.plot(*zip(w[i], w[j]), color=colour[:3], alpha=colour[3], lw=1)
            ax.text(*c, mk.ns, fontsize=8)
    # The contact forces of the tick, as arrows from their points (the WrenchStamped's
    # torque is p × F about the world origin: p = F × τ / |F|² is the point of the line
    # nearest the origin, a point of its line of action).
    for m in at_tick(contacts, at):
        f = np.array([m.wrench.force.x, m.wrench.force.y, m.wrench.force.z])
        tq = np.array([m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z])
        n2 = f @ f
        if n2 <= 0:
            continue
        p = np.cross(f, tq) / n2
        link = m.header.frame_id
        if link in poses:
            # Of the line's points, the one nearest the link's frame.
            d = f / np.sqrt(n2)
            p = p + d * ((poses[link][1] - p) @ d)
        v = f * 0.001  # 1 mm per N
        ax.quiver(*p, *v, color="red", lw=2)
        ax.text(*(p + v), f"{np.sqrt(n2):.0f} N on {link}", color="red", fontsize=8)
    span = np.ptp(pts, axis=0).max() / 2 + 0.2
    mid = pts.mean(axis=0)
    ax.set_xlim(mid[0] - span, mid[0] + span)
    ax.set_ylim(mid[1] - span, mid[1] + span)
    ax.set_zlim(max(0.0, mid[2] - span), mid[2] + span)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(f"/robot_description + /tf + /obstacles + /contacts at t = {at:.3f} s")

    js = topics["/joint_states"]
    t = np.array([m[0] for m in js])
    q = np.array([list(m[1].position) for m in js])
    sig = topics["/safetrack/signals"]
    ts = np.array([m[0] for m in sig])
    get = lambda k: np.array([getattr(m[1], k) for m in sig])
    ax1 = fig.add_subplot(3, 2, 2)
    for j, name in enumerate(js[0][1].name):
        ax1.plot(t, q[:, j], lw=1, label=name)
    ax1.set_ylabel("q (rad)")
    ax1.legend(fontsize=6, ncol=4)
    ax1.set_title("/joint_states")
    ax2 = fig.add_subplot(3, 2, 4, sharex=ax1)
    ax2.plot(ts, get("s"), label="s (s)")
    ax2.plot(ts, get("fs"), label="fs")
    ax2.legend(fontsize=7)
    ax2.set_title("/safetrack/signals: s, fs")
    ax3 = fig.add_subplot(3, 2, 6, sharex=ax1)
    ax3.plot(ts, get("normal_force"), color="red", label="contact force (N)")
    ax3b = ax3.twinx()
    ax3b.plot(ts, get("tau_ext_norm"), color="C0", lw=1, label="‖τ̂ext‖ (N·m)")
    ax3b.plot(ts, get("tau_low"), color="C0", ls="--", lw=0.8, label="tau_low")
    ax3b.plot(ts, get("tau_stop"), color="C0", ls=":", lw=0.8, label="tau_stop")
    ax3.set_ylabel("N")
    ax3b.set_ylabel("N·m")
    ax3.legend(fontsize=7, loc="upper left")
    ax3b.legend(fontsize=7, loc="upper right")
    ax3.set_xlabel("simulation time (s)")
    ax3.set_title("/safetrack/signals: contact force, ‖τ̂ext‖ and thresholds")
    for a in (ax1, ax2, ax3):
        a.axvline(at, color="0.5", lw=0.8)
    fig.suptitle(f"{path}: drawn from the MCAP alone (tools/mcap_view.py)", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    return at


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("mcap")
    ap.add_argument("out")
    ap.add_argument("--at", type=float, default=None, help="instant drawn in 3D (s)")
    a = ap.parse_args()
    try:
        at = draw(a.mcap, a.out, a.at)
    except OSError as e:
        sys.exit(f"{a.mcap}: {e.strerror}")
    print(f"wrote {a.out} (3D at t = {at:.3f} s)")


if __name__ == "__main__":
    main()
