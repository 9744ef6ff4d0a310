"""Exception classes shared by every part of flexdyn.

Two families:

* :class:`InputError` (a ``ValueError``): the user gave something wrong -- a model
  file, a command-line value, a parameter. The message names the *source* (file),
  the *item* (e.g. ``elements[3]``) and the *field*, and says what was expected.
  The command line prints it as one line and exits with status 2.
* :class:`NumericalError` (a ``RuntimeError``): the input was acceptable but the
  computation could not produce a trustworthy number (no convergence,
  ill-conditioning, infeasibility). It carries a ``status`` word and ``advice``.
  The command line prints it as one line and exits with status 3.
"""

from __future__ import annotations

__all__ = [
    "FlexdynError",
    "InputError",
    "ModelError",
    "NumericalError",
    "ConvergenceError",
    "IllConditionedError",
    "InfeasibleError",
]


class FlexdynError(Exception):
    """Base class of all flexdyn errors."""


class InputError(FlexdynError, ValueError):
    """Bad user input. ``str(err)`` is a single line: ``source: item: field: message``.

    Parameters
    ----------
    message : str
        What is wrong and what was expected.
    source : str, optional
        File (or other origin, e.g. ``--input``) the value came from.
    item : str, optional
        The item inside the source, e.g. ``elements[2] (beam)``.
    field : str, optional
        The field of the item, e.g. ``EI``.
    """

    def __init__(self, message: str, *, source: str | None = None,
                 item: str | None = None, field: str | None = None):
        self.message = " ".join(str(message).split())
        self.source = source
        self.item = item
        self.field = field
        super().__init__(str(self))

    def __str__(self) -> str:
        parts = [p for p in (self.source, self.item) if p]
        if self.field:
            parts.append(f"field '{self.field}'")
        parts.append(self.message)
        return ": ".join(parts)

    def with_source(self, source: str) -> "InputError":
        """Return a copy of this error that names ``source`` (if it named none)."""
        if self.source:
            return self
        return type(self)(self.message, source=source, item=self.item, field=self.field)


class ModelError(InputError):
    """An invalid model (file or Python objects)."""


class NumericalError(FlexdynError, RuntimeError):
    """A computation that could not produce a trustworthy result.

    Parameters
    ----------
    message : str
        What went wrong.
    status : str
        A short machine-readable word, e.g. ``"no-convergence"``.
    advice : str, optional
        What the user can do about it.
    """

    default_status = "numerical-failure"

    def __init__(self, message: str, *, status: str | None = None, advice: str | None = None):
        self.message = " ".join(str(message).split())
        self.status = status or self.default_status
        self.advice = advice
        super().__init__(str(self))

    def __str__(self) -> str:
        text = f"{self.status}: {self.message}"
        if self.advice:
            text += f" ({' '.join(self.advice.split())})"
        return text


class ConvergenceError(NumericalError):
    """An iteration did not converge."""

    default_status = "no-convergence"


class IllConditionedError(NumericalError):
    """A result would be dominated by rounding errors."""

    default_status = "ill-conditioned"


class InfeasibleError(NumericalError):
    """An optimization or design problem has no solution."""

    default_status = "infeasible"
