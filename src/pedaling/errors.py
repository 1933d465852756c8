"""The one error family for user mistakes.

Everything the user can get wrong (a config key, a data file, a rider who cannot reach the
pedal) raises a :class:`PedalingError` with a one-line message that names the problem and
where it is. The CLI prints it as ``error: <message>`` and exits with code 2; any other
exception is a bug and keeps its traceback.
"""


class PedalingError(Exception):
    """A mistake in the user's input, explained in one line."""


class ConfigError(PedalingError):
    """A config file that is missing, unreadable or invalid."""


class InputDataError(PedalingError):
    """A data file (pedal forces, trial) that is missing, malformed or inconsistent."""


class GeometryError(PedalingError):
    """A rider and bike that cannot form the linkage (a leg that cannot reach the pedal)."""


class ConvergenceError(PedalingError):
    """Newton-Raphson on the loop equations did not converge."""
