"""One limit grammar, for verification plans and optimisation constraints.

A limit is ``"<= x"``, ``"< x"``, ``">= x"``, ``"> x"``, ``"== x"`` (exact:
for counts such as stop_impacts; use a range for a float) or ``"a..b"`` (an
inclusive range). A plan writes ``seat_value = "<= 1.1"``; an optimisation
constraint ``"seat_value <= 1.1"`` (:func:`parse_constraint`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from ..errors import UsageError

OPERATORS = ("<=", "<", ">=", ">", "==")
FORMS = '"<= x", "< x", ">= x", "> x", "== x" or "a..b"'
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_LIMIT = re.compile(rf"^\s*(?:(<=|<|>=|>|==)\s*({_NUMBER})|({_NUMBER})\s*\.\.\s*({_NUMBER}))\s*$")
_OPERATOR = re.compile(r"^\s*([<>=!~]+)\s*(.*?)\s*$")
_CONSTRAINT = re.compile(r"^\s*([A-Za-z_]\w*)\s*(.*?)\s*$")


class LimitError(UsageError, ValueError):
    """A limit that cannot be read; the message quotes it."""


@dataclass(frozen=True)
class Limit:
    """Bounds lo..hi (either may be infinite), each inclusive unless open."""

    text: str
    lo: float
    hi: float
    lo_open: bool = False
    hi_open: bool = False

    @property
    def op(self) -> str:
        """The operator of a one-sided or exact limit, ".." for a range."""
        if self.lo == -math.inf:
            return "<" if self.hi_open else "<="
        if self.hi == math.inf:
            return ">" if self.lo_open else ">="
        return "==" if self.lo == self.hi else ".."

    def holds(self, value) -> bool:
        if value is None or not math.isfinite(value):
            return False
        above = value > self.lo if self.lo_open else value >= self.lo
        below = value < self.hi if self.hi_open else value <= self.hi
        return above and below

    def margin(self, value) -> float:
        """Distance from the value to the nearest bound: positive inside,
        negative outside (0 on an inclusive bound; on an open one it fails)."""
        if value is None or not math.isfinite(value):
            return -math.inf
        return min(value - self.lo, self.hi - value)

    def violation(self, value) -> float:
        """0 when the limit holds, else the distance to the bound it misses
        relative to that bound (to 1 for a zero bound), plus 1e-12 so that a
        value on an open bound counts as violating."""
        if self.holds(value):
            return 0.0
        if value is None or not math.isfinite(value):
            return math.inf
        bound = self.lo if value - self.lo <= self.hi - value else self.hi
        return abs(value - bound) / (abs(bound) if bound != 0 else 1.0) + 1e-12

    def worst(self, values):
        """The value of ``values`` with the least margin (the worst case)."""
        return min(values, key=self.margin)

    def describe(self) -> str:
        """The limit as ``op value`` (``a..b`` for a range), numbers in %g."""
        return f"{self.lo:g}..{self.hi:g}" if self.op == ".." else f"{self.op} {self._bound():g}"

    def _bound(self) -> float:
        return self.hi if self.op in ("<=", "<", "==") else self.lo


def parse_limit(text) -> Limit:
    """A limit from its text (see the module docstring); LimitError if not."""
    if not isinstance(text, str):
        raise LimitError(f"a limit is a string such as \"<= 0.9\", \">= 1\", \"== 0\" or \"0.5..1.2\", not {text!r}")
    if "?" in text:
        raise LimitError(f"limit {text!r} is a placeholder: set it from your edition of the standard")
    m = _LIMIT.match(text)
    if not m:
        op = _OPERATOR.match(text)
        if op and op.group(1) not in OPERATORS:
            raise LimitError(f"limit {text!r}: unknown operator {op.group(1)!r} (one of {', '.join(OPERATORS)}, "
                             f"or a range a..b)")
        if op and not op.group(2):
            raise LimitError(f"limit {text!r} has no value: it is {FORMS}")
        raise LimitError(f"limit {text!r} is not {FORMS}")
    if m.group(1):
        x = float(m.group(2))
        if not math.isfinite(x):
            raise LimitError(f"limit {text!r}: {m.group(2)} is not a finite number")
        lo, hi, lo_open, hi_open = {"<=": (-math.inf, x, False, False), "<": (-math.inf, x, False, True),
                                    ">=": (x, math.inf, False, False), ">": (x, math.inf, True, False),
                                    "==": (x, x, False, False)}[m.group(1)]
        return Limit(text.strip(), lo, hi, lo_open, hi_open)
    lo, hi = float(m.group(3)), float(m.group(4))
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise LimitError(f"limit {text!r}: the bounds must be finite numbers")
    if lo > hi:
        raise LimitError(f"limit {text!r}: the lower bound exceeds the upper")
    return Limit(text.strip(), lo, hi)


def parse_constraint(text) -> tuple[str, Limit]:
    """``"METRIC LIMIT"``, e.g. ``"stop_impacts == 0"`` or ``"peak_seat
    0.8..1.5"``: the metric's name and its limit (the metric unchecked)."""
    form = '"METRIC OP VALUE" or "METRIC a..b", e.g. "max_abs_travel_m <= 0.03"'
    m = _CONSTRAINT.match(str(text))
    if not m or not m.group(2):
        raise LimitError(f"constraint {text!r} is not {form}")
    try:
        return m.group(1), parse_limit(m.group(2))
    except LimitError as exc:
        raise LimitError(f"constraint {text!r} is not {form}: {exc}") from None
