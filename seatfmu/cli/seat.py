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


def seat_sets(args) -> list[str]:
    """The --set pairs for the seat: all but the controller's (``controller.NAME``) where the command
    takes --controller (seatfmu.cli.options.controller)."""
    from ..fmu.closed_loop import PREFIX

    if not hasattr(args, "controller"):
        return list(args.set)
    return [p for p in args.set if not p.strip().startswith(PREFIX)]


def controller(args, params: dict):
    """The controller of ``--controller [FILE] [--set controller.NAME=VALUE ...]``, checked against
    its own model description and connected by name to our seat with the run's damper_model, before
    any run: a seatfmu.fmu.closed_loop.Controller, or None without --controller."""
    from ..fmu import parameters
    from ..fmu.closed_loop import PREFIX, ControllerError, connections
    from ..fmu.closed_loop import controller as make

    pairs = [p.strip() for p in getattr(args, "set", []) if p.strip().startswith(PREFIX)]
    if getattr(args, "controller", None) is None:
        if pairs:
            raise UsageError(f"--set {pairs[0].partition('=')[0]}: a controller parameter needs --controller")
        return None
    if getattr(args, "fmu", None) is not None or getattr(args, "mapping", None) is not None:
        raise UsageError("--controller: runs in the loop with this project's seat FMU, not with --fmu/--mapping")
    found = {}
    for pair in pairs:
        name, sep, text = pair.partition("=")
        if not sep or not text.strip() or name == PREFIX:
            raise UsageError(f"--set expects NAME=VALUE, not {pair!r}")
        found[name[len(PREFIX):].strip()] = text.strip()
    try:
        spec = make(args.controller or None, found)
        seat_vars = {v.name: v for v in parameters.model_description().modelVariables}
        ctrl_vars = {v.name: v for v in parameters.model_description(spec.path).modelVariables}
        connections(seat_vars, ctrl_vars, Path(spec.path).name, int(params.get("damper_model", 1)))
    except ControllerError as exc:
        if exc.key and exc.key.startswith(PREFIX):
            raise UsageError(f"--set {exc.message}") from None
        raise exc.at(flag="--controller") from None
    return spec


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
    found.update(parse_overrides(seat_sets(args)))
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


def title(args, params: dict, mapping=None, foreign: bool = False, controller=None) -> str:
    """E.g. "SIFRA seat, two_dof driver" ("parameters.ssv, two_dof driver" for
    a preset file; ", mr damper, SeatController.fmu skyhook" in closed loop);
    another FMU's file name for a run on it."""
    from ..fmu.parameters import ParameterError, code_name, defaults

    if foreign:
        return fmu_title(mapping)
    seat = f"{args.preset.upper()} seat" if args.preset in presets.available() else Path(args.preset).name
    text = f"{seat}, {code_name('driver', params['driver'])} driver"
    if controller is not None:
        law = {**defaults(controller.path), **controller.params}.get("law")
        try:
            law = None if law is None else code_name("law", law, controller.path)
        except ParameterError:  # another controller's law, not coded
            law = None
        text += (f", {code_name('damper_model', params['damper_model'])} damper, {Path(controller.path).name}"
                 + (f" {law}" if law else ""))
    return text
