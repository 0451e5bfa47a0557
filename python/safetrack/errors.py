"""The exceptions safetrack raises. Every message is the one line the CLI prints.

    SafetrackError                  base of all of them
    ├── ModelError (ValueError)     a URDF, a body or frame name, a joint vector
    │   └── MissingModelFile (FileNotFoundError)
    ├── ScenarioError (ValueError)  a scenario field or override (file, line, field)
    │   └── MissingScenarioFile (FileNotFoundError)
    ├── ParameterError (ValueError) a live setting refused (the old value is kept)
    ├── SweepError (ValueError)     a sweep file (file, line, field) or a case id
    │   └── MissingSweepFile (FileNotFoundError)
    ├── OutputError (OSError)       an output file or folder cannot be written
    ├── InternalError (RuntimeError) a bug in safetrack (a Rust panic), to report
    └── BusyError (RuntimeError)    a Simulation used from two threads at once

Wrong array shapes are plain ValueErrors, wrong dtypes TypeErrors.
"""


class SafetrackError(Exception):
    """Base class of every safetrack error."""


class ModelError(SafetrackError, ValueError):
    """A robot model cannot be loaded or edited, or an input does not fit it."""


class MissingModelFile(ModelError, FileNotFoundError):
    """The URDF file does not exist."""


class ScenarioError(SafetrackError, ValueError):
    """A scenario field or override is wrong; the message names the file and line, or
    the override."""


class MissingScenarioFile(ScenarioError, FileNotFoundError):
    """The scenario file (or the URDF it names) does not exist."""


class ParameterError(SafetrackError, ValueError):
    """A live setting was refused; the simulation keeps the old value."""


class SweepError(SafetrackError, ValueError):
    """A sweep file is wrong (the message names the file, line and field), a case id is
    out of range, or a sweep could not finish (every case invalid, a table unwritable)."""


class MissingSweepFile(SweepError, FileNotFoundError):
    """The sweep file does not exist."""


class OutputError(SafetrackError, OSError):
    """An output could not be written (or would overwrite the input scenario)."""


class InternalError(SafetrackError, RuntimeError):
    """A bug in safetrack (a Rust panic, caught): the message says what failed; please
    report it with the call that raised it."""


class BusyError(SafetrackError, RuntimeError):
    """A Simulation was called from a second thread while the first ran it: one
    Simulation per thread (make one per thread)."""


__all__ = [
    "SafetrackError",
    "ModelError",
    "MissingModelFile",
    "ScenarioError",
    "MissingScenarioFile",
    "ParameterError",
    "SweepError",
    "MissingSweepFile",
    "OutputError",
    "InternalError",
    "BusyError",
]
