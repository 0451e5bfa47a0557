"""Bad input from Python: the CLI's one-line messages as Python exceptions of the
safetrack hierarchy, shape and dtype checks, and never a Rust panic."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import REPO, cli_error

import safetrack as st


@pytest.fixture(scope="module")
def sawyer() -> st.Model:
    m = st.Model.load("builtin:sawyer")
    m.remove_body("head")
    return m


def test_hierarchy():
    assert issubclass(st.ModelError, st.SafetrackError) and issubclass(st.ModelError, ValueError)
    assert issubclass(st.ScenarioError, st.SafetrackError)
    assert issubclass(st.ScenarioError, ValueError)
    assert issubclass(st.MissingModelFile, FileNotFoundError)
    assert issubclass(st.MissingScenarioFile, FileNotFoundError)
    assert issubclass(st.ParameterError, ValueError)
    assert issubclass(st.OutputError, OSError)


def test_missing_urdf_is_the_cli_message(cli, tmp_path):
    path = tmp_path / "nosuch.urdf"
    with pytest.raises(st.MissingModelFile) as e:
        st.Model.load(path)
    assert isinstance(e.value, FileNotFoundError) and isinstance(e.value, st.ModelError)
    assert str(e.value) == cli_error(cli, "dynamics", "--urdf", str(path), "--info")


def test_bad_urdf_is_the_cli_message(cli, tmp_path):
    path = tmp_path / "bad.urdf"
    path.write_text('<robot name="r"><link name="a"/><joint name="j" type="revolute">'
                    '<parent link="a"/><child link="b"/></joint></robot>')
    with pytest.raises(st.ModelError) as e:
        st.Model.load(path)
    assert not isinstance(e.value, FileNotFoundError)
    assert str(e.value) == cli_error(cli, "dynamics", "--urdf", str(path), "--info")
    with pytest.raises(st.ModelError, match="no built-in robot"):
        st.Model.load("builtin:nosuch")


def test_unknown_body_is_the_cli_message(cli):
    m = st.Model.load("builtin:sawyer")
    with pytest.raises(st.ModelError) as e:
        m.remove_body("hed")
    assert str(e.value) == cli_error(cli, "dynamics", "--urdf", "builtin:sawyer",
                                     "--remove-body", "hed", "--info")
    assert m.dof == 8  # unchanged: the head pan joint is still there
    with pytest.raises(st.ModelError, match="did you mean"):
        m.frame_transform(np.zeros(m.dof), "right_hnd")


def test_missing_scenario_is_the_cli_message(cli, tmp_path):
    path = tmp_path / "nosuch.toml"
    with pytest.raises(st.MissingScenarioFile) as e:
        st.Scenario.load(path)
    assert isinstance(e.value, st.ScenarioError)
    assert str(e.value) == cli_error(cli, "run", "--scenario", str(path), "--out",
                                     str(tmp_path / "out"))
    assert not (tmp_path / "out").exists()


# The override is passed on as `--set FIELD=VALUE` with VALUE in TOML, the text the
# message quotes: the third column.
@pytest.mark.parametrize("field,value,cli_value", [
    ("scaling.tau_stop", -1.0, "-1.0"),
    ("nosuch.field", 1, "1"),
    ("scaling.law", "cubic", '"cubic"'),
    ("controller.period", "fast", '"fast"'),
    ("obstacle.point", [0.8, 0.0], "[0.8, 0.0]"),
])
def test_bad_override_is_the_cli_message(cli, tmp_path, field, value, cli_value):
    with pytest.raises(st.ScenarioError) as e:
        st.Scenario.load(REPO / "scenarios" / "seed.toml", overrides={field: value})
    expected = cli_error(cli, "run", "--scenario", str(REPO / "scenarios" / "seed.toml"),
                         "--set", f"{field}={cli_value}", "--out", str(tmp_path))
    assert str(e.value) == expected


def test_bad_scenario_file_is_the_cli_message(cli, tmp_path):
    path = tmp_path / "bad.toml"
    text = (REPO / "scenarios" / "seed.toml").read_text().replace(
        'frame = "right_hand"', 'frame = "right_hnd"')
    assert text != (REPO / "scenarios" / "seed.toml").read_text()
    path.write_text(text)
    sc = st.Scenario.load(path)  # parses; the frame is checked against the robot
    with pytest.raises(st.ScenarioError) as e:
        st.Simulation(sc)
    assert str(e.value) == cli_error(cli, "run", "--scenario", str(path), "--out",
                                     str(tmp_path / "out"))


def test_missing_robot_file(tmp_path):
    with pytest.raises(st.MissingScenarioFile, match="robot.urdf"):
        st.Simulation(st.Scenario.load(overrides={"robot.urdf": str(tmp_path / "no.urdf")}))


def test_override_value_types():
    with pytest.raises(TypeError, match="not a TOML value"):
        st.Scenario.load(overrides={"scaling.enabled": object()})
    sc = st.Scenario.load(overrides={"obstacle.point": np.array([0.8, 0.0, 0.0])})
    assert "0.8" in sc.to_toml()


def test_shapes_are_refused_with_both_shapes(sawyer):
    z = np.zeros(7)
    with pytest.raises(ValueError, match=r"^q: expected shape \(7,\), got shape \(6,\)$"):
        sawyer.inverse_dynamics(np.zeros(6), z, z)
    with pytest.raises(ValueError, match=r"^v: expected shape \(7,\), got shape \(7, 1\)$"):
        sawyer.inverse_dynamics(z, np.zeros((7, 1)), z)
    with pytest.raises(ValueError, match=r"^fext: expected shape \(7, 6\), got shape \(6, 7\)$"):
        sawyer.inverse_dynamics(z, z, z, fext=np.zeros((6, 7)))
    with pytest.raises(ValueError, match=r"^Q: expected shape \(N, 7\), got shape \(7,\)$"):
        sawyer.mass_matrix_batch(z)
    with pytest.raises(ValueError, match=r"^V: expected shape \(3, 7\), got shape \(4, 7\)$"):
        sawyer.velocity_product_batch(np.zeros((3, 7)), np.zeros((4, 7)))
    with pytest.raises(ValueError, match=r"^point: expected shape \(3,\), got shape \(2,\)$"):
        sawyer.frame_jacobian(z, "right_hand", point=[0.0, 1.0])


def test_dtypes(sawyer):
    rng = np.random.default_rng(1)
    q, v, a = rng.normal(size=(3, 7))
    expected = sawyer.inverse_dynamics(q, v, a)
    # Other real dtypes and lists are converted to float64; a non-contiguous view is read
    # through its strides.
    wide = np.zeros((7, 2))
    wide[:, 0] = q
    assert not wide[:, 0].flags.c_contiguous
    np.testing.assert_array_equal(sawyer.inverse_dynamics(wide[:, 0], v, a), expected)
    np.testing.assert_array_equal(sawyer.inverse_dynamics(list(q), tuple(v), a), expected)
    ints = np.arange(7)
    np.testing.assert_array_equal(sawyer.gravity_torque(ints),
                                  sawyer.gravity_torque(ints.astype(float)))
    np.testing.assert_array_equal(sawyer.gravity_torque(q.astype(np.float32)),
                                  sawyer.gravity_torque(q.astype(np.float32).astype(float)))
    Q = np.asfortranarray(rng.normal(size=(5, 7)))
    np.testing.assert_array_equal(sawyer.gravity_torque_batch(Q),
                                  sawyer.gravity_torque_batch(np.ascontiguousarray(Q)))
    for bad in (q.astype(complex), np.array(["1"] * 7), np.ones(7, dtype=bool), "q", None):
        with pytest.raises(TypeError, match="^q: "):
            sawyer.gravity_torque(bad)


def test_non_finite_values_are_refused(sawyer):
    q = np.zeros(7)
    q[2] = np.nan
    with pytest.raises(st.ModelError, match=r'q: entry 2 \(joint "right_j2"\) is NaN'):
        sawyer.mass_matrix(q)
    Q = np.zeros((4, 7))
    Q[3, 0] = np.inf
    with pytest.raises(st.ModelError, match=r"Q\[3\]: entry 0"):
        sawyer.mass_matrix_batch(Q)
    with pytest.raises(ValueError):
        sawyer.gravity = [0.0, np.nan, 0.0]


def test_refused_live_settings_keep_the_old_value():
    sim = st.Simulation(st.Scenario.load(overrides={"simulation.duration": 0.1}))
    before = sim.live_settings()
    for call in (lambda: sim.set_gains(-1.0, 0.7), lambda: sim.set_gains(float("nan"), 0.7),
                 lambda: sim.set_scaling_thresholds(5.0, 1.0),
                 lambda: sim.set_estimator("kalman"),
                 lambda: sim.set_plane_offset(float("inf"))):
        with pytest.raises(st.ParameterError):
            call()
    assert sim.live_settings() == before


def test_compare_refuses_to_overwrite_its_input(tmp_path):
    folder = tmp_path / "scaling_on"
    folder.mkdir()
    scenario = folder / "scenario.toml"
    scenario.write_text((REPO / "scenarios" / "seed.toml").read_text())
    before = scenario.read_text()
    with pytest.raises(st.OutputError, match="never overwritten"):
        st.compare(st.Scenario.load(scenario), out=tmp_path)
    assert scenario.read_text() == before
    with pytest.raises(ValueError, match="strategies: unknown reaction"):
        st.compare(st.Scenario.seed(), out=tmp_path / "x", strategies=["nosuch"])
    assert not (tmp_path / "x").exists()


def test_no_panic_reaches_python(sawyer, tmp_path):
    """Every entry point with odd input raises an ordinary Exception (a PanicException
    derives from BaseException only, and would escape `except Exception`)."""
    z = np.zeros(7)
    odd = [np.zeros(0), np.zeros((0, 7)), np.full(7, 1e308), np.zeros((2, 0)), [], [[]], 3.0]
    calls = []
    for x in odd:
        calls += [
            lambda x=x: sawyer.inverse_dynamics(x, x, x),
            lambda x=x: sawyer.inverse_dynamics(z, z, z, fext=x),
            lambda x=x: sawyer.forward_dynamics(x, z, z),
            lambda x=x: sawyer.coriolis_matrix(x, x),
            lambda x=x: sawyer.frame_jacobian(x, "right_hand"),
            lambda x=x: sawyer.frame_jacobian(z, "right_hand", point=x),
            lambda x=x: sawyer.inverse_dynamics_batch(x, x, x),
            lambda x=x: sawyer.mass_matrix_batch(x),
            lambda x=x: sawyer.frame_transform_batch(x, "right_hand"),
        ]
    calls += [
        lambda: sawyer.frame_transform(z, ""),
        lambda: sawyer.frame_transform(z, "a\nb"),
        lambda: st.Model.load(""),
        lambda: st.Model.load(tmp_path),
        lambda: st.Scenario.load(tmp_path),
        lambda: st.Scenario.load(overrides={"": 1}),
        lambda: st.Scenario.load(overrides={"simulation.duration": 1e300}),
        lambda: st.Scenario.load(overrides={"simulation.duration": -1}),
        lambda: st.Scenario.load(overrides={"obstacle.keyframes": [{"t": 0}]}),
        lambda: st.Scenario.load(overrides={"trajectory.q0": [0.0] * 3}),
        lambda: st.Simulation(st.Scenario.load(overrides={"trajectory.q0": [0.0] * 3})),
        lambda: st.Scenario.seed().with_set("no equals sign"),
        lambda: st.compare(st.Scenario.seed(), out=tmp_path, strategies=[]),
        lambda: st.builtin_urdf("nosuch"),
    ]
    for k, call in enumerate(calls):
        try:
            call()
        except Exception as e:  # noqa: BLE001 - any ordinary exception is the point
            assert str(e), f"call {k}: empty message"
            assert "\n" not in str(e), f"call {k}: {e!r}"
    # A huge but finite state gives a result or a clear error, never NaN.
    try:
        out = sawyer.inverse_dynamics(np.full(7, 1e200), np.full(7, 1e200), z)
        assert np.isfinite(out).all()
    except st.ModelError as e:
        assert "not finite" in str(e)


def test_an_unreadable_mesh_warns_and_the_model_loads(tmp_path):
    # The dynamics never need a mesh: a COLLADA visual that is not COLLADA, and a
    # package:// collision mesh that is nowhere, are one UserWarning each.
    (tmp_path / "broken.dae").write_text("<not collada/>")
    path = tmp_path / "r.urdf"
    path.write_text(
        '<robot name="r"><link name="base"/><link name="arm">'
        '<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'
        '<visual><geometry><mesh filename="broken.dae"/></geometry></visual>'
        '<collision><geometry><mesh filename="package://nopkg/arm.stl"/></geometry></collision>'
        '</link><joint name="j" type="revolute"><parent link="base"/><child link="arm"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint></robot>'
    )
    with pytest.warns(UserWarning) as caught:
        m = st.Model.load(path, package_dirs=[tmp_path / "pkgs"])
    assert m.dof == 1
    texts = [str(w.message) for w in caught]
    assert len(texts) == 2, texts
    assert any("broken.dae" in t and "COLLADA" in t for t in texts), texts
    assert any(str(tmp_path / "pkgs" / "nopkg" / "arm.stl") in t for t in texts), texts



def test_a_batch_too_large_for_memory_is_a_memory_error(sawyer):
    # 2e8 states of zeros as a zero-stride view (no memory); their mass matrices would be
    # 78 GB: refused before anything is allocated, the interpreter still alive.
    huge = np.broadcast_to(np.zeros(sawyer.dof), (200_000_000, sawyer.dof))
    with pytest.raises(MemoryError, match="split the batch"):
        sawyer.mass_matrix_batch(huge)
    assert sawyer.mass_matrix(np.zeros(sawyer.dof)).shape == (7, 7)


def test_one_model_serves_many_threads_at_once(sawyer):
    import threading

    q = np.random.default_rng(3).normal(size=(5000, sawyer.dof))
    expected = sawyer.mass_matrix_batch(q)
    results, errors = [None] * 4, []

    def work(k):
        try:
            results[k] = sawyer.mass_matrix_batch(q)
        except Exception as e:  # noqa: BLE001 - the test reports any
            errors.append(e)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    assert all(np.array_equal(r, expected) for r in results)


def test_a_simulation_used_by_two_threads_says_so():
    import threading
    import time

    sim = st.Simulation(st.Scenario.seed().with_set("simulation.duration=20.0"))
    busy = []
    runner = threading.Thread(target=sim.run)
    runner.start()
    while runner.is_alive():
        try:
            sim.time
        except st.BusyError as e:
            busy.append(str(e))
        time.sleep(0.005)
    runner.join()
    assert busy and "one Simulation per thread" in busy[0]
    assert sim.finished and abs(sim.time - 20.0) < 1e-6


def test_ctrl_c_stops_a_run_soon_and_leaves_it_usable():
    import os
    import signal
    import threading
    import time

    sim = st.Simulation(st.Scenario.seed().with_set("simulation.duration=60.0"))
    # Python's own Ctrl-C handler, whatever this process inherited: started in the
    # background by a shell without job control (nohup ... &), SIGINT comes ignored and
    # Python then installs no handler, so no KeyboardInterrupt could ever come.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            sim.run()
    finally:
        signal.signal(signal.SIGINT, previous)
    late = time.monotonic() - start - 0.3
    assert late < 2.0, f"stopped {late:.2f} s after the signal"
    done = sim.ticks_done
    assert 0 < done < sim.total_ticks
    # Usable: it goes on from the last whole tick to the end.
    sim.run(ticks=1000)
    assert sim.ticks_done == done + 1000
