"""Command line: ``seatfmu sweep``, ``random``, ``study``, ``crosscheck``, ``verify``, ``exposure``,
``fit``, ``optimize``, ``body``, ``ssp``, ``fmu``, ``params``.

Every run writes its tables (CSV), ``summary.json``, PNG plots, the
``parameters.ssv`` used and, last, ``manifest.json`` (the checksum of every
file: a directory without it holds no complete result) to ``--out DIR``, and
prints a summary table. Before computing anything a command checks every
argument, the parameters (the FMU itself judges them, and its warnings are
shown) and that ``--out`` can take the result, and says how much work it will
do; an absurd amount is refused unless ``--max-runs`` (``--max-duration``)
allows it. A wrong argument ends with one line ``seatfmu: error: ...`` on
stderr and exit status 2; a run that fails, with one such line and status 1;
Ctrl-C with status 130 and SIGTERM with 143, the worker processes stopped and
the finished points kept for ``--resume`` (sweep, study, fit, optimize).
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import sys
from pathlib import Path

# the one error base (seatfmu.errors): main() maps every error to its exit status
from .errors import EXIT_FAILED, EXIT_UNUSABLE, RunError, SeatfmuError, UsageError
from .fmu import presets

EXIT_USAGE = EXIT_UNUSABLE
EXIT_INTERRUPTED = 130  # 128 + SIGINT
EXIT_TERMINATED = 143  # 128 + SIGTERM
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE, as a shell reports a command whose reader went away

# Frequencies a sine sweep can run: 200 samples a cycle and at least 11 cycles
# a run, so a lower one takes years of simulated time and a higher one
# millions of steps a run; the seat's response ends far below 100 Hz.
MIN_FREQUENCY_HZ, MAX_FREQUENCY_HZ = 0.01, 1000.0
MAX_AMPLITUDE_PP_M = 1.0  # a seat laboratory's shaker; beyond it the floor input is absurd
DEFAULT_MAX_RUNS = 5000  # sweep and crosscheck runs (one per amplitude and frequency)
DEFAULT_MAX_CASES = 1000  # study cases
DEFAULT_MAX_DURATION_S = 24 * 3600.0  # random test: the ISO 2631 (1985) table ends at 24 h
MAX_WORKERS = 256


class Terminated(BaseException):
    """SIGTERM, raised in the main thread like KeyboardInterrupt for SIGINT."""


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows an option's default after its help, unless the help already says
    it or there is none to show (a flag, an unset option, an empty list)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if ("default:" in text or "(default" in text or not action.option_strings
                or action.default is None or action.default is False or action.default == []
                or action.default is argparse.SUPPRESS):
            return text
        return f"{text} (default: %(default)s)"


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message):  # one line instead of argparse's usage block
        command = self.prog.partition(" ")[2]
        raise UsageError(f"{command}: {message}" if command else message)


def _number(text, what: str, lo: float = 0.0, hi: float = math.inf, low_open: bool = True) -> float:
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


def _floats(text: str, what: str, hi: float = math.inf) -> list[float]:
    items = [v.strip() for v in str(text).split(",") if v.strip()]
    if not items:
        raise UsageError(f"{what} must be comma-separated numbers, not {text!r}")
    values = []
    for item in items:
        try:
            float(item)
        except ValueError:
            raise UsageError(f"{what} must be comma-separated numbers, not {text!r}") from None
        values.append(_number(item, f"{what} value", 0.0, hi))
    return values


def _count(n: int, limit: int, what: str, flag: str = "--max-runs") -> None:
    """Refuse ``n`` (runs, cases) above ``limit``; ``what`` says what they are, e.g. "sweep: 228 runs"."""
    if limit < 1:
        raise UsageError(f"{flag} {limit}: must be at least 1")
    if n > limit:
        raise UsageError(f"{what} is more than {flag} {limit}; give {flag} {n} to run it anyway")


def parse_frequencies(text: str, max_count: int | None = None) -> list[float]:
    """``start:stop:step`` (inclusive) or a comma-separated list, in Hz,
    each within MIN_FREQUENCY_HZ..MAX_FREQUENCY_HZ; a grid of more than
    ``max_count`` frequencies is refused before it is made."""
    from .lab.sweep import frequency_grid

    what = "--frequencies"
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise UsageError(f"{what} must be start:stop:step or a list, not {text!r}")
        try:
            start, stop, step = (float(v) for v in parts)
        except ValueError:
            raise UsageError(f"{what} must be start:stop:step or a list, not {text!r}") from None
        if not all(math.isfinite(v) for v in (start, stop, step)):
            raise UsageError(f"{what} {text!r}: start, stop and step must be finite numbers")
        if not (0 < start <= stop and step > 0):
            raise UsageError(f"{what} {text!r}: need 0 < start <= stop and step > 0")
        for v in (start, stop):
            _number(v, f"{what} {text!r}: frequency", MIN_FREQUENCY_HZ, MAX_FREQUENCY_HZ, low_open=False)
        n = math.floor((stop - start) / step + 1e-9) + 1
        if max_count is not None:
            _count(n, max_count, f"{what} {text!r}: {n} frequencies")
        return list(frequency_grid(start, stop, step))
    values = _floats(text, what)
    for v in values:
        _number(v, f"{what} value", MIN_FREQUENCY_HZ, MAX_FREQUENCY_HZ, low_open=False)
    if max_count is not None:
        _count(len(values), max_count, f"{what}: {len(values)} frequencies")
    return values


def _amplitudes(text: str, what: str) -> list[float]:
    return _floats(text, what, MAX_AMPLITUDE_PP_M)


def _workers(value) -> int | None:
    if value is not None and not 1 <= value <= MAX_WORKERS:
        raise UsageError(f"--workers {value}: must be between 1 and {MAX_WORKERS}")
    return value


def _out(args, flag: str = "--out", claim: bool = True, keep: tuple[str, ...] = ()):
    """Check --out before any computation (made, writable, and with ``claim``
    this command's: locked, holding nothing but its own earlier result;
    ``keep``: a log the command writes beside its result); remembers a
    directory made here, removed again if the command fails before writing."""
    from . import results

    text = getattr(args, "out", None)
    existed = bool(text and str(text).strip()) and os.path.lexists(os.path.expanduser(str(text)))
    try:
        path = results.check_out(text, flag, command=args.command if claim else None, keep=keep)
    except results.OutputError as exc:
        raise UsageError(str(exc)) from None
    if not existed:
        _CREATED.append(path)
    return path


_CREATED: list = []  # output directories this command made (removed again if left empty)


def _checkpoint(args, out, command: str, identity):
    """The run's checkpoint in --out (``--resume`` continues from it)."""
    from . import results

    try:
        cp = results.Checkpoint(out, command, identity, resume=args.resume)
    except results.ResumeError as exc:
        raise UsageError(str(exc)) from None
    if args.resume and not cp.resumed:
        print(f"note: --resume: no interrupted {command} in {out}, starting from the beginning", file=sys.stderr)
    elif cp.resumed:
        print(f"resuming: {len(cp.done)} finished points kept from {cp.path}", file=sys.stderr)
    return cp


def _fmu_check(param_sets: list[dict], labels: list[str] | None = None) -> list[str]:
    """The FMU's own judgement of every parameter set (instantiate, set,
    initialise: every rule, those of the XML and those of the C core), before
    any run: UsageError with the FMU's message for the first refused one.
    Returns the FMU's warnings about them, each once."""
    from .fmu import FMIError, SeatFMU
    from .fmu.parameters import ParameterError

    warnings = []
    with SeatFMU(instance_name="check") as fmu:
        for i, params in enumerate(param_sets):
            try:
                fmu.start(params)
            except FMIError as exc:
                reason = exc.messages[-1].partition(": ")[2] if exc.messages else str(exc)
                what = labels[i] if labels else "parameters"
                raise UsageError(f"{what}: the FMU refuses them: {reason}") from None
            except ParameterError as exc:  # outside the model description's bounds
                raise UsageError(f"{labels[i] if labels else 'parameters'}: {exc}") from None
            for w in fmu.warnings():
                if w not in warnings:
                    warnings.append(w)
    for w in warnings:
        print(f"warning: {w}", file=sys.stderr)
    return warnings


