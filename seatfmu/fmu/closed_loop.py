"""The seat in closed loop with a controller FMU (issue 28), inside the harness.

``ClosedLoopFMU`` is a SeatFMU that steps a second FMU, the controller
(default SeatController.fmu), beside the seat: every sweep, random test or
plan that runs an open SeatFMU runs it unchanged. Each communication step
is a Jacobi step, as libcosim's and fmpy.ssp's masters (and
examples/closed_loop.py) make it:

    controller outputs at t -> seat inputs; seat outputs at t -> controller inputs;
    seat floor input (and its slope); seat fmi2DoStep(t, h); controller fmi2DoStep(t, h)

The variables are connected by name: every controller input must be a seat
output of that name (SeatController's v_seat, travel_velocity, v_floor),
and every controller output that names a seat input (damper_command,
actuator_force) drives it; the command the seat's damper_model takes must be
among them. The steps run on the native loop (seat_closed_loop in
native_loop.c) where it builds, else on the Python loop: the same calls,
in the same order, as the example's master, so the same results.

A step the seat discards is retried in halves as SeatFMU.advance retries
it, the controller's command held over the halves (a Jacobi master's
multirate step): the seat alone goes back to its state saved at the
segment's start and repeats the steps to the failed one with the commands
recorded for them, so the controller, which cannot restore its state
(SeatController.fmu has no fmi2GetFMUstate), steps each step once.
"""

from __future__ import annotations

import contextlib
import ctypes
import shutil
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


from ..errors import UsageError
from .slave import DEFAULT_OUTPUTS, SeatFMU, controller_path

PREFIX = "controller."  # a controller parameter's name on the command line and in a plan: controller.law
# the command each damper model takes (damper_model 1, passive, takes none)
COMMAND = {2: "damper_command", 3: "actuator_force"}


class ControllerError(UsageError, ValueError):
    """A controller FMU that cannot be connected to the seat, or a parameter it lacks."""


@dataclass(frozen=True)
class Controller:
    """A controller FMU and its parameters (by the controller's own names,
    values as it takes them): what a run, a worker or a checkpoint needs."""

    path: str
    params: dict = field(default_factory=dict)

    def describe(self) -> dict:
        """What a result's summary.json says of the controller."""
        return {"fmu": Path(self.path).name, "parameters": dict(self.params)}


def controller(path=None, params: dict | None = None) -> Controller:
    """A :class:`Controller` of the FMU at ``path`` (default: the shipped
    SeatController.fmu) with ``params`` converted and checked against its
    model description (ControllerError naming the parameter)."""
    from .parameters import ParameterError, convert, unknown_hint, variables

    path = str(controller_path() if path is None else path)
    if not Path(path).exists():
        raise ControllerError(f"controller FMU {path}: no such file", file=path)
    try:
        known = variables(path)
    except Exception as exc:  # not an FMU, or a broken model description
        raise ControllerError(f"controller FMU {path}: cannot read its model description ({exc})", file=path) from None
    out = {}
    for name, value in (params or {}).items():
        if name not in known:
            raise ControllerError(f"{PREFIX}{name}: unknown parameter of {Path(path).name}; "
                                  f"{unknown_hint(name, known, listing=None)}", key=PREFIX + name)
        try:
            out[name] = convert(name, value, path)
        except ParameterError as exc:
            raise ControllerError(f"{PREFIX}{exc}".replace("(modelDescription.xml)", f"({Path(path).name})"),
                                  key=PREFIX + name) from None
    return Controller(path, out)


def split_parameters(params: dict) -> tuple[dict, dict]:
    """(seat's, controller's) of a parameter set whose controller parameters
    carry the ``controller.`` prefix (the prefix removed)."""
    seat = {k: v for k, v in params.items() if not k.startswith(PREFIX)}
    ctrl = {k[len(PREFIX):]: v for k, v in params.items() if k.startswith(PREFIX)}
    return seat, ctrl


