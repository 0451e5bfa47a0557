"""Type stubs of the Rust extension (python/src). Arrays are float64 numpy arrays;
inputs may also be other integer/float arrays or lists (converted, a copy)."""

from __future__ import annotations

import os
import pathlib
from typing import (
    Any,
    Dict,
    Iterator,
    List,
    Literal,
    Mapping,
    Optional,
    Sequence,
    Union,
    overload,
)

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
F64 = npt.NDArray[np.float64]

__version__: str

def builtin_urdf(name: str) -> str:
    """The URDF text of ``builtin:NAME`` (``"sawyer"``)."""

class Model:
    """A robot model and its dynamics workspace (joint order: ``joint_names``)."""

    @staticmethod
    def load(
        spec: Union[str, os.PathLike[str]],
        package_dirs: Optional[Sequence[Union[str, os.PathLike[str]]]] = None,
    ) -> Model:
        """``"builtin:sawyer"`` or the path of a URDF file; ``package_dirs``: folders
        ``package://`` meshes are looked up in first. A mesh that cannot be found or read
        is a ``UserWarning`` (the dynamics need none)."""
    def remove_body(self, name: str) -> None:
        """Removes link ``name`` and its whole subtree."""
    @property
    def dof(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def source_name(self) -> str: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def frame_names(self) -> List[str]: ...
    @property
    def gravity(self) -> F64:
        """Gravity in the world frame (m/s²), shape (3,)."""
    @gravity.setter
    def gravity(self, g: ArrayLike) -> None: ...
    def inverse_dynamics(
        self, q: ArrayLike, v: ArrayLike, a: ArrayLike, fext: Optional[ArrayLike] = None
    ) -> F64:
        """τ (dof,). ``fext``: (dof, 6) wrenches (force; torque) per moving body, world
        frame, about the world origin."""
    def mass_matrix(self, q: ArrayLike) -> F64:
        """M(q), (dof, dof)."""
    def gravity_torque(self, q: ArrayLike) -> F64:
        """g(q), (dof,)."""
    def velocity_product(self, q: ArrayLike, v: ArrayLike) -> F64:
        """C(q, v) v, (dof,)."""
    def coriolis_matrix(self, q: ArrayLike, v: ArrayLike) -> F64:
        """C(q, v), (dof, dof), with Ṁ − 2C skew-symmetric."""
    def forward_dynamics(
        self, q: ArrayLike, v: ArrayLike, tau: ArrayLike, fext: Optional[ArrayLike] = None
    ) -> F64:
        """Joint accelerations (dof,)."""
    def frame_transform(self, q: ArrayLike, frame: str) -> F64:
        """World pose of ``frame``, 4×4 homogeneous."""
    def frame_jacobian(
        self, q: ArrayLike, frame: str, point: Optional[ArrayLike] = None
    ) -> F64:
        """(6, dof), rows (linear; angular), world-aligned, at ``point`` (frame
        coordinates, default the origin)."""
    def inverse_dynamics_batch(
        self, q: ArrayLike, v: ArrayLike, a: ArrayLike, fext: Optional[ArrayLike] = None
    ) -> F64:
        """(N, dof) from (N, dof) inputs; ``fext`` (N, dof, 6). GIL released."""
    def mass_matrix_batch(self, q: ArrayLike) -> F64:
        """(N, dof, dof)."""
    def gravity_torque_batch(self, q: ArrayLike) -> F64:
        """(N, dof)."""
    def velocity_product_batch(self, q: ArrayLike, v: ArrayLike) -> F64:
        """(N, dof)."""
    def coriolis_matrix_batch(self, q: ArrayLike, v: ArrayLike) -> F64:
        """(N, dof, dof)."""
    def forward_dynamics_batch(
        self, q: ArrayLike, v: ArrayLike, tau: ArrayLike, fext: Optional[ArrayLike] = None
    ) -> F64:
        """(N, dof)."""
    def frame_transform_batch(self, q: ArrayLike, frame: str) -> F64:
        """(N, 4, 4)."""
    def frame_jacobian_batch(
        self, q: ArrayLike, frame: str, point: Optional[ArrayLike] = None
    ) -> F64:
        """(N, 6, dof)."""
    def reflected_mass(
        self, q: ArrayLike, frame: str, direction: ArrayLike, point: Optional[ArrayLike] = None
    ) -> float:
        """Reflected mass (kg) at `point` (frame coordinates, m) along `direction` (world):
        (uᵀ J M⁻¹ Jᵀ u)⁻¹; inf where no joint moves the point that way."""
    def reflected_mass_batch(
        self, q: ArrayLike, frame: str, direction: ArrayLike, point: Optional[ArrayLike] = None
    ) -> F64:
        """(N,)."""

class Scenario:
    """A validated scenario (a TOML file or the built-in seed, with overrides)."""

    @staticmethod
    def load(
        path: Union[str, os.PathLike[str], None] = None,
        overrides: Optional[Mapping[str, Any]] = None,
    ) -> Scenario:
        """``overrides``: ``{"scaling.enabled": False, ...}``, applied in order as
        ``--set``."""
    @staticmethod
    def seed() -> Scenario: ...
    def with_set(self, arg: str) -> Scenario:
        """A copy with ``FIELD=VALUE`` (TOML value) applied."""
    @property
    def source_name(self) -> str: ...
    def to_toml(self) -> str: ...

class Simulation:
    """One run of the loop ``safetrack run`` drives."""

    def __init__(self, scenario: Scenario) -> None: ...
    def tick(self) -> Dict[str, Any]:
        """One control tick; its record."""
    def run(self, ticks: Optional[int] = None) -> Dict[str, Any]:
        """The remaining ticks (or ``ticks`` more), GIL released; the summary."""
    def summary(self) -> Dict[str, Any]:
        """The dict ``summary.json`` holds."""
    def log(self, as_arrow: bool = False) -> Any:
        """``{column: array}`` as ``log.csv``'s columns; a ``pyarrow.Table`` with
        ``as_arrow=True``."""
    def log_units(self) -> Dict[str, str]: ...
    def record(self) -> Dict[str, Any]: ...
    def reset(self) -> None: ...
    def start_mcap(self, path: Union[str, os.PathLike[str]]) -> None:
        """Writes every tick from now on into ``path`` (``path.partial`` until
        ``finish_mcap()``), as ``safetrack run --mcap`` writes ``log.mcap``."""
    def finish_mcap(self) -> pathlib.Path:
        """Ends the file ``start_mcap`` began (summary, index, its name); its path."""
    @property
    def warnings(self) -> List[str]: ...
    @property
    def scenario(self) -> Scenario: ...
    @property
    def time(self) -> float: ...
    @property
    def period(self) -> float: ...
    @property
    def ticks_done(self) -> int: ...
    @property
    def total_ticks(self) -> int: ...
    @property
    def finished(self) -> bool: ...
    @property
    def diverged(self) -> Optional[str]: ...
    @property
    def q(self) -> F64: ...
    @property
    def qdot(self) -> F64: ...
    @property
    def scaling_enabled(self) -> bool: ...
    def set_logging(self, on: bool) -> None: ...
    def live_settings(self) -> Dict[str, Any]: ...
    def set_scaling_enabled(self, on: bool) -> None: ...
    def set_gains(self, natural_frequency: float, damping_ratio: float) -> None: ...
    def set_scaling_thresholds(self, tau_low: float, tau_stop: float) -> None: ...
    def set_estimator(self, estimator: Literal["seed", "momentum"]) -> None: ...
    def set_plane_offset(self, metres: float) -> None: ...
    def clear_plane_offset(self) -> None: ...
    def set(self, key: str, value: Any) -> None: ...
    def set_obstacle_offset(self, name: str, offset: Optional[Sequence[float]]) -> None: ...

def compare(
    scenario: Scenario,
    out: Union[str, os.PathLike[str]],
    strategies: Optional[Sequence[str]] = None,
) -> Dict[str, Any]:
    """``safetrack compare``: runs, overlays and comparison.md into ``out``; returns
    ``{"table", "summaries", "folders", "warnings", "diverged"}``."""

def sweep(
    path: Union[str, os.PathLike[str]],
    out: Union[str, os.PathLike[str]],
    jobs: Optional[int] = None,
    keep_logs: bool = False,
    metric: Optional[str] = None,
    rows: bool = False,
    mcap: bool = False,
) -> Union[Dict[str, Any], List[Dict[str, Any]]]:
    """``safetrack sweep --spec PATH --out OUT``: every case on ``jobs`` threads (None:
    one per core), GIL released, resumable, into results.parquet, results.csv and
    sweep.md. Returns ``{"cases", "ok", "diverged", "invalid", "done_now", "skipped",
    "wall_s", "loop_s", "table", "invalid_messages"}``, or with ``rows=True`` the rows
    of results.parquet (dicts, by ``case_id``). ``mcap=True`` (with ``keep_logs=True``)
    also writes each kept case's ``log.mcap``."""

class SweepCases(Sequence[Dict[str, Any]]):
    """A sweep file's cases in ``case_id`` order, each made from its id when read (a
    sweep of 10**7 cases costs nothing until then): ``len(cases)``, ``cases[i]``
    (negative from the end), ``cases[a:b:k]`` (a list) and iteration. A case is
    ``{"case_id": int, "overrides": {field: value}, "sets": ["FIELD=VALUE", ...]}``."""

    def __len__(self) -> int: ...
    @overload
    def __getitem__(self, index: int) -> Dict[str, Any]: ...
    @overload
    def __getitem__(self, index: slice) -> List[Dict[str, Any]]: ...
    def __iter__(self) -> SweepCasesIter: ...

class SweepCasesIter(Iterator[Dict[str, Any]]):
    """Iteration over :class:`SweepCases`, one case made per step."""

    def __next__(self) -> Dict[str, Any]: ...

def sweep_cases(path: Union[str, os.PathLike[str]]) -> SweepCases:
    """The sweep file's cases in ``case_id`` order, as a :class:`SweepCases` sequence:
    ``{"case_id": int, "overrides": {field: value}, "sets": ["FIELD=VALUE", ...]}``."""

def run_case(path: Union[str, os.PathLike[str]], case_id: int) -> Dict[str, Any]:
    """Case ``case_id`` validated and run as ``safetrack sweep`` runs it (no files): its
    row of results.parquet, the same columns in the same order (an invalid case: no
    summary columns, which the table holds as nulls)."""

def sweep_columns(path: Union[str, os.PathLike[str]], names: Sequence[str]) -> List[str]:
    """``names`` (columns of the sweep's rows) in results.parquet's order, each once."""
