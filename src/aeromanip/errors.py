"""The base class of every error aeromanip raises on purpose."""

import math


class Error(Exception):
    """An error aeromanip raises on purpose: bad input (its message names the file, key, body,
    joint or argument) or a run that cannot go on (it names the time and the condition)."""


class SimulationError(Error, RuntimeError):
    """A monitored condition failed during a run: ``time`` (s), the ``check``'s name and its
    ``value``; the message says what the condition means."""

    def __init__(self, message: str, time: float | None = None, check: str | None = None, value: float | None = None):
        super().__init__(message)
        self.time, self.check, self.value = time, check, value

    @classmethod
    def from_check(cls, check, time: float, value: float, context: str = "") -> "SimulationError":
        """The error for ``check`` (an :class:`aeromanip.control.core.Check`) failing at ``time`` with
        its monitored ``value``."""
        why = check.message.format(value=value) if math.isfinite(value) else (
            "the closed-loop state became non-finite during the step before")
        return cls(f"t = {time:.4f} s: {why}; the run was stopped there{context}", float(time), check.name, float(value))
