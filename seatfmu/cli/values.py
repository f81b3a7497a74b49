"""The command line's values checked before any work: numbers and their
ranges, counts against ``--max-runs``, frequency grids, ``--workers``,
``--scheduler``, ``--out`` (made and writable) and the ``--resume``
checkpoint. Each refusal is a UsageError naming the flag and the value."""

from __future__ import annotations

import math
import os
import re
import sys

from ..errors import UsageError
from ..lab import frequencies as grids
from ..lab.frequencies import MAX_FREQUENCY_HZ, MIN_FREQUENCY_HZ  # noqa: F401  (the commands' range)
from .options import MAX_WORKERS

from ..lab.ranges import MAX_AMPLITUDE_PP_M, MIN_DURATION_S  # noqa: E402,F401  (the one set of ranges)

CREATED: list = []  # output directories this command made (seatfmu.cli.main removes them again if left empty)


def number(text, what: str, lo: float = 0.0, hi: float = math.inf, low_open: bool = True) -> float:
    """A finite number in (lo, hi] (or [lo, hi]), else UsageError naming ``what`` and the value."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise UsageError(f"{what} must be a number, not {text!r}") from None
    if not math.isfinite(value):
        raise UsageError(f"{what} must be a finite number, not {text!r}")
    if value < lo or (low_open and value == lo) or value > hi:
        low = f"> {lo:g}" if low_open else f">= {lo:g}"
        raise UsageError(f"{what} {text!r} is out of range: need {low}" + (f" and <= {hi:g}" if hi < math.inf else ""))
    return value


def frequency(text, what: str) -> float:
    """One frequency (Hz) a sine run can have, e.g. --vehicle-frequency."""
    return number(text, what, MIN_FREQUENCY_HZ, MAX_FREQUENCY_HZ, low_open=False)


def floats(text: str, what: str, hi: float = math.inf) -> list[float]:
    """Comma-separated positive numbers, each at most ``hi``."""
    items = [v.strip() for v in str(text).split(",") if v.strip()]
    if not items:
        raise UsageError(f"{what} must be comma-separated numbers, not {text!r}")
    values = []
    for item in items:
        try:
            float(item)
        except ValueError:
            raise UsageError(f"{what} must be comma-separated numbers, not {text!r}") from None
        values.append(number(item, f"{what} value", 0.0, hi))
    return values


def amplitudes(text: str, what: str) -> list[float]:
    return floats(text, what, MAX_AMPLITUDE_PP_M)


def spectrum_name(text: str, files: bool = False) -> str:
    """A floor spectrum's name (case ignored), or with ``files`` a PSD .csv file."""
    from ..lab.excitation import spectrum_names

    if text.lower() not in [n.lower() for n in spectrum_names()] and not (files and text.lower().endswith(".csv")):
        raise UsageError(f"--spectrum {text!r}: not one of {', '.join(spectrum_names())}"
                         + (" nor a .csv file" if files else ""))
    return text


def duration(text, what: str = "--duration", hi: float = float("inf")) -> float:
    """A random record's length: at least 2 s."""
    value = number(text, what, 0.0, hi)
    if value < MIN_DURATION_S:
        raise UsageError(f"{what} {text:g}: a random test needs at least {MIN_DURATION_S:g} s")
    return value


def count(n: int, limit: int, what: str, flag: str = "--max-runs") -> None:
    """Refuse ``n`` (runs, cases) above ``limit``; ``what`` says what they are, e.g. "sweep: 228 runs"."""
    if limit < 1:
        raise UsageError(f"{flag} {limit}: must be at least 1")
    if n > limit:
        raise UsageError(f"{what} is more than {flag} {limit}; give {flag} {n} to run it anyway")


def frequencies(text: str, max_count: int | None = None, flag: str = "--frequencies") -> list[float]:
    """The grid of ``flag`` (seatfmu.lab.frequencies); more than ``max_count``
    frequencies is refused in terms of --max-runs, before the grid is made."""
    try:
        return grids.parse_frequencies(text, max_count)
    except grids.GridError as exc:
        if exc.key == "count":
            count(exc.value, max_count, f"{flag} {text!r}: {exc.value} frequencies")
        raise exc.at(flag=flag) from None


def step_timeout(args) -> float | None:
    """--step-timeout S (a positive number of seconds, at most a day), made this
    process's default for every pool of worker processes (seatfmu.fmu.watchdog)."""
    from ..fmu import watchdog

    value = getattr(args, "step_timeout", None)
    if value is not None:
        value = number(value, "--step-timeout", 0.0, 86400.0)
    watchdog.set_step_timeout(value)
    return value


def workers(value) -> int | None:
    if value is not None and not 1 <= value <= MAX_WORKERS:
        raise UsageError(f"--workers {value}: must be between 1 and {MAX_WORKERS}")
    return value


def scheduler(address: str | None) -> str | None:
    """A Dask scheduler address: [protocol://]host:port."""
    if address is None:
        return None
    m = re.fullmatch(r"(?:([a-z][a-z0-9+.-]*)://)?(\[[0-9a-fA-F:.]+\]|[A-Za-z0-9_.-]+):(\d+)", address.strip())
    if not m or not 0 < int(m.group(3)) < 65536:
        raise UsageError(f"--scheduler {address!r}: not a scheduler address (protocol://host:port, "
                         "e.g. tcp://10.0.0.5:8786)")
    return address.strip()


def out(args, flag: str = "--out", claim: bool = True, keep: tuple[str, ...] = ()):
    """Check --out before any computation (made, writable, and with ``claim``
    this command's: locked, holding nothing but its own earlier result;
    ``keep``: a log the command writes beside its result); remembers a
    directory made here, removed again if the command fails before writing."""
    from .. import results

    text = getattr(args, "out", None)
    existed = bool(text and str(text).strip()) and os.path.lexists(os.path.expanduser(str(text)))
    try:
        path = results.check_out(text, flag, command=args.command if claim else None, keep=keep)
    except results.OutputError as exc:
        raise UsageError(str(exc)) from None
    if not existed:
        CREATED.append(path)
    return path


def checkpoint(args, out, command: str, identity, mapping=None):
    """The run's checkpoint in --out (``--resume`` continues from it); a run on
    another FMU (``mapping``) is known by that FMU's checksum too."""
    from .. import results

    if mapping is not None:  # another FMU: its runs are not ours
        from ..fmu.mapping import file_sha256

        identity = {**identity, "fmu_sha256": file_sha256(mapping.path)}
    try:
        cp = results.Checkpoint(out, command, identity, resume=args.resume)
    except results.ResumeError as exc:
        raise exc.at(flag="--resume") from None
    if args.resume and not cp.resumed:
        print(f"note: --resume: no interrupted {command} in {out}, starting from the beginning", file=sys.stderr)
    elif cp.resumed:
        print(f"resuming: {len(cp.done)} finished points kept from {cp.path}", file=sys.stderr)
    return cp


def free(texts: list[str]) -> dict:
    """``--free NAME[=lo:hi],...`` (repeatable): {name: (lo, hi) or None for the
    default bounds} (seatfmu.fmu.parameters.parse_free)."""
    from ..fmu.parameters import ParameterError, parse_free

    try:
        return parse_free(texts)
    except ParameterError as exc:
        raise exc.at(flag="--free") from None
