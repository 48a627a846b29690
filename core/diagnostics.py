"""Diagnostics: what a parser or checker says about a file, located by line and column."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from enum import StrEnum
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from core.interpoints import Waypoints


class Severity(StrEnum):
    """How bad a diagnostic is. Errors stop a file from loading; warnings do not."""

    ERROR = "error"
    WARNING = "warning"


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """One problem found in a text file.

    Parameters
    ----------
    severity : Severity
    line : int
        1-based line number.
    col : int
        1-based column of the first character of the offending span.
    end_col : int
        1-based column one past the last character of the span (``end_col >= col``).
    code : str
        Stable identifier, such as ``"E104"`` or ``"W201"``.
    message : str
        What is wrong, in one sentence.
    hint : str
        What to do about it.
    """

    severity: Severity
    line: int
    col: int
    end_col: int
    code: str
    message: str
    hint: str = ""

    @property
    def is_error(self) -> bool:
        return self.severity is Severity.ERROR

    def format(self, path: str) -> str:
        """``PATH:LINE:COL: severity[CODE]: message`` followed by an indented hint line."""
        head = f"{path}:{self.line}:{self.col}: {self.severity.value}[{self.code}]: {self.message}"
        return f"{head}\n    hint: {self.hint}" if self.hint else head

    def to_dict(self) -> dict:
        d = asdict(self)
        d["severity"] = self.severity.value
        return d


def sort_key(d: Diagnostic) -> tuple[int, int, str]:
    return (d.line, d.col, d.code)


class Collector:
    """Collects diagnostics, locating them through the waypoints' token spans."""

    def __init__(self, wp: Waypoints):
        self.wp = wp
        self.items: list[Diagnostic] = []

    def add(self, sev: Severity, line: int, role: str, code: str, msg: str, hint: str) -> None:
        col, end = self.wp.span(line, role)
        self.items.append(Diagnostic(sev, max(line, 1), col, end, code, msg, hint))


def mm(v: float) -> str:
    """Metres as whole millimetres (absurd values in short scientific notation)."""
    return f"{v * 1000:.0f}" if abs(v) < 1e9 else f"{v * 1000:.4g}"


def metres(v: float) -> str:
    """Metres with two decimals (absurd values in short scientific notation)."""
    return f"{v:.2f}" if abs(v) < 1e9 else f"{v:.4g}"