def parse_overrides(pairs: list[str]) -> dict:
    """``NAME=VALUE`` pairs checked against the FMU's model description
    (read, not built or loaded)."""
    from .fmu.parameters import ParameterError, convert, unknown_hint, variables

    known = variables()
    out = {}
    for pair in pairs:
        name, sep, text = pair.partition("=")
        name, text = name.strip(), text.strip()
        if not sep or not name or not text:
            raise UsageError(f"--set expects NAME=VALUE, not {pair!r}")
        if name not in known:
            raise UsageError(f"--set {name}: unknown parameter; {unknown_hint(name, known)}")
        if name == "driver":  # a driver model comes with its masses and body parameters
            raise UsageError("--set driver: use --driver, which also sets the body model's parameters")
        try:
            out[name] = convert(name, text)
        except ParameterError as exc:
            raise UsageError(f"--set {exc}") from None
    return out


def _params(args) -> dict:
    """The run's parameter set: the FMU's start values, the seat preset,
    the driver preset, each ``--parameters`` file, then ``--set``."""
    from .fmu.parameters import ParameterError, resolve
    from .fmu.ssv import SSVError

    def load(flag, preset, kind=None):
        try:
            return presets.load(preset, kind)
        except SSVError as exc:
            raise UsageError(str(exc)) from None
        except ValueError as exc:
            raise UsageError(f"{flag}: {exc}") from None

    params = load("--preset", args.preset, "seat")
    # a preset file that sets the driver (a saved parameters.ssv) keeps it unless --driver is given
    if args.driver is not None or "driver" not in params:
        params.update(load("--driver", args.driver or "rigid", "driver"))
    for path in args.parameters:
        params.update(load("--parameters", path))
    params.update(parse_overrides(args.set))
    try:
        return resolve(params)
    except ParameterError as exc:
        raise UsageError(f"parameters: {exc}") from None


def _mapped(args):
    """The FMU of ``--fmu FILE [--mapping FILE.toml]`` under the lab's names
    (seatfmu.fmu.mapping): (spec, mapping), or (None, None) for this
    project's FMU when neither is given."""
    from .fmu.mapping import MappingError, MappingSpec, map_fmu, read_mapping

    if getattr(args, "fmu", None) is None and getattr(args, "mapping", None) is None:
        return None, None
    try:
        spec = read_mapping(args.mapping) if args.mapping is not None else MappingSpec()
    except MappingError as exc:
        raise exc.at(flag="--mapping") from None
    try:
        return spec, map_fmu(spec, args.fmu)
    except MappingError as exc:
        raise exc.at(flag="--fmu" if args.fmu is not None else "--mapping") from None


def _foreign_params(args, spec, mapping) -> dict:
    """Another FMU's parameter set: its start values, the mapping's parameter
    file and parameters, each --parameters file (read strictly against that
    FMU), then --set; our presets do not apply to it."""
    from .fmu import ssv
    from .fmu.mapping import MappingError, parameter_set

    if args.preset != "isri" or args.driver is not None:
        flag = "--preset" if args.preset != "isri" else "--driver"
        raise UsageError(f"{flag}: this project's presets do not apply to {Path(mapping.path).name}; "
                         "give its parameters with --parameters FILE.ssv or --set NAME=VALUE")
    layers = []
    for path in args.parameters:
        try:
            layers.append((f"--parameters {path}", ssv.read(path, fmu=mapping.path)))
        except ssv.SSVError as exc:
            raise UsageError(f"--parameters {path}: {exc}") from None
    sets = {}
    for pair in args.set:
        name, sep, text = pair.partition("=")
        if not sep or not name.strip() or not text.strip():
            raise UsageError(f"--set expects NAME=VALUE, not {pair!r}")
        sets[name.strip()] = text.strip()
    layers.append(("--set", sets))
    try:
        return parameter_set(spec, mapping, *layers)
    except MappingError as exc:
        raise UsageError(str(exc)) from None


def _run_params(args):
    """(params, mapping, foreign) of a command that runs a seat: our parameter
    set for our FMU (checked by the FMU), another FMU's own for another."""
    spec, mapping = _mapped(args)
    if mapping is None or mapping.native:
        params = _params(args)
        _fmu_check([params])
        return params, mapping, False
    params = _foreign_params(args, spec, mapping)
    for note in mapping.notes:  # once the run can start
        print(f"note: {note}", file=sys.stderr)
    return params, mapping, True


def _fmu_options(p: argparse.ArgumentParser) -> None:
    """--fmu, --mapping: any seat FMU instead of this project's."""
    p.add_argument("--fmu", default=None, metavar="FILE.fmu",
                   help="run on this FMI 2.0 Co-Simulation seat FMU (or our FMI 3.0 one) instead of this project's "
                        "(default: ours; "
                        "its variables as --mapping maps them, else by our names)")
    p.add_argument("--mapping", default=None, metavar="FILE.toml",
                   help="which variable of the FMU plays which role, unit scales, parameters: the keys of a "
                        "verification plan's [fmu] table (default: our variable names)")


def _fmu_title(mapping) -> str:
    """E.g. "LinearSeat.fmu" for a run on another FMU."""
    return Path(mapping.path).name


def _title(args, params: dict) -> str:
    """E.g. "SIFRA seat, two_dof driver" ("parameters.ssv, two_dof driver" for a preset file)."""
    from .fmu.parameters import code_name

    seat = f"{args.preset.upper()} seat" if args.preset in presets.available() else Path(args.preset).name
    return f"{seat}, {code_name('driver', params['driver'])} driver"


