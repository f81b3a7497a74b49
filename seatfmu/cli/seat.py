"""The seat a command runs, from its options (seatfmu.cli.options.parameter_set
and .fmu): our parameter set (presets, files, ``--set``) judged by the FMU
itself, or another FMU's own through a mapping; and the title a result
gets."""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import UsageError
from ..fmu import presets


def fmu_check(param_sets: list[dict], labels: list[str] | None = None) -> list[str]:
    """The FMU's own judgement of every parameter set (instantiate, set,
    initialise: every rule, those of the XML and those of the C core), before
    any run: UsageError with the FMU's message for the first refused one.
    Returns the FMU's warnings about them, each once."""
    from ..fmu import FMIError, SeatFMU
    from ..fmu.parameters import ParameterError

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
    from ..fmu.parameters import ParameterError, convert, unknown_hint, variables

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


def params(args) -> dict:
    """The run's parameter set: the FMU's start values, the seat preset,
    the driver preset, each ``--parameters`` file, then ``--set``."""
    from ..fmu.parameters import ParameterError, resolve
    from ..fmu.ssv import SSVError

    def load(flag, preset, kind=None):
        try:
            return presets.load(preset, kind)
        except SSVError as exc:
            raise UsageError(str(exc)) from None
        except ValueError as exc:
            raise UsageError(f"{flag}: {exc}") from None

    found = load("--preset", args.preset, "seat")
    # a preset file that sets the driver (a saved parameters.ssv) keeps it unless --driver is given
    if args.driver is not None or "driver" not in found:
        found.update(load("--driver", args.driver or "rigid", "driver"))
    for path in args.parameters:
        found.update(load("--parameters", path))
    found.update(parse_overrides(args.set))
    try:
        return resolve(found)
    except ParameterError as exc:
        raise UsageError(f"parameters: {exc}") from None


def mapped(args):
    """The FMU of ``--fmu FILE [--mapping FILE.toml]`` under the lab's names
    (seatfmu.fmu.mapping): (spec, mapping), or (None, None) for this
    project's FMU when neither is given."""
    from ..fmu.mapping import MappingError, MappingSpec, map_fmu, read_mapping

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


def foreign_params(args, spec, mapping) -> dict:
    """Another FMU's parameter set: its start values, the mapping's parameter
    file and parameters, each --parameters file (read strictly against that
    FMU), then --set; our presets do not apply to it."""
    from ..fmu import ssv
    from ..fmu.mapping import MappingError, parameter_set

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


def run_params(args):
    """(params, mapping, foreign) of a command that runs a seat: our parameter
    set for our FMU (checked by the FMU), another FMU's own for another."""
    from . import values

    values.step_timeout(args)
    spec, mapping = mapped(args)
    if mapping is None or mapping.native:
        found = params(args)
        fmu_check([found])
        return found, mapping, False
    found = foreign_params(args, spec, mapping)
    for note in mapping.notes:  # once the run can start
        print(f"note: {note}", file=sys.stderr)
    return found, mapping, True


def fmu_title(mapping) -> str:
    """E.g. "LinearSeat.fmu" for a run on another FMU."""
    return Path(mapping.path).name


def title(args, params: dict, mapping=None, foreign: bool = False) -> str:
    """E.g. "SIFRA seat, two_dof driver" ("parameters.ssv, two_dof driver" for
    a preset file); another FMU's file name for a run on it."""
    from ..fmu.parameters import code_name

    if foreign:
        return fmu_title(mapping)
    seat = f"{args.preset.upper()} seat" if args.preset in presets.available() else Path(args.preset).name
    return f"{seat}, {code_name('driver', params['driver'])} driver"
