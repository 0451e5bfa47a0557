"""safetrack from Python: the Rust dynamics, the control loop and comparisons.

    import safetrack as st
    m = st.Model.load("builtin:sawyer"); m.remove_body("head")
    tau = m.inverse_dynamics(q, v, a)             # numpy in and out
    sc = st.Scenario.load("scenarios/seed.toml", overrides={"scaling.enabled": False})
    sim = st.Simulation(sc); summary = sim.run(); log = sim.log()
    st.compare(sc, out="safetrack-out")
    st.sweep("sweeps/seed_grid.toml", out="seed-grid", jobs=2)   # as `safetrack sweep`
    rows = [st.run_case(path, c["case_id"]) for c in st.sweep_cases(path)]  # one case each

Units are SI, joint vectors follow ``Model.joint_names``, spatial vectors are
(linear; angular) in the world frame. See docs/guide/python.md.
"""

from . import errors
from .errors import (
    BusyError,
    InternalError,
    MissingModelFile,
    MissingScenarioFile,
    MissingSweepFile,
    ModelError,
    OutputError,
    ParameterError,
    SafetrackError,
    ScenarioError,
    SweepError,
)
from ._safetrack import (
    Model,
    Scenario,
    Simulation,
    __version__,
    builtin_urdf,
    compare,
    run_case,
    sweep,
    sweep_cases,
    sweep_columns,
)

__all__ = [
    "Model",
    "Scenario",
    "Simulation",
    "compare",
    "sweep",
    "sweep_cases",
    "run_case",
    "sweep_columns",
    "builtin_urdf",
    "__version__",
]
# The exception hierarchy, as errors.py lists it (the form type checkers follow).
__all__ += errors.__all__
