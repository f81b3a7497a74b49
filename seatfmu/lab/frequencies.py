"""Frequency grids: the one rule for the frequencies a sine test runs, for
the command line (``"0.5:8:0.1"``, ``"1,2.6,4"``) and for plans (a list or a
``{start, stop, step}`` table) alike.

A grid is ``start, start + step, ...`` up to ``stop`` inclusive; every
frequency lies within MIN_FREQUENCY_HZ..MAX_FREQUENCY_HZ: 200 samples a
cycle and at least 11 cycles a run, so a lower one takes years of simulated
time and a higher one millions of steps a run; the seat's response ends far
below 100 Hz. Errors name the value, never a command-line flag (the CLI adds
it); one too long for ``max_count`` has ``key == "count"`` and the count as
``value``, found before the grid is made.
"""

from __future__ import annotations

import math

from ..errors import UsageError
from .ranges import FREQUENCY_HZ

MIN_FREQUENCY_HZ, MAX_FREQUENCY_HZ = FREQUENCY_HZ  # (seatfmu.lab.ranges: the one set of ranges)


class GridError(UsageError, ValueError):
    """A frequency grid a sine test cannot run."""


def frequency_grid(start: float, stop: float, step: float) -> tuple[float, ...]:
    """start, start + step, ... up to stop inclusive (to 1e-9 of a step), each rounded to 1e-10 Hz."""
    n = math.floor((stop - start) / step + 1e-9) + 1
    return tuple(round(start + i * step, 10) for i in range(n))


def _in_range(value: float, what: str) -> float:
    if not MIN_FREQUENCY_HZ <= value <= MAX_FREQUENCY_HZ:
        raise GridError(f"{what} {value!r} is out of range: need >= {MIN_FREQUENCY_HZ:g} and "
                        f"<= {MAX_FREQUENCY_HZ:g}", value=value)
    return value


def _at_most(n: int, max_count: int | None, what: str) -> None:
    if max_count is not None and n > max_count:
        raise GridError(f"{what}: {n} frequencies, more than {max_count}", key="count", value=n)


def grid(start: float, stop: float, step: float, max_count: int | None = None, what: str = "") -> list[float]:
    """The checked grid ``start:stop:step`` (``what``: how an error names it, e.g. the text given)."""
    what = what or f"{start:g}:{stop:g}:{step:g}"
    if not all(math.isfinite(v) for v in (start, stop, step)):
        raise GridError(f"{what!r}: start, stop and step must be finite numbers", value=what)
    if not (0 < start <= stop and step > 0):
        raise GridError(f"{what!r}: need 0 < start <= stop and step > 0", value=what)
    for v in (start, stop):
        _in_range(v, f"{what!r}: frequency")
    _at_most(math.floor((stop - start) / step + 1e-9) + 1, max_count, repr(what))
    return list(frequency_grid(start, stop, step))


def checked(values, max_count: int | None = None) -> list[float]:
    """A list of frequencies, each a finite number in range."""
    out = []
    for v in values:
        if not math.isfinite(v):
            raise GridError(f"value {v!r} must be a finite number", value=v)
        out.append(_in_range(float(v), "value"))
    if not out:
        raise GridError("no frequency given")
    _at_most(len(out), max_count, "the list")
    return out


def parse_frequencies(text: str, max_count: int | None = None) -> list[float]:
    """``start:stop:step`` (inclusive) or a comma-separated list, in Hz; a
    grid of more than ``max_count`` frequencies is refused before it is made."""
    text = str(text)
    if ":" in text:
        parts = text.split(":")
        try:
            if len(parts) != 3:
                raise ValueError
            start, stop, step = (float(v) for v in parts)
        except ValueError:
            raise GridError(f"must be start:stop:step or a list, not {text!r}", value=text) from None
        return grid(start, stop, step, max_count, text)
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        values = []
    if not values:
        raise GridError(f"must be comma-separated numbers, not {text!r}", value=text)
    return checked(values, max_count)