def _parameter_set(p: argparse.ArgumentParser, over: str | None = None) -> None:
    """--preset, --driver, --parameters, --set: the options every command builds its parameter set from;
    ``over``: a file whose own seat they replace or extend (exposure's duty file)."""
    seats, drivers = ", ".join(presets.seats()), ", ".join(presets.drivers())
    if over is None:
        p.add_argument("--preset", default="isri", metavar="NAME|FILE.ssv",
                       help=f"seat parameter set: {seats}, or any SSP parameter file (.ssv), "
                            "e.g. a run's parameters.ssv to rerun it (default: isri)")
        p.add_argument("--driver", default=None, metavar="NAME|FILE.ssv",
                       help=f"driver model: {drivers}, or an .ssv file (default: rigid, "
                            "or the driver the --preset file sets)")
        after = "--preset and --driver"
    else:
        p.add_argument("--preset", default=None, metavar="NAME|FILE.ssv",
                       help=f"seat parameter set instead of {over} preset: {seats}, or an .ssv file "
                            "(default: the file's, else isri)")
        p.add_argument("--driver", default=None, metavar="NAME|FILE.ssv",
                       help=f"driver model instead of {over} driver: {drivers}, or an .ssv file "
                            "(default: the file's, else rigid)")
        after = f"{over} parameter files"
    p.add_argument("--parameters", action="append", default=[], metavar="FILE.ssv",
                   help=f"SSP parameter file applied after {after}, before --set (repeatable)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="override any FMU parameter, by the names `seatfmu params` lists (repeatable)")


def _common(p: argparse.ArgumentParser) -> None:
    _parameter_set(p)
    p.add_argument("--out", required=True, metavar="DIR",
                   help="directory for CSV, JSON, PNG results and the parameters.ssv used")


def cmd_sweep(args) -> int:
    from .lab.sweep import SweepSettings, planned_work, sweep, summary_table, write_sweep

    amplitudes = _amplitudes(args.amplitudes_pp, "--amplitudes-pp")
    frequencies = parse_frequencies(args.frequencies, args.max_runs)
    vehicle = _number(args.vehicle_frequency, "--vehicle-frequency", MIN_FREQUENCY_HZ, MAX_FREQUENCY_HZ, False)
    _workers(args.workers)
    work = planned_work(amplitudes, frequencies, vehicle)
    _count(work["runs"], args.max_runs, f"sweep: {work['runs']} runs ({len(amplitudes)} amplitudes x "
                                        f"{len(frequencies)} frequencies)")
    out = _out(args)
    params, mapping, foreign = _run_params(args)
    print(f"sweep: {work['runs']} runs ({len(amplitudes)} amplitudes x {len(frequencies)} frequencies"
          f"{', + the vehicle frequency' if work['extra'] else ''}) and at most {work['refinement']} break-away "
          f"refinement runs, each at most {work['max_steps_per_run']} FMU steps", file=sys.stderr)
    identity = {"params": params, "amplitudes": amplitudes, "frequencies": frequencies,
                "vehicle_frequency": vehicle, "settings": SweepSettings().__dict__}
    if mapping is not None:  # another FMU: its runs are not ours
        from .fmu.mapping import file_sha256

        identity["fmu_sha256"] = file_sha256(mapping.path)
    cp = _checkpoint(args, out, "sweep", identity)
    result = sweep(params, amplitudes, frequencies, vehicle, workers=args.workers, checkpoint=cp, mapping=mapping)
    title = _fmu_title(mapping) if foreign else _title(args, params)
    files = write_sweep(result, out, title=title)
    cp.remove()
    print(f"Sine sweep, {title} "
          f"({len(frequencies)} frequencies {frequencies[0]:g}-{frequencies[-1]:g} Hz)")
    print(summary_table(result))
    for note in result.notes:
        print(f"note: {note}", file=sys.stderr)
    unsettled = [f for s in result.summary.values() for f in s["unsettled_frequencies_hz"]]
    if unsettled:
        print(f"warning: not steady within the time cap at {sorted(set(unsettled))} Hz", file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 0


def cmd_random(args) -> int:
    from .lab.excitation import spectrum_names
    from .lab.random_test import floor_record, random_test, summary_lines, write_random

    spectrum = args.spectrum if args.floor_csv is None else None  # a measured record has no target spectrum
    if spectrum is not None and spectrum.lower() not in [n.lower() for n in spectrum_names()] \
            and not spectrum.lower().endswith(".csv"):
        raise UsageError(f"--spectrum {spectrum!r}: not one of {', '.join(spectrum_names())} nor a .csv file")
    max_duration = _number(args.max_duration, "--max-duration")
    duration = _number(args.duration, "--duration", 0.0)
    if args.floor_csv is None:
        if duration < 2.0:
            raise UsageError(f"--duration {args.duration:g}: a random test needs at least 2 s")
        if duration > max_duration:
            gb = duration * 1000.0 * 8 / 1e9
            raise UsageError(f"--duration {args.duration:g} s: more than --max-duration {max_duration:g} s "
                             f"(a record of {duration * 1000.0:.3g} samples, {gb:.3g} GB); "
                             f"give --max-duration {args.duration:g} to run it anyway")
    if args.phi_max is not None:
        _number(args.phi_max, "--phi-max")
    if args.seed < 0:
        raise UsageError(f"--seed {args.seed}: must be a non-negative integer")
    out = _out(args)
    params, mapping, foreign = _run_params(args)
    try:  # the input record first: a bad file or spectrum is found before the FMU runs
        record = floor_record(spectrum, duration, 1000.0, args.seed, args.floor_csv, args.method, args.phi_max)
    except (OSError, ValueError) as exc:
        raise UsageError(str(exc)) from None
    if args.floor_csv is not None and record.n / record.fs > max_duration:
        raise UsageError(f"--floor-csv {args.floor_csv}: {record.n / record.fs:g} s is more than --max-duration "
                         f"{max_duration:g} s; give --max-duration to run it anyway")
    print(f"random: {record.n - 1} FMU steps ({(record.n - 1) / record.fs:g} s at {record.fs:g} Hz)",
          file=sys.stderr)
    del record
    try:
        result = random_test(params, spectrum=spectrum, duration=duration, seed=args.seed,
                             floor_csv=args.floor_csv, method=args.method, phi_max=args.phi_max, progress=True,
                             mapping=mapping)
    except (OSError, ValueError) as exc:
        raise RunError(str(exc)) from None
    title = _fmu_title(mapping) if foreign else _title(args, params)
    files = write_random(result, out, title=title)
    print(f"Random test, {title}, input {result.input_label}")
    print("\n".join(summary_lines(result)))
    for note in result.notes:
        print(f"note: {note}", file=sys.stderr)
    for w in result.metrics["warnings"]:
        print(f"warning: {w}", file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 0


def _vary(pairs: list[str], base: dict) -> dict:
    from .fmu.parameters import unknown_hint
    from .workflows.study import TIED, parse_values

    vary = {}
    for pair in pairs:
        name, sep, text = pair.partition("=")
        name = name.strip()
        if not sep or not name or not text.strip():
            raise UsageError(f"--vary expects NAME=v1,v2,... or NAME=x0.5,x1.5, not {pair!r}")
        if name not in base and name not in TIED:
            raise UsageError(f"--vary {name}: unknown parameter; {unknown_hint(name, [*base, *TIED])}")
        if name in vary:
            raise UsageError(f"--vary {name}: given twice")
        if not isinstance(base.get(name, 0.0), float):
            raise UsageError(f"--vary {name}: only numeric (Real) parameters can be varied")
        try:
            values = parse_values(text, float(base[TIED[name][0]] if name in TIED else base[name]))
        except (ValueError, IndexError):
            raise UsageError(f"--vary {name}: {text!r} is not a list of numbers or xFACTORs") from None
        for value, factor in values:
            if not math.isfinite(value) or (factor is not None and not math.isfinite(factor)):
                raise UsageError(f"--vary {name}: {text!r} holds a value that is not a finite number")
        base_value = float(base[TIED[name][0]] if name in TIED else base[name])
        odd = [v for v, factor in values if factor is None and base_value > 0 and 0 < v / base_value < 0.01]
        if odd:  # likely meant as factors: "K1A=0.75,1.25" is 0.75 N/m, "x0.75,x1.25" is 3675 N/m
            print(f"note: --vary {name}: {odd[0]:g} is an absolute value, {odd[0] / base_value:.3g} times the "
                  f"base {base_value:g}; write x{odd[0]:g} for a factor", file=sys.stderr)
        vary[name] = values
    return vary


def _scheduler(address: str | None) -> str | None:
    """A Dask scheduler address: [protocol://]host:port."""
    import re

    if address is None:
        return None
    m = re.fullmatch(r"(?:([a-z][a-z0-9+.-]*)://)?(\[[0-9a-fA-F:.]+\]|[A-Za-z0-9_.-]+):(\d+)", address.strip())
    if not m or not 0 < int(m.group(3)) < 65536:
        raise UsageError(f"--scheduler {address!r}: not a scheduler address (protocol://host:port, "
                         "e.g. tcp://10.0.0.5:8786)")
    return address.strip()


def cmd_study(args) -> int:
    from .lab.excitation import spectrum_names
    from .workflows.study import StudySettings, grid, one_at_a_time, plot_problems, run_study, write_study

    if args.spectrum.lower() not in [n.lower() for n in spectrum_names()]:
        raise UsageError(f"--spectrum {args.spectrum!r}: not one of {', '.join(spectrum_names())}")
    amplitude = _number(args.amplitude_pp, "--amplitude-pp", 0.0, MAX_AMPLITUDE_PP_M)
    vehicle = _number(args.vehicle_frequency, "--vehicle-frequency", MIN_FREQUENCY_HZ, MAX_FREQUENCY_HZ, False)
    scheduler = _scheduler(args.scheduler)
    _workers(args.workers)
    base, mapping, foreign = _run_params(args)
    vary = _vary(args.vary, base)
    if args.grid and not vary:
        raise UsageError("--grid needs --vary")
    if foreign and not vary:
        raise UsageError(f"--vary: the default variations are this project's parameters; name "
                         f"{_fmu_title(mapping)}'s")
    method = args.method
    if foreign and method == "linearized":  # our linearisation is our model's: the cases run on the FMU
        print(f"note: --method linearized: the equivalent linearisation is this project's model, not "
              f"{_fmu_title(mapping)}'s; every case runs on the FMU (method fmu)", file=sys.stderr)
        method = "fmu"
    n_cases = math.prod(len(v) for v in vary.values()) if args.grid else \
        1 + (sum(len(v) for v in vary.values()) if vary else 0)
    _count(n_cases, args.max_runs, f"study: {n_cases} cases")
    out = _out(args)
    cases = grid(base, vary) if args.grid else one_at_a_time(base, vary or None)
    if not foreign:  # one validation for every method: the FMU judges each case, as the FMU method would
        _fmu_check([base] + [c.params for c in cases],
                   ["parameters"] + [f"--vary: case {c.parameter} = {c.value}" for c in cases])
    settings = StudySettings(method=method, amplitude_pp=amplitude, spectrum=args.spectrum,
                             vehicle_frequency_hz=vehicle)
    print(f"study: {len(cases)} cases ({method})", file=sys.stderr)
    from dataclasses import asdict

    identity = {"cases": [[c.parameter, c.value, c.factor, c.params] for c in cases], "settings": asdict(settings)}
    if mapping is not None:  # another FMU: its cases are not ours
        from .fmu.mapping import file_sha256

        identity["fmu_sha256"] = file_sha256(mapping.path)
    cp = _checkpoint(args, out, "study", identity)
    try:
        rows = run_study(cases, settings, scheduler=scheduler, workers=args.workers, checkpoint=cp, mapping=mapping)
    except (OSError, TimeoutError) as exc:  # e.g. no scheduler at that address
        raise UsageError(f"--scheduler {args.scheduler}: {exc}") from None
    files = write_study(rows, out, settings, base=base, fmu=mapping.path if foreign else None)
    cp.remove()
    failed = [r for r in rows if r["error"]]
    print(f"Study ({method}), {len(rows)} cases around the {_fmu_title(mapping) if foreign else _title(args, base)}")
    from . import report

    print(report.format_table(rows, [("parameter", "parameter", ""), ("value", "value", ""),
                                     ("peak_seat", "seat peak", ".3f"), ("peak_seat_frequency_hz", "at (Hz)", ".2f"),
                                     ("seat_at_vehicle_frequency", "at veh. f", ".3f"),
                                     ("seat_value", "SEAT", ".3f"), ("max_abs_travel_m", "max |travel|", ".4f")]))
    for r in failed:
        print(f"failed: {r['parameter']} = {r['value']}: {r['error']}", file=sys.stderr)
    for note in plot_problems(rows):  # also written in the plot
        print(f"note: {note}", file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 1 if failed and len(failed) == len(rows) else 0


def cmd_crosscheck(args) -> int:
    from . import report, results
    from .analysis.crosscheck import crosscheck, summarise, write_crosscheck
    from .lab.sweep import planned_work

    amplitude = _number(args.amplitude_pp, "--amplitude-pp", 0.0, MAX_AMPLITUDE_PP_M)
    frequencies = parse_frequencies(args.frequencies, args.max_runs)
    _workers(args.workers)
    work = planned_work([amplitude], frequencies, frequencies[0])
    _count(work["runs"], args.max_runs, f"crosscheck: {work['runs']} runs")
    out = _out(args)
    params = _params(args)
    _fmu_check([params])
    print(f"crosscheck: {work['runs']} FMU runs and their linearisation", file=sys.stderr)
    rows = crosscheck(params, amplitude, frequencies, workers=args.workers, progress=True)
    summary = summarise(rows)
    # written whole or not at all, as every command's result (seatfmu.results)
    files = results.write(out, "crosscheck", lambda d: write_crosscheck(rows, d, params, amplitude),
                          known=("crosscheck.csv", "summary.json", "parameters.ssv"))
    print(report.format_table(rows, [("frequency_hz", "f (Hz)", ".2f"), ("seat_linearized", "seat lin.", ".4f"),
                                     ("seat_fmu", "seat FMU", ".4f"), ("seat_difference_pct", "diff (%)", "+.2f"),
                                     ("suspension_linearized", "susp. lin.", ".4f"),
                                     ("suspension_fmu", "susp. FMU", ".4f"),
                                     ("suspension_difference_pct", "diff (%)", "+.2f"),
                                     ("locked_fmu", "locked", "")]))
    if summary["sliding_from_hz"] is None:
        print("no frequency where both methods slide free of lock-up and stops")
    else:
        print(f"away from lock-up and stops (from {summary['sliding_from_hz']} Hz): seat within "
              f"{summary['max_seat_difference_pct_sliding']:.2f} %, suspension within "
              f"{summary['max_suspension_difference_pct_sliding']:.2f} %")
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 0


def _free(texts: list[str]) -> dict:
    """``--free NAME[=lo:hi],...`` (repeatable): {name: (lo, hi) or None for the default bounds}."""
    free = {}
    for item in (v.strip() for text in texts for v in text.split(",")):
        if not item:
            continue
        name, sep, span = item.partition("=")
        name = name.strip()
        if name in free:
            raise UsageError(f"--free {name}: given twice")
        if not sep:
            free[name] = None
            continue
        lo, colon, hi = span.partition(":")
        try:
            free[name] = (float(lo), float(hi))
        except ValueError:
            colon = ""
        if not colon:
            raise UsageError(f"--free {item!r}: expects NAME or NAME=lo:hi (e.g. K1A=2000:10000)")
    if not free:
        raise UsageError("--free: give the parameters to fit, e.g. --free K1A,C1A,FCD")
    return free


def _suggest_settings(args, data, fitting):
    """--suggest's candidates: --suggest-frequencies LO:HI and --suggest-amplitudes
    A,B,... (default: the sweep points' range and amplitudes, else the recovery
    example's 0.8-5 Hz at 1.25, 2.5 and 3.75 cm)."""
    if args.suggest < 0:
        raise UsageError(f"--suggest {args.suggest}: must be 1 or more")
    default = fitting.SuggestSettings()
    points = isinstance(data, fitting.SweepPoints)
    freqs = (float(data.frequency_hz.min()), float(data.frequency_hz.max())) if points else default.frequencies_hz
    amps = tuple(data.amplitudes()) if points else default.amplitudes_pp_m
    if args.suggest_frequencies:
        lo, colon, hi = args.suggest_frequencies.partition(":")
        try:
            freqs = (float(lo), float(hi))
        except ValueError:
            colon = ""
        if not colon or not (0 < freqs[0] < freqs[1] and math.isfinite(freqs[1])):
            raise UsageError(f"--suggest-frequencies {args.suggest_frequencies!r}: expects LO:HI in Hz, 0 < LO < HI")
    if args.suggest_amplitudes:
        try:
            amps = tuple(float(v) for v in args.suggest_amplitudes.split(",") if v.strip())
        except ValueError:
            amps = ()
        if not amps or not all(0 < a < 1 for a in amps):
            raise UsageError(f"--suggest-amplitudes {args.suggest_amplitudes!r}: expects peak-to-peak floor "
                             "displacements in m, e.g. 0.0125,0.025")
    if freqs[0] == freqs[1]:
        freqs = (freqs[0] / 1.5, freqs[1] * 1.5)
    return fitting.SuggestSettings(frequencies_hz=freqs, amplitudes_pp_m=amps)


def cmd_fit(args) -> int:
    """``seatfmu fit``: the free parameters of a parameter set fitted to measurements."""
    from .lab.measurements import MeasurementError, channel_map, load
    from .workflows import fit as fitting

    try:
        data = load(args.data, channel_map(args.channels) if args.channels else None)
    except MeasurementError as exc:
        raise UsageError(str(exc)) from None
    free = _free(args.free)
    if args.seed < 0:
        raise UsageError(f"--seed {args.seed}: must be a non-negative integer")
    if args.starts < 0:
        raise UsageError(f"--starts {args.starts}: must be 0 or more")
    scheduler = _scheduler(args.scheduler)
    _workers(args.workers)
    base, mapping, foreign = _run_params(args)
    settings = fitting.FitSettings(starts=args.starts, seed=args.seed)
    suggest_settings = _suggest_settings(args, data, fitting)
    if foreign and args.suggest:
        raise UsageError(f"--suggest: its candidates are judged on this project's model, not on "
                         f"{_fmu_title(mapping)}")
    try:
        bounds = fitting.check(data, base, free, settings, mapping)
    except fitting.FitError as exc:
        raise UsageError(str(exc)) from None
    out = _out(args, keep=(fitting.LOG,))
    kind = "sweep points" if isinstance(data, fitting.SweepPoints) else "a time record"
    print(f"fit: {', '.join(bounds)} to {kind} ({args.data}); {args.starts} Latin hypercube starts "
          f"(seed {args.seed})", file=sys.stderr)
    identity = {"data": {k: (v.tolist() if hasattr(v, "tolist") else v) for k, v in vars(data).items()
                         if k != "path"},
                "params": base, "free": bounds, "settings": settings.__dict__}
    if mapping is not None:  # another FMU: its evaluations are not ours
        from .fmu.mapping import file_sha256

        identity["fmu_sha256"] = file_sha256(mapping.path)
    cp = _checkpoint(args, out, "fit", identity)
    try:
        result = fitting.fit(data, base, free, settings, workers=args.workers, scheduler=scheduler, checkpoint=cp,
                             progress=True, log_file=out / fitting.LOG, mapping=mapping)
    except fitting.FitError as exc:
        raise RunError(str(exc)) from None
    except (OSError, TimeoutError) as exc:  # e.g. no scheduler at that address
        if scheduler is None:
            raise
        raise UsageError(f"--scheduler {args.scheduler}: {exc}") from None
    suggestion = None
    if args.suggest:
        print(f"fit: choosing {args.suggest} measurements among {len(suggest_settings.amplitudes_pp_m)} amplitudes x "
              f"{suggest_settings.n_frequencies} frequencies x {len(suggest_settings.quantities)} quantities",
              file=sys.stderr)
        try:
            suggestion = fitting.suggest(result, args.suggest, suggest_settings, settings, workers=args.workers,
                                         scheduler=scheduler)
        except fitting.FitError as exc:
            raise RunError(str(exc)) from None
    seat = _fmu_title(mapping) if foreign else _title(args, base)
    title = f"seatfmu fit: {seat}, to {Path(args.data).name}"
    files = fitting.write_fit(result, data, out, title=title, suggestion=suggestion,
                              fmu=mapping.path if foreign else None)
    cp.remove()
    print(f"Fit of {seat} to {args.data}: rms log residual {result.rms_log_residual:.4f}")
    print(fitting.parameter_table(result))
    for a, e in result.per_amplitude.items():
        print(f"  {a}: rms log residual {e['rms_log_residual']:.4f} over {e['points']} points")
    print(f"evaluations: {result.evaluations['linearized']} linearised, {result.evaluations['fmu']} FMU "
          f"({result.evaluations['fmu_runs']} runs, {result.evaluations['from_checkpoint']} from the checkpoint, "
          f"{result.evaluations['failed']} failed)")
    if suggestion is not None:
        print(f"suggested: {suggestion['points'].n} measurements (suggested.csv); predicted standard errors with "
              "them: " + "; ".join(f"{k} {a:.4g} -> {b:.4g}" for k, (a, b) in suggestion["stderr"].items()))
    for w in result.warnings:
        print(f"warning: {w}", file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 0


def cmd_verify(args) -> int:
    """``seatfmu verify``: its generic arguments checked here, the plan by seatfmu.workflows.verify."""
    from .workflows import verify
    from .workflows.plan import PlanError, resolve_plan

    try:  # a file, or a shipped plan's name
        args.plan = str(resolve_plan(args.plan))
    except PlanError as exc:
        raise UsageError(str(exc)) from None
    _workers(args.workers)
    if args.out is not None:
        _out(args, claim=False)  # verify keeps its own result directory (its manifest, its jobs)
    if args.baseline is not None and not Path(args.baseline).is_dir():
        raise UsageError(f"--baseline {args.baseline}: no such directory")
    if args.fmu is not None and not Path(args.fmu).exists():
        raise UsageError(f"--fmu {args.fmu}: no such file")
    return verify.verify_command(args)


def cmd_fmu(args) -> int:
    """``seatfmu fmu``: the FMU's path (``--fmi 3``: the FMI 3.0 one), or a copy of it at
    ``--out FILE`` (for another tool), after either install form: a checkout (editable install) builds it into build/, an
    installed package carries a prebuilt one inside the package."""
    import shutil
    import tempfile

    from .fmu import fmu_path
    from .locations import in_checkout

    if args.rebuild and not in_checkout():
        raise UsageError(f"--rebuild: this seatfmu is an installed package and carries a prebuilt FMU "
                         f"({fmu_path()}); nothing here to rebuild it from: reinstall the package to rebuild "
                         "(pip install --force-reinstall PATH-TO-CHECKOUT), or install a checkout editable "
                         "(pip install -e .), where --rebuild works")
    target = None
    if args.out is not None:
        target = Path(os.path.expanduser(str(args.out).strip())) if str(args.out).strip() else None
        if target is None or target.is_dir() or str(args.out).endswith(("/", os.sep)):
            raise UsageError(f"--out {args.out!r}: give a file name (e.g. SeatSuspension.fmu), not a directory")
        if not target.parent.is_dir():
            raise UsageError(f"--out {args.out}: no such directory {target.parent}")
        if not os.access(target.parent, os.W_OK):
            raise UsageError(f"--out {args.out}: directory {target.parent} is not writable")
    path = fmu_path(rebuild=args.rebuild, fmi_version=args.fmi)
    if target is None:
        print(path)
        return 0
    # a temporary name beside the target, then one rename: the target is the whole FMU or untouched
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    os.close(fd)
    try:
        shutil.copyfile(path, tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, target)
    except BaseException:
        os.unlink(tmp)
        raise
    print(target)
    return 0


def _guard(p: argparse.ArgumentParser, default: int, what: str) -> None:
    p.add_argument("--max-runs", type=int, default=default, metavar="N",
                   help=f"refuse to start more than N {what} (default: {default})")


def cmd_ssp(args) -> int:
    """An SSP 1.0 package: the FMU with the run's parameter set bound to it."""
    from .fmu import ssp
    from .fmu.parameters import code_name

    params = _params(args)
    name = Path(args.preset).stem if args.preset not in presets.available() else args.preset
    try:
        path = ssp.write(args.out, params, name=f"{name}_{code_name('driver', params['driver'])}",
                         description=_title(args, params), stop_time=args.stop_time, step_size=args.step_size)
    except (ssp.SSPError, OSError) as exc:
        raise UsageError(f"--out {args.out}: {exc}") from None
    print(path)
    return 0


def cmd_params(args) -> int:
    """``seatfmu params``: every FMU parameter with its unit, value (the FMU's
    start value, or the value the given presets and --set make), min, max and
    description, from the model description: the names --set, --vary, --free
    and a plan's parameters take."""
    import shutil
    import textwrap

    from .fmu.parameters import code_name, describe

    params = _params(args)
    given = args.preset != "isri" or args.driver is not None or args.parameters or args.set

    def text(row, key):
        v = row[key]
        if v is None:
            return "-"
        if key in ("value", "start") and "Codes:" in row["description"]:
            return f"{v} ({code_name(row['name'], v)})"
        return f"{v:g}" if isinstance(v, float) else str(v)

    rows = describe(params)
    value = "value" if given else "start"
    heads = {"name": "name", "unit": "unit", value: value, "min": "min", "max": "max"}
    cells = [[text(r, k) if k not in ("name", "unit") else (r[k] or "-") for k in heads] for r in rows]
    widths = [max(len(h), *(len(c[i]) for c in cells)) for i, h in enumerate(heads.values())]
    lead = sum(widths) + 2 * len(widths)
    # the description wrapped in its column; a narrow terminal still gets 40 characters of it
    room = max(40, shutil.get_terminal_size((120, 24)).columns - lead - 1)
    print(f"{len(rows)} parameters of the FMU ({_title(args, params)}); set them with --set NAME=VALUE, "
          "in a plan's parameters or in an .ssv file")
    print("  ".join(h.ljust(w) for h, w in zip(heads.values(), widths)) + "  description")
    print("  ".join("-" * w for w in widths) + "  " + "-" * min(room, 11))
    for r, c in zip(rows, cells):
        lines = textwrap.wrap(r["description"], room) or [""]
        print("  ".join(v.ljust(w) if i < 2 else v.rjust(w) for i, (v, w) in enumerate(zip(c, widths)))
              + "  " + lines[0])
        for more in lines[1:]:
            print(" " * lead + more)
    return 0


def cmd_optimize(args) -> int:
    """``seatfmu optimize``: the design that minimises a ride metric under constraints
    (seatfmu.workflows.optimize). An infeasible problem writes its result (the
    least-violating design, ``feasible: false``) and ends with status 1."""
    from dataclasses import asdict

    import optuna

    from .lab.excitation import spectrum_names
    from .workflows import optimize as opt

    spectra = args.spectrum or ["class2"]
    for s in spectra:
        if s.lower() not in [n.lower() for n in spectrum_names()]:
            raise UsageError(f"--spectrum {s!r}: not one of {', '.join(spectrum_names())}")
    if args.objective not in opt.OBJECTIVES:
        raise UsageError(f"--objective {args.objective!r}: not one of {', '.join(opt.OBJECTIVES)}")
    if args.pareto is not None and args.pareto not in opt.METRICS:
        raise UsageError(f"--pareto {args.pareto!r}: unknown metric (known: {', '.join(opt.METRICS)})")
    if args.pareto == args.objective:
        raise UsageError(f"--pareto {args.pareto}: is the objective itself; give a second metric")
    duration = _number(args.duration, "--duration", 0.0, DEFAULT_MAX_DURATION_S)
    if duration < 2.0:
        raise UsageError(f"--duration {args.duration:g}: a random test needs at least 2 s")
    amplitude = _number(args.amplitude_pp, "--amplitude-pp", 0.0, MAX_AMPLITUDE_PP_M)
    vehicle = _number(args.vehicle_frequency, "--vehicle-frequency", MIN_FREQUENCY_HZ, MAX_FREQUENCY_HZ, False)
    frequencies = parse_frequencies(args.frequencies, args.max_runs)
    for flag, n, lo in (("--trials", args.trials, 1), ("--screen-trials", args.screen_trials, 0),
                        ("--robust-seeds", args.robust_seeds, 0), ("--seed", args.seed, 0)):
        if n < lo:
            raise UsageError(f"{flag} {n}: must be at least {lo}")
    _count(args.trials, args.max_runs, f"optimize: {args.trials} FMU trials")
    scheduler = _scheduler(args.scheduler)
    _workers(args.workers)
    base, mapping, foreign = _run_params(args)
    try:
        free = opt.parse_free(",".join(args.free), base, mapping.path if foreign else None)
        constraints = [opt.parse_constraint(c) for c in args.constraint]
    except opt.ProblemError as exc:
        raise UsageError(str(exc)) from None
    loads = [("base", ())]
    if args.plan is not None:
        from .workflows.plan import PlanError, load_plan

        try:
            plan = load_plan(args.plan)
        except PlanError as exc:
            raise UsageError(str(exc)) from None
        loads = [(ld.name, tuple(sorted(ld.parameters.items()))) for ld in plan.loads]
    out = _out(args)
    corners = [{**base, **{f.name: getattr(f, side) for f in free}} for side in ("lo", "hi")]
    if not foreign:
        _fmu_check([base] + [{**base, **dict(o)} for _, o in loads] + corners,
                   ["parameters"] + [f"--plan load {n!r}" for n, _ in loads] +
                   ["--free: every lower bound", "--free: every upper bound"])
    problem = opt.Problem(base=base, free=tuple(free), objective=args.objective, constraints=tuple(constraints),
                          spectra=tuple(spectra), loads=tuple(loads), combine=args.combine, duration_s=duration,
                          seed=args.seed, amplitude_pp=amplitude, frequencies_hz=tuple(frequencies),
                          vehicle_frequency_hz=vehicle, pareto=args.pareto, mapping=mapping)
    try:
        opt.check_outputs(problem)
    except opt.ProblemError as exc:
        raise exc.at(flag="--constraint") from None
    screen = 0 if foreign else args.screen_trials
    print(f"optimize: {screen} linearised screen trials, then {args.trials} FMU trials "
          f"({len(loads)} loads x {len(spectra)} spectra, {duration:g} s records) and the robustness check",
          file=sys.stderr)
    identity = {k: v for k, v in asdict(problem).items() if k != "mapping" or v is not None}
    if mapping is not None:  # another FMU: its trials are not ours
        from .fmu.mapping import file_sha256

        identity["mapping"] = {"path": mapping.path, "sha256": file_sha256(mapping.path)}
    cp = _checkpoint(args, out, "optimize", {"problem": identity, "trials": args.trials,
                                             "screen_trials": args.screen_trials, "robust_seeds": args.robust_seeds,
                                             "batch": opt.BATCH, "optuna": optuna.__version__})
    try:
        res = opt.optimize(problem, trials=args.trials, screen_trials=args.screen_trials,
                           workers=args.workers, scheduler=scheduler,
                           checkpoint=cp, robust_seeds=args.robust_seeds, progress=True)
    except (OSError, TimeoutError) as exc:  # e.g. no scheduler at that address
        raise UsageError(f"--scheduler {args.scheduler}: {exc}") from None
    except RuntimeError as exc:
        raise RunError(str(exc)) from None
    files = opt.write_optimize(res, out)
    cp.remove()
    s = opt.summary(res)
    print(f"Optimisation of {args.objective}, {_fmu_title(mapping) if foreign else _title(args, base)}: "
          f"{s['status']}")
    print(f"  best (trial {s['best']['trial']}): " +
          ", ".join(f"{k} = {v:.6g}" for k, v in s["best"]["parameters"].items()))
    print(f"  {args.objective}: {s['best']['objective']:.4f} (baseline {s['baseline']['objective']:.4f}, "
          f"{s['gain_pct']:+.1f} % gained)")
    for c in s["best"]["constraints"]:
        print(f"  {c['constraint']}: {c['value']:.5g} (margin {c['margin']:+.3g}){'' if c['met'] else '  VIOLATED'}")
    rob = s["robustness"]
    if rob.get("objective_spread"):
        sp = rob["objective_spread"]
        print(f"  robustness: {args.objective} {sp['min']:.4f}-{sp['max']:.4f} over seeds {rob['seeds']}"
              f"{'' if rob['constraints_hold_everywhere'] else '; a constraint fails in a robustness case'}")
    for w in res.warnings + ([rob["flag"]] if rob.get("flag") else []):
        print(f"warning: {w}", file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in files.values()))
    if not res.feasible:
        print(f"seatfmu: error: infeasible: no design met every constraint in {args.trials} FMU trials; the "
              f"least-violating one (trial {s['best']['trial']}, relative violation {s['best']['violation']:.3g}) "
              f"is in {files['optimum']} and {files['best']}", file=sys.stderr)
        return EXIT_FAILED
    return 0


def _exposure_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("duty", metavar="DUTY.toml", help="duty cycle: the seat and the tasks of a working day")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="directory for exposure.json, exposure_tasks.csv, exposure.png and parameters.ssv")
    _parameter_set(p, over="the duty file's [seat]")


def cmd_exposure(args) -> int:
    """``seatfmu exposure``: 0 when the day is judged (whatever the verdict), 2 for a bad duty file,
    1 when a task's record cannot be run (seatfmu.workflows.exposure)."""
    from .workflows import exposure

    out = _out(args)
    duty = exposure.load_duty(args.duty)
    seat = exposure.override_seat(duty.seat, args.preset, args.driver, args.parameters, parse_overrides(args.set))
    params = exposure.seat_parameters(seat)
    exposure.check_records(duty)
    n = sum(not t.idle for t in duty.tasks)
    print(f"exposure: {n} random tests ({len(duty.tasks) - n} idle tasks)", file=sys.stderr)
    try:
        result = exposure.run_duty(duty, params)
    except (OSError, ValueError) as exc:  # a task's record the random test refuses (rate, values, file)
        raise RunError(f"{duty.path}: {' '.join(str(exc).split())}") from None
    files = exposure.write_exposure(result, out)
    print(f"Daily exposure, {duty.title}")
    print("\n".join(exposure.summary_lines(result)))
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 0


def _body_arguments(p: argparse.ArgumentParser) -> None:
    from .analysis.body import CHECK_FREQUENCIES_HZ

    p.add_argument("--driver", default="four_dof", metavar="NAME|FILE.ssv",
                   help=f"body model: {', '.join(presets.drivers())}, or an .ssv file (default: four_dof)")
    p.add_argument("--parameters", action="append", default=[], metavar="FILE.ssv",
                   help="SSP parameter file applied after --driver, before --set (repeatable)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="override any FMU parameter (repeatable)")
    p.add_argument("--frequencies", default="0.5:20:0.1", metavar="START:STOP:STEP",
                   help="frequency grid of the linear model (Hz), inclusive, or a list (default: 0.5:20:0.1)")
    p.add_argument("--check-frequencies", default=",".join(f"{f:g}" for f in CHECK_FREQUENCIES_HZ), metavar="F,F,...",
                   help="frequencies of the FMU sine runs that check the linear model")
    p.add_argument("--no-fmu-check", action="store_true", help="linear model only, no FMU runs")
    p.add_argument("--head", type=int, default=None, metavar="N",
                   help="body mass taken as the head for the STHT (default: the last of a body tree; 0: none)")
    p.add_argument("--out", required=True, metavar="DIR", help="directory for body.csv, body.json, body.png")
    p.set_defaults(preset="isri")  # the seat is made rigid; its preset only fills the other parameters


def cmd_body(args) -> int:
    """``seatfmu body``: the body alone on a rigid seat (seatfmu.analysis.body)."""
    from .analysis import body
    from .fmu.parameters import code_name

    params = _params(args)
    frequencies = parse_frequencies(args.frequencies)
    check = None if args.no_fmu_check else _floats(args.check_frequencies, "--check-frequencies")
    out = _out(args)
    try:
        lin, comparison, fmu_check = body.analyse(params, frequencies, args.head, check)
    except body.BodyError as exc:
        raise exc.at(flag="--head" if exc.key == "head" else None) from None
    name = args.driver if args.driver in presets.available() else Path(args.driver).name
    title = f"{name} body ({code_name('driver', params['driver'])}) on a rigid seat"
    files = body.write_body(out, lin, comparison, fmu_check, body.rigid_seat(params), title)
    data = body.summary(lin, comparison)
    print(title)
    print("\n".join(body.summary_lines(data)))
    check_data = data.get("fmu_check") or {}
    worst = max((v for v in (check_data.get("max_apparent_mass_difference_pct"),
                             check_data.get("max_stht_difference_pct")) if v is not None), default=0.0)
    if worst > 1.0:
        print(f"warning: the FMU differs from the linear model by up to {worst:.3g} % (see body_fmu_check.csv)",
              file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 0


def build_parser() -> argparse.ArgumentParser:
    from . import __version__
    from .lab.excitation import THESIS_CLASSES, spectrum_names
    from .lab.sweep import DEFAULT_AMPLITUDES_PP, DEFAULT_FREQUENCY_GRID, DEFAULT_VEHICLE_FREQUENCY_HZ
    from .workflows.study import DEFAULT_FACTORS, DEFAULT_VARY

    grid = ":".join(f"{v:g}" for v in DEFAULT_FREQUENCY_GRID)
    spectra = ", ".join(spectrum_names())
    parser = _Parser(prog="seatfmu", description="Driver seat-suspension FMU: laboratory tests")
    parser.add_argument("--version", action="version", version=f"seatfmu {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("sweep", help="laboratory sine sweep: transmissibility")
    _common(p)
    p.add_argument("--amplitudes-pp", default=",".join(f"{a:g}" for a in DEFAULT_AMPLITUDES_PP), metavar="A,B,...",
                   help="floor displacement peak-to-peak amplitudes (m)")
    p.add_argument("--frequencies", default=grid, metavar="START:STOP:STEP",
                   help="frequency grid (Hz), inclusive, or a comma-separated list")
    p.add_argument("--vehicle-frequency", type=float, default=DEFAULT_VEHICLE_FREQUENCY_HZ, metavar="HZ",
                   help="frequency at which to report the transmissibility (Hz)")
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: all cores)")
    _guard(p, DEFAULT_MAX_RUNS, "runs (one per amplitude and frequency)")
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted sweep in --out from its finished runs (same result)")
    _fmu_options(p)
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("random", help="random cab-floor vibration: PSDs and ride metrics")
    _common(p)
    p.add_argument("--spectrum", default="class2", metavar="NAME|PSD.csv",
                   help=f"target floor PSD: {spectra} (case ignored), or a CSV of frequency_hz,psd "
                        "(default: class2; not used with --floor-csv)")
    p.add_argument("--phi-max", type=float, default=None, metavar="V",
                   help="peak PSD of the thesis classes ((m/s2)2/Hz; default: the class's own, " +
                        ", ".join(f"{k} {v['phi_max']:g}" for k, v in THESIS_CLASSES.items()) + ")")
    p.add_argument("--duration", type=float, default=120.0, help="record length (s)")
    p.add_argument("--seed", type=int, default=0, help="seed of the synthesis")
    p.add_argument("--method", default="sines", choices=["sines", "gaussian"],
                   help="synthesis: sum of sines with random phases (thesis) or filtered Gaussian noise")
    p.add_argument("--floor-csv", default=None, metavar="PATH",
                   help="measured floor acceleration (columns time_s,a_floor) instead of a spectrum "
                        "(default: none, the record is synthesised from --spectrum)")
    p.add_argument("--max-duration", type=float, default=DEFAULT_MAX_DURATION_S, metavar="S",
                   help=f"refuse a longer record (default: {DEFAULT_MAX_DURATION_S:g} s; 8 bytes a sample)")
    _fmu_options(p)
    p.set_defaults(func=cmd_random)

    p = sub.add_parser("study", help="parametric study (one at a time or grid) on Dask")
    _common(p)
    p.add_argument("--method", default="linearized", choices=["linearized", "fmu"],
                   help="metrics by equivalent linearisation (fast) or by FMU simulation")
    p.add_argument("--vary", action="append", default=[], metavar="NAME=v1,v2,...",
                   help="values, or factors of the preset value as x0.5,x1.5 (repeatable); default: "
                        f"{', '.join(DEFAULT_VARY)} by {', '.join(f'x{f:g}' for f in DEFAULT_FACTORS)}")
    p.add_argument("--grid", action="store_true", help="every combination of the --vary values")
    p.add_argument("--amplitude-pp", type=float, default=0.025, help="sine amplitude for harmonic metrics (m)")
    p.add_argument("--spectrum", default="class2", metavar="NAME",
                   help=f"floor spectrum for the random metrics: {spectra} (case ignored)")
    p.add_argument("--vehicle-frequency", type=float, default=DEFAULT_VEHICLE_FREQUENCY_HZ, metavar="HZ",
                   help="frequency at which to report the transmissibility (Hz)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="address of a running Dask scheduler (default: a local cluster)")
    p.add_argument("--workers", type=int, default=None, help="local cluster workers (default: all cores)")
    _guard(p, DEFAULT_MAX_CASES, "cases")
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted study in --out from its finished cases (same result)")
    _fmu_options(p)
    p.set_defaults(func=cmd_study)

    p = sub.add_parser("crosscheck", help="the same sweep linearised and by the FMU, difference per frequency",
                       description="The same sweep by this project's equivalent linearisation and by its FMU, "
                                   "difference per frequency. On this project's FMU only (it needs our model's "
                                   "linearisation): no --fmu.")
    _common(p)
    p.add_argument("--amplitude-pp", type=float, default=0.025, help="peak-to-peak floor displacement (m)")
    p.add_argument("--frequencies", default=grid, metavar="START:STOP:STEP",
                   help="frequency grid (Hz), inclusive, or a comma-separated list")
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: all cores)")
    _guard(p, DEFAULT_MAX_RUNS, "FMU runs (one per frequency)")
    p.set_defaults(func=cmd_crosscheck)

    p = sub.add_parser("fit", help="fit parameters to measured transmissibility points or a time record")
    p.add_argument("data", metavar="DATA",
                   help="sweep points (frequency_hz,amplitude_pp_m,quantity,transmissibility[,phase_deg][,point]) "
                        "or a time record (time_s,a_floor,a_seat[,travel_m]) as CSV, or a laboratory file: "
                        "UFF dataset 58 (.uff, .unv), MATLAB (.mat), NI TDMS (.tdms), HDF5 (.h5, .hdf5)")
    p.add_argument("--channels", metavar="ROLE=NAME,...|MAP.toml",
                   help="which channel of a laboratory file is which: roles floor, seat, suspension, travel, time, "
                        "frequency, amplitude_pp_m (a channel or a number); default: a channel named as its role")
    from .workflows.fit import PHYSICAL_RANGES, RANGE_FACTOR

    p.add_argument("--free", action="append", required=True, metavar="NAME[=lo:hi],...",
                   help="the parameters to fit, each with its bounds or the default physical range (repeatable); "
                        "default ranges: " + ", ".join(f"{k} {lo:g}:{hi:g}" for k, (lo, hi) in
                                                       PHYSICAL_RANGES.items()) +
                        f", any other Real parameter its value /{RANGE_FACTOR:g} to x{RANGE_FACTOR:g}; always "
                        "widened to hold half to twice the value, within the model's min and max")
    _common(p)
    p.add_argument("--starts", type=int, default=8, help="Latin hypercube starts of the linearised stage")
    p.add_argument("--seed", type=int, default=0, help="seed of the Latin hypercube")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="address of a running Dask scheduler (default: a local cluster)")
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes for the FMU runs (default: all cores; 1: this process)")
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted fit in --out from its finished FMU evaluations (same result)")
    p.add_argument("--suggest", type=int, default=0, metavar="N",
                   help="propose the N measurements that would most shrink the parameter uncertainty "
                        "(D-optimal), written to suggested.csv")
    p.add_argument("--suggest-frequencies", metavar="LO:HI",
                   help="the shaker table's frequency range for --suggest (Hz; default: the data's)")
    p.add_argument("--suggest-amplitudes", metavar="A,B,...",
                   help="the amplitudes for --suggest (m peak-to-peak; default: the data's)")
    _fmu_options(p)
    p.set_defaults(func=cmd_fit)

    from .workflows import verify

    p = sub.add_parser("verify", help="run a verification plan on a seat FMU (exit 0 pass, 1 fail, 2 unusable)")
    verify.add_arguments(p)
    p.set_defaults(func=cmd_verify)

    p = sub.add_parser("exposure", help="daily vibration exposure of a duty cycle: A(8) and VDV against "
                                        "Directive 2002/44/EC")
    _exposure_arguments(p)
    p.set_defaults(func=cmd_exposure)

    p = sub.add_parser("ssp", help="write an SSP 1.0 package: the FMU with the parameter set bound to it",
                       description="Write an SSP 1.0 package: this project's FMU with the parameter set bound "
                                   "to it. On this project's FMU only (it binds our model's parameters): no --fmu.")
    _parameter_set(p)
    p.add_argument("--out", required=True, metavar="FILE.ssp", help="the SSP package to write")
    p.add_argument("--stop-time", type=float, default=10.0, help="the default experiment's stop time (s)")
    p.add_argument("--step-size", type=float, default=1e-3,
                   help="the default experiment's fixed step size (s), for libcosim (OSP annotation)")
    p.set_defaults(func=cmd_ssp)

    from .workflows import optimize as _opt

    p = sub.add_parser("optimize", help="seat design optimisation: lowest ride metric under travel and impact "
                                        "constraints (Optuna; FMU-verified)")
    _common(p)
    p.add_argument("--free", action="append", required=True, metavar="NAME=lo:hi,...",
                   help="free parameters and their bounds (repeatable, or comma-separated)")
    p.add_argument("--spectrum", action="append", default=[], metavar="S",
                   help=f"floor spectrum of the random tests: {spectra} (case ignored; repeatable; default: class2)")
    p.add_argument("--plan", default=None, metavar="PLAN.toml",
                   help="evaluate every design on the loads of this verification plan (default: none, the "
                        "parameter set alone)")
    p.add_argument("--objective", default="seat_value", metavar="METRIC",
                   help=f"metric to minimise: {', '.join(_opt.OBJECTIVES)}")
    p.add_argument("--constraint", action="append", default=[], metavar='"METRIC OP VALUE"',
                   help=f"e.g. \"stop_impacts <= 0\" (repeatable); metrics: {', '.join(_opt.METRICS)}")
    p.add_argument("--combine", default="worst", choices=list(_opt.COMBINE),
                   help="several spectra or loads: worst case or mean")
    p.add_argument("--trials", type=int, default=48, help="FMU trials")
    p.add_argument("--screen-trials", type=int, default=200,
                   help="linearised screen trials before the FMU trials (0: none)")
    p.add_argument("--seed", type=int, default=0, help="seed of the sampler and of the floor synthesis")
    p.add_argument("--duration", type=float, default=60.0, help="random record length (s)")
    p.add_argument("--pareto", nargs="?", const="max_abs_travel_m", default=None, metavar="METRIC",
                   help=f"Pareto front of the objective against METRIC ({', '.join(_opt.METRICS)}), by NSGA-II "
                        "(default: off, one best design by TPE; METRIC default: max_abs_travel_m)")
    p.add_argument("--amplitude-pp", type=float, default=0.025,
                   help="sine amplitude of peak_seat and seat_at_vehicle_frequency (m peak-to-peak)")
    p.add_argument("--frequencies", default="0.5:6:0.1", metavar="START:STOP:STEP",
                   help="grid on which peak_seat is the largest (Hz)")
    p.add_argument("--vehicle-frequency", type=float, default=DEFAULT_VEHICLE_FREQUENCY_HZ, metavar="HZ",
                   help="frequency of seat_at_vehicle_frequency (Hz)")
    p.add_argument("--robust-seeds", type=int, default=3, help="other seeds the best design is re-run with")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="address of a running Dask scheduler (default: a local cluster)")
    p.add_argument("--workers", type=int, default=None, help="local cluster workers (default: all cores; 1: "
                                                             "in this process)")
    _guard(p, DEFAULT_MAX_RUNS, "FMU trials")
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted optimisation in --out from its finished trials (same result)")
    _fmu_options(p)
    p.set_defaults(func=cmd_optimize)

    p = sub.add_parser("body", help="the seated body alone on a rigid seat: apparent mass, STHT, ISO 5982 target "
                                    "(this project's model: it needs its body-tree parameters)",
                       description="The seated body alone on a rigid seat: apparent mass, STHT, the ISO 5982 "
                                   "target. On this project's model only (its body models and their "
                                   "linearisation): no --fmu.")
    _body_arguments(p)
    p.set_defaults(func=cmd_body)

    p = sub.add_parser("params", help="list every FMU parameter: unit, start (or preset) value, min, max, "
                                      "description: the names --set, --vary and --free take")
    _parameter_set(p)
    p.set_defaults(func=cmd_params)

    p = sub.add_parser("fmu", help="print the path of SeatSuspension.fmu (building it in a checkout if needed), "
                                   "or copy it to --out FILE; --fmi 3 for the FMI 3.0 one")
    p.add_argument("--out", default=None, metavar="FILE.fmu",
                   help="copy the FMU to this file (for another tool: OMSimulator, Simulink, Dymola, ...; "
                        "default: none, print the FMU's path)")
    p.add_argument("--rebuild", action="store_true",
                   help="rebuild it from modelDescription.xml and fmu_src/ (in a checkout; an installed "
                        "package carries a prebuilt FMU: reinstall to rebuild)")
    p.add_argument("--fmi", type=int, choices=[2, 3], default=2,
                   help="FMI version: 2 (SeatSuspension.fmu, default) or 3 (SeatSuspension-fmi3.fmu, FMI 3.0 "
                        "Co-Simulation from the same core, for importers that take FMI 3.0)")
    p.set_defaults(func=cmd_fmu)
    return parser


def _on_sigterm(signum, frame):
    raise Terminated()


def main(argv: list[str] | None = None) -> int:
    """Run one command; every failure ends with one line ``seatfmu: error: ...``
    on stderr (SEATFMU_DEBUG=1 adds the traceback of an unexpected one)."""
    previous = signal.signal(signal.SIGTERM, _on_sigterm) if _main_thread() else None
    _CREATED.clear()
    code = None
    try:
        args = build_parser().parse_args(argv)
        code = args.func(args)
        return code
    except SeatfmuError as exc:  # the library's and the arguments': each knows its exit status
        return _fail(exc, exc.exit_status)
    except KeyboardInterrupt:
        print("seatfmu: error: interrupted (finished points are kept: rerun with --resume to continue)",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    except Terminated:
        print("seatfmu: error: terminated (finished points are kept: rerun with --resume to continue)",
              file=sys.stderr)
        return EXIT_TERMINATED
    except BrokenPipeError:  # the reader stopped reading (seatfmu params | head): nothing to report
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_BROKEN_PIPE
    except MemoryError:
        return _fail("out of memory: give a shorter record or fewer runs", EXIT_FAILED)
    except OSError as exc:  # e.g. the disk filled up while writing: the previous result is untouched
        return _fail(f"{exc.filename + ': ' if getattr(exc, 'filename', None) else ''}{exc.strerror or exc}",
                     EXIT_FAILED)
    except Exception as exc:  # a worker process died, or a bug: one line, the traceback on request
        from concurrent.futures.process import BrokenProcessPool

        if os.environ.get("SEATFMU_DEBUG"):
            import traceback

            traceback.print_exc()
        if isinstance(exc, BrokenProcessPool):
            return _fail(f"a worker process died ({exc})", EXIT_FAILED)
        return _fail(f"{type(exc).__name__}: {exc} (SEATFMU_DEBUG=1 shows where)", EXIT_FAILED)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
        from . import results

        results.release_all()  # a run that failed before writing leaves no lock behind
        if code is None:
            for path in _CREATED:  # made by this command and left empty: remove it again
                try:
                    path.rmdir()
                except OSError:
                    pass


def _fail(message, code: int) -> int:
    text = " ".join(str(message).split()) or "failed"  # one line, whatever the message holds
    print(f"seatfmu: error: {text}", file=sys.stderr)
    return code


def _main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


if __name__ == "__main__":
    sys.exit(main())