def connections(seat_variables: dict, controller_variables: dict, name: str,
                damper_model: int | None = None) -> tuple[list[str], list[str]]:
    """(sensors, commands): the controller's inputs, each a seat output of
    that name, and its outputs that drive a seat input of that name. A
    controller input no seat output feeds, or a missing command for
    ``damper_model``, is a ControllerError."""
    def real(v, causality):
        return v.causality == causality and v.type in ("Real", "Float64")

    sensors = [n for n, v in controller_variables.items() if v.causality == "input"]
    for n in sensors:
        seat = seat_variables.get(n)
        if seat is None or not real(seat, "output") or not real(controller_variables[n], "input"):
            raise ControllerError(f"controller FMU {name}: its input {n} is no Real output of the seat "
                                  "(controller inputs connect to the seat outputs of the same name)", key=n)
    commands = [n for n, v in controller_variables.items() if real(v, "output")
                and n in seat_variables and real(seat_variables[n], "input")]
    if damper_model is not None:
        if damper_model not in COMMAND:
            raise ControllerError(f"a controller needs a semi-active or active seat: damper_model = {damper_model} "
                                  "(passive) takes no command; set damper_model = 2 (mr) or 3 (active)",
                                  key="damper_model")
        if COMMAND[damper_model] not in commands:
            raise ControllerError(f"controller FMU {name}: has no Real output {COMMAND[damper_model]}, the command "
                                  f"the seat's damper_model = {damper_model} takes", key=COMMAND[damper_model])
    return sensors, commands


@contextlib.contextmanager
def unpacked(spec: Controller):
    """``spec`` on one unpacked copy of its FMU for the block (workers load
    it in place; a forked worker could not remove a copy of its own)."""
    if Path(spec.path).is_dir():
        yield spec
        return
    where = tempfile.mkdtemp(prefix="seatfmu-controller-")
    try:
        with zipfile.ZipFile(spec.path) as zf:
            zf.extractall(where)
        yield Controller(where, dict(spec.params))
    finally:
        shutil.rmtree(where, ignore_errors=True)


