"""The base class of every error aeromanip raises on purpose."""


class Error(Exception):
    """An error aeromanip raises on purpose: bad input (its message names the file, key, body,
    joint or argument) or a run that cannot go on (it names the time and the condition)."""


class SimulationError(Error, RuntimeError):
    """A monitored condition failed during a run: ``time`` (s), the ``check``'s name and its
    ``value``; the message says what the condition means."""

    def __init__(self, message: str, time: float | None = None, check: str | None = None, value: float | None = None):
        super().__init__(message)
        self.time, self.check, self.value = time, check, value