class ClosedLoopFMU(SeatFMU):
    """The seat FMU (``path``, default ours) with a controller in the loop;
    see the module. ``controller_spec.params`` are set at every ``start``."""

    def __init__(self, path=None, controller_spec: Controller | None = None, instance_name: str = "seat",
                 logging_on: bool = False, native: bool | None = None):
        from . import native as _native

        spec = controller_spec or controller()
        super().__init__(path, instance_name=instance_name, logging_on=logging_on, native=native)
        # the seat's own loop is replaced by the closed one (None: the Python loop)
        self._closed_loop = _native.closed_loop_library() if self._native_loop is not None else None
        try:
            # any FMI 2.0 Co-Simulation FMU loads as a SeatFMU: used here as the plain instance it is
            self.controller_fmu = SeatFMU(spec.path, instance_name=f"{instance_name}-controller",
                                          logging_on=logging_on, native=False)
        except BaseException:
            self.close()
            raise
        if self.controller_fmu.fmi_version != 2:
            self.close()
            raise ControllerError(f"controller FMU {Path(spec.path).name}: FMI 2.0 Co-Simulation only")
        self.controller_spec = spec
        self.sensors, self.commands = connections(self.variables, self.controller_fmu.variables,
                                                  Path(spec.path).name)

    def close(self) -> None:
        ctrl = getattr(self, "controller_fmu", None)
        if ctrl is not None:
            ctrl.close()
        super().close()

    def start(self, params: dict | None = None, a_floor: float = 0.0, start_time: float = 0.0,
              outputs: tuple[str, ...] = DEFAULT_OUTPUTS, tolerance: float | None = None,
              resolved: bool = False) -> dict[str, float]:
        from fmpy.fmi2 import fmi2Real, fmi2ValueReference

        from .parameters import defaults

        model = (params or {}).get("damper_model", defaults().get("damper_model", 1))
        connections(self.variables, self.controller_fmu.variables, Path(self.controller_spec.path).name,
                    int(model))
        initial = super().start(params, a_floor, start_time, outputs, tolerance, resolved)
        c = self.controller_fmu
        dll, comp = c.dll, c.component
        if not c._fresh:
            c._check("fmi2Reset", dll.fmi2Reset(comp))
        c._fresh = False
        c.messages.clear()
        c.set_parameters(self.controller_spec.params, resolved=True)
        c._check("fmi2SetupExperiment", dll.fmi2SetupExperiment(comp, False, 0.0, start_time, False, 0.0))
        c._check("fmi2EnterInitializationMode", dll.fmi2EnterInitializationMode(comp))
        c._check("fmi2ExitInitializationMode", dll.fmi2ExitInitializationMode(comp))

        def refs(fmu, names):
            return (fmi2ValueReference * len(names))(*[fmu.variables[n].valueReference for n in names])

        self._sensor_seat, self._sensor_ctrl = refs(self, self.sensors), refs(c, self.sensors)
        self._command_ctrl, self._command_seat = refs(c, self.commands), refs(self, self.commands)
        self._sensor_buf, self._command_buf = (fmi2Real * len(self.sensors))(), (fmi2Real * len(self.commands))()
        self._retry_at = None  # the step a discard is being retried at (see the module)
        if self._closed_loop is not None:
            from .native import Controller as Native, address

            self._native_controller = Native(
                comp, address(dll, "fmi2GetReal"), address(dll, "fmi2SetReal"), address(dll, "fmi2DoStep"),
                *(ctypes.addressof(x) for x in (self._sensor_seat, self._sensor_ctrl)), len(self.sensors),
                *(ctypes.addressof(x) for x in (self._command_ctrl, self._command_seat)), len(self.commands),
                ctypes.addressof(self._sensor_buf), ctypes.addressof(self._command_buf), None)
        return initial

    def advance(self, t, a_floor, a_floor_slope=None) -> dict:
        # each step's commands, to repeat the steps before one the seat discards
        self._record = np.empty((max(len(t) - 1, 0), len(self.commands)))
        try:
            return super().advance(t, a_floor, a_floor_slope)
        finally:
            self._retry_at = None

    def _replay(self, t, a, slope, k0: int, k1: int, stores) -> None:
        """The seat alone over steps k0..k1-1 with the commands recorded for them (the same calls)."""
        from fmpy.fmi2 import fmi2Real

        comp, dll = self.component, self.dll
        commands = (fmi2Real * len(self.commands))()
        for k in range(k0, k1):
            commands[:] = self._record[k].tolist()
            self._check("fmi2SetReal (commands)", dll.fmi2SetReal(comp, self._command_seat, len(commands), commands))
            self._value_in[0] = a[k]
            self._check("fmi2SetReal", dll.fmi2SetReal(comp, self._vr_in, 1, self._value_in))
            if slope is not None:
                self._value_der[0] = slope[k]
                self._check("fmi2SetRealInputDerivatives",
                            dll.fmi2SetRealInputDerivatives(comp, self._vr_in, 1, self._order, self._value_der))
            self._check("fmi2DoStep", dll.fmi2DoStep(comp, t[k], t[k + 1] - t[k], 1))
            for (names, getter, vrs, buf), store in zip(self._groups, stores):
                self._check(getter.__name__, getter(comp, vrs, len(names), buf))
                store[k] = buf

    def _retry_in_halves(self, t, a, slope, k: int, stores) -> None:
        """SeatFMU._retry_in_halves with step k's command held, then the controller's step k."""
        from fmpy.fmi2 import fmi2Real

        commands = (fmi2Real * len(self.commands))(*self._record[k].tolist())
        self._check("fmi2SetReal (commands)",
                    self.dll.fmi2SetReal(self.component, self._command_seat, len(commands), commands))
        super()._retry_in_halves(t, a, slope, k, stores)
        c = self.controller_fmu
        self._check("fmi2DoStep (controller)", c.dll.fmi2DoStep(c.component, t[k], t[k + 1] - t[k], 1))
        self._retry_at = None

    def _segment_native(self, t, a, slope, k0: int, k1: int, stores):
        """SeatFMU._segment_native on seat_closed_loop, the same calls as :meth:`_run_segment`."""
        from . import native, watchdog

        kinds = {"fmi2GetReal": "Real", "fmi2GetInteger": "Integer", "fmi2GetBoolean": "Boolean"}
        vrs = {kinds[getter.__name__]: list(refs) for _, getter, refs, _ in self._groups}
        self._native_controller.record = self._record.ctypes.data + k0 * self._record.strides[0]
        out, status, k, call = native.step(self._closed_loop, self.dll, self.component, self._vr_in[0],
                                           t[k0:k1 + 1], a[k0:k1], None if slope is None else slope[k0:k1], vrs,
                                           controller=self._native_controller, beat=watchdog.current())
        done = k if status > 1 else k1 - k0
        for (names, getter, _, _), store in zip(self._groups, stores):
            store[k0:k0 + done] = out[kinds[getter.__name__]][:done].astype(float)
        if status > 1 and call == "fmi2DoStep":
            self._retry_at = k0 + k
        return (status, k0 + k, call) if status > 1 else None

    def _run_segment(self, t, a, slope, k0: int, k1: int, stores):
        """SeatFMU._run_segment with the controller: the Jacobi step of the module
        (advance's repeat of the steps before a discarded one: the seat alone)."""
        if self._retry_at is not None and k1 == self._retry_at:
            self._replay(t, a, slope, k0, k1, stores)
            return None
        if self._closed_loop is not None:
            return self._segment_native(t, a, slope, k0, k1, stores)
        comp, cdll, ccomp = self.component, self.controller_fmu.dll, self.controller_fmu.component
        vr_in, value_in, value_der, order = self._vr_in, self._value_in, self._value_der, self._order
        set_real, set_der, do_step = self.dll.fmi2SetReal, self.dll.fmi2SetRealInputDerivatives, self.dll.fmi2DoStep
        get_real = self.dll.fmi2GetReal
        c_get, c_set, c_step = cdll.fmi2GetReal, cdll.fmi2SetReal, cdll.fmi2DoStep
        s_seat, s_ctrl, sbuf, ns = self._sensor_seat, self._sensor_ctrl, self._sensor_buf, len(self.sensors)
        c_ctrl, c_seat, cbuf, nc = self._command_ctrl, self._command_seat, self._command_buf, len(self.commands)
        groups = [(getter, vrs, len(names), buf, store)
                  for (names, getter, vrs, buf), store in zip(self._groups, stores)]
        record = self._record
        for k in range(k0, k1):
            # every input from the outputs at t[k], then both FMUs step from t[k]
            status = get_real(comp, s_seat, ns, sbuf)
            if status > 1:
                return status, k, "fmi2GetReal (sensors)"
            status = c_get(ccomp, c_ctrl, nc, cbuf)
            if status > 1:
                return status, k, "fmi2GetReal (controller)"
            record[k] = cbuf
            status = c_set(ccomp, s_ctrl, ns, sbuf)
            if status > 1:
                return status, k, "fmi2SetReal (controller)"
            status = set_real(comp, c_seat, nc, cbuf)
            if status > 1:
                return status, k, "fmi2SetReal (commands)"
            value_in[0] = a[k]
            status = set_real(comp, vr_in, 1, value_in)
            if status > 1:
                return status, k, "fmi2SetReal"
            if slope is not None:
                value_der[0] = slope[k]
                status = set_der(comp, vr_in, 1, order, value_der)
                if status > 1:
                    return status, k, "fmi2SetRealInputDerivatives"
            status = do_step(comp, t[k], t[k + 1] - t[k], 1)
            if status > 1:
                self._retry_at = k  # advance retries it in halves (see the module)
                return status, k, "fmi2DoStep"
            status = c_step(ccomp, t[k], t[k + 1] - t[k], 1)
            if status > 1:
                return status, k, "fmi2DoStep (controller)"
            for getter, vrs, n, buf, store in groups:
                status = getter(comp, vrs, n, buf)
                if status > 1:
                    return status, k, getter.__name__
                store[k] = buf
        return None

    def _check(self, function: str, status: int) -> None:
        if status > 1 and "(controller)" in function:  # the controller's messages, not the seat's
            self.controller_fmu._check(function, status)
        super()._check(function, status)
