"""Find or build the FMU, and a thin, fast stepping wrapper on fmpy.

``fmu_path()`` returns build/SeatSuspension.fmu in a source checkout
(rebuilding it when modelDescription.xml or fmu_src/ are newer), else the
copy installed inside the package. ``SeatFMU`` loads the FMU once and runs
any number of simulations on one instance (reset between runs), with the
communication-step loop on preallocated ctypes arrays. Any other seat FMU
enters through a mapping (seatfmu.fmu.mapping): the same object then speaks
the lab's names and SI units on that FMU's variables.
"""

from __future__ import annotations

import ctypes
import itertools
import importlib.util
import shutil
import weakref
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..errors import RunError
from ..locations import BUILD_DIR, CHECKOUT, FMU3_NAME, FMU_NAME, FMU_NAMES, PACKAGE_DIR, in_checkout  # noqa: F401
from . import watchdog


DEFAULT_OUTPUTS = ("a_seat", "a_suspension", "travel")

_STATUS = ["ok", "warning", "discard", "error", "fatal", "pending"]


def _load_build_script():
    spec = importlib.util.spec_from_file_location("build_fmu", CHECKOUT / "build_fmu.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def fmu_path(rebuild: bool = False, fmi_version: int = 2) -> Path:
    """Path of SeatSuspension.fmu (``fmi_version`` 3: SeatSuspension-fmi3.fmu),
    building both when missing or out of date."""
    if fmi_version not in FMU_NAMES:
        raise ValueError(f"fmi_version must be 2 or 3, not {fmi_version!r}")
    name = FMU_NAMES[fmi_version]
    if in_checkout():
        built = BUILD_DIR / name
        # the presets too: the FMU ships them in its resources/
        inputs = [CHECKOUT / "modelDescription.xml", CHECKOUT / "build_fmu.py", *(CHECKOUT / "fmu_src").iterdir(),
                  *(CHECKOUT / "controller_src").iterdir(), *(CHECKOUT / "floor_src").iterdir(),
                  *(PACKAGE_DIR / "fmu" / "presets").glob("*.ssv")]
        newest = max(p.stat().st_mtime for p in inputs)
        if rebuild or not built.exists() or built.stat().st_mtime < newest:
            _load_build_script().build(out_dir=built.parent, quiet=True)
        return built
    packaged = PACKAGE_DIR / name
    if packaged.exists():
        return packaged
    raise FileNotFoundError(f"{name} is not installed with seatfmu; reinstall the package (pip install .)")


CONTROLLER_NAME = "SeatController.fmu"


def controller_path(rebuild: bool = False) -> Path:
    """Path of SeatController.fmu, the controllers for the semi-active and
    active seats (built with SeatSuspension.fmu)."""
    built = fmu_path(rebuild).parent / CONTROLLER_NAME
    if not built.exists():
        raise FileNotFoundError(f"{CONTROLLER_NAME} is not installed with seatfmu; reinstall the package (pip install .)")
    return built


FLOOR_NAME = "SeatFloor.fmu"


def floor_path(rebuild: bool = False) -> Path:
    """Path of SeatFloor.fmu, a floor acceleration signal (a sum of sines) for
    the SSP packages of seatfmu ssp (built with SeatSuspension.fmu)."""
    built = fmu_path(rebuild).parent / FLOOR_NAME
    if not built.exists():
        raise FileNotFoundError(f"{FLOOR_NAME} is not installed with seatfmu; reinstall the package (pip install .)")
    return built


_LOG_SINKS: dict[int, list[str]] = {}
_LOG_KEYS = itertools.count(1)


@lru_cache(maxsize=None)
def _shared_logger():
    """The one logger callback of the process (kept alive by the cache)."""
    from fmpy.fmi2 import fmi2CallbackLoggerTYPE

    def logger(env, instance, status, category, message):
        sink = _LOG_SINKS.get(env)
        if sink is not None:
            sink.append(f"[{_STATUS[status] if 0 <= status < 6 else status}] "
                        f"{category.decode(errors='replace')}: {message.decode(errors='replace')}")

    return fmi2CallbackLoggerTYPE(logger)


class FMIError(RunError, RuntimeError):
    """An FMI call returned an error; ``messages`` holds what the FMU logged."""

    def __init__(self, function: str, status: int, messages: list[str]):
        self.function, self.status, self.messages = function, status, list(messages)
        reason = messages[-1] if messages else "no message logged"
        super().__init__(f"{function} returned {_STATUS[status] if 0 <= status < 6 else status}: {reason}")

    def __reduce__(self):
        # rebuilt from its own arguments: a worker process's error reaches the parent intact
        return type(self), (self.function, self.status, self.messages)


def _release(slave, unzip_dir: str, owns_dir: bool, callbacks=None, log_key: int = 0) -> None:
    """Free an FMU instance and remove its unzipped copy (when close() is
    called, or when the SeatFMU is collected or the interpreter exits)."""
    watchdog.calling("fmi2FreeInstance")
    slave.freeInstance()
    watchdog.idle()
    _LOG_SINKS.pop(log_key, None)
    if owns_dir:
        shutil.rmtree(unzip_dir, ignore_errors=True)


# FMI 3.0's variable types by the FMI 2.0 names the harness groups them under
_FMI2_TYPE = {"Float64": "Real", "Int32": "Integer", "Enumeration": "Integer", "Boolean": "Boolean"}


class _Fmi3Calls:
    """The FMI 2.0 calls the harness makes, on an FMI 3.0 Co-Simulation FMU
    (SeatSuspension-fmi3.fmu): each attribute, named as the FMI 2.0 call the
    harness makes, is a function of the same arguments that makes the FMI 3.0
    call(s) and returns its status. The experiment of fmi2SetupExperiment
    goes into fmi3EnterInitializationMode; the input slope of
    fmi2SetRealInputDerivatives into the FMU's a_floor_rate input (FMI 3.0
    has no input derivatives)."""

    def __init__(self, dll, rate_vr: int | None):
        from fmpy.fmi3 import fmi3Boolean, fmi3Float64, fmi3ValueReference

        self._experiment = (False, 0.0, 0.0, False, 0.0)
        d = ctypes.c_double

        def named(name, f):
            f.__name__ = name  # what a failure message names
            return f

        self.fmi2SetReal = named("fmi3SetFloat64", lambda c, vr, n, v: dll.fmi3SetFloat64(c, vr, n, v, n))
        self.fmi2SetInteger = named("fmi3SetInt32", lambda c, vr, n, v: dll.fmi3SetInt32(c, vr, n, v, n))
        self.fmi2GetReal = named("fmi3GetFloat64", lambda c, vr, n, v: dll.fmi3GetFloat64(c, vr, n, v, n))
        self.fmi2GetInteger = named("fmi3GetInt32", lambda c, vr, n, v: dll.fmi3GetInt32(c, vr, n, v, n))

        def get_boolean(c, vr, n, values):
            flags = (fmi3Boolean * n)()
            status = dll.fmi3GetBoolean(c, vr, n, flags, n)
            for i in range(n):
                values[i] = 1 if flags[i] else 0
            return status

        self.fmi2GetBoolean = named("fmi3GetBoolean", get_boolean)

        def setup(c, tol_defined, tol, start, stop_defined, stop):
            self._experiment = (tol_defined, tol, start, stop_defined, stop)
            return 0

        self.fmi2SetupExperiment = named("fmi3EnterInitializationMode", setup)
        self.fmi2EnterInitializationMode = named("fmi3EnterInitializationMode", lambda c: dll.fmi3EnterInitializationMode(
            c, fmi3Boolean(self._experiment[0]), d(self._experiment[1]), d(self._experiment[2]),
            fmi3Boolean(self._experiment[3]), d(self._experiment[4])))
        self.fmi2ExitInitializationMode = named("fmi3ExitInitializationMode", dll.fmi3ExitInitializationMode)
        self.fmi2Reset = named("fmi3Reset", dll.fmi3Reset)
        self.fmi2GetFMUstate = named("fmi3GetFMUState", dll.fmi3GetFMUState)
        self.fmi2SetFMUstate = named("fmi3SetFMUState", dll.fmi3SetFMUState)
        out = [fmi3Boolean(), fmi3Boolean(), fmi3Boolean(), fmi3Float64()]
        refs = [ctypes.byref(x) for x in out]

        def do_step(c, t, h, no_set_prior):
            return dll.fmi3DoStep(c, d(t), d(h), fmi3Boolean(bool(no_set_prior)), *refs)  # no early return asked

        self.fmi2DoStep = named("fmi3DoStep", do_step)
        rate = (fmi3ValueReference * 1)(rate_vr if rate_vr is not None else 0)

        def set_slope(c, vr, n, order, value):
            if rate_vr is None:
                raise ValueError("this FMI 3.0 FMU has no a_floor_rate input: it cannot take the input's slope")
            return dll.fmi3SetFloat64(c, rate, 1, value, 1)

        self.fmi2SetRealInputDerivatives = named("fmi3SetFloat64(a_floor_rate)", set_slope)


class SeatFMU:
    """One instance of the SeatSuspension FMU, reused for many runs.

    >>> with SeatFMU() as fmu:
    ...     out = fmu.simulate(t, a_floor, params=presets.parameters("sifra"))
    """

    def __init__(self, path: str | Path | None = None, instance_name: str = "seat", logging_on: bool = False,
                 native: bool | None = None, mapping=None):
        """``path``: a .fmu file or an unzipped FMU directory (default: the
        mapping's, else fmu_path()), FMI 2.0 or FMI 3.0 Co-Simulation
        (SeatSuspension-fmi3.fmu: the same calls made through FMI 3.0, on the
        Python stepping loop). ``mapping``: a seatfmu.fmu.mapping.FMUMapping
        that puts another FMU's variables under the lab's names and SI units
        (None: the FMU's variables by their own names, as ours has them)."""
        from fmpy import extract, read_model_description

        if path is None and mapping is not None:
            path = mapping.path
        self.path = Path(path) if path is not None else fmu_path()
        self.mapping = mapping
        self.model_description = read_model_description(str(self.path))
        self.variables = {v.name: v for v in self.model_description.modelVariables}
        self.fmi_version = 3 if self.model_description.fmiVersion.startswith("3") else 2
        if self.fmi_version == 3:
            self._init_fmi3(extract, instance_name, logging_on, native)
            return
        from fmpy.fmi2 import FMU2Slave, defaultCallbacks, fmi2CallbackFunctions
        from fmpy.logging import addLoggerProxy

        # an unzipped FMU directory is used in place; a .fmu is extracted to a temporary one
        self._unzip_dir = str(self.path) if self.path.is_dir() else extract(str(self.path))
        self._owns_dir = not self.path.is_dir()
        self.messages: list[str] = []
        # fmpy's native logger proxy keeps one logger per process, so every
        # instance logs through one function that routes each message by the
        # instance's componentEnvironment to that instance's list.
        self._log_key = next(_LOG_KEYS)
        _LOG_SINKS[self._log_key] = self.messages
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = _shared_logger()
        self._callbacks.componentEnvironment = self._log_key
        self._callbacks.allocateMemory = defaultCallbacks.allocateMemory
        self._callbacks.freeMemory = defaultCallbacks.freeMemory
        addLoggerProxy(ctypes.byref(self._callbacks))  # fmpy's native proxy formats the printf-style message

        watchdog.calling("fmi2Instantiate")  # loading the library runs its code too
        try:
            self._slave = FMU2Slave(
                guid=self.model_description.guid,
                unzipDirectory=self._unzip_dir,
                modelIdentifier=self.model_description.coSimulation.modelIdentifier,
                instanceName=instance_name,
            )
            self._slave.instantiate(callbacks=self._callbacks, loggingOn=logging_on)
        except BaseException:  # no instance: remove the unzipped copy, report the failure as it is
            _LOG_SINKS.pop(self._log_key, None)
            if self._owns_dir:
                shutil.rmtree(self._unzip_dir, ignore_errors=True)
            raise
        watchdog.idle()
        self.dll = self._slave.dll
        self.component = self._slave.component
        self._fresh = True
        # The native stepping loop where it can be built (seatfmu.fmu.native),
        # unless native=False asks for the Python loop (same calls, same results).
        from . import native as _native

        self._native_loop = _native.library() if native is not False else None
        if native and self._native_loop is None:
            raise RuntimeError("the native stepping loop is not available (no C compiler, or SEATFMU_NATIVE_LOOP=0)")
        # the callbacks stay alive until the instance is freed (the FMU may log while freeing)
        self._finalizer = weakref.finalize(self, _release, self._slave, self._unzip_dir, self._owns_dir,
                                           self._callbacks, self._log_key)

    def _init_fmi3(self, extract, instance_name: str, logging_on: bool, native) -> None:
        from fmpy.fmi3 import FMU3Slave

        if native:
            raise RuntimeError("the native stepping loop makes FMI 2.0 calls: an FMI 3.0 FMU steps from Python")
        self._unzip_dir = str(self.path) if self.path.is_dir() else extract(str(self.path))
        self._owns_dir = not self.path.is_dir()
        self.messages = []
        messages = self.messages

        def log(env, status, category, message):
            messages.append(f"[{_STATUS[status] if 0 <= status < 6 else status}] "
                            f"{category.decode(errors='replace')}: {message.decode(errors='replace')}")

        self._log_key = 0
        try:
            self._slave = FMU3Slave(guid=self.model_description.guid, unzipDirectory=self._unzip_dir,
                                    modelIdentifier=self.model_description.coSimulation.modelIdentifier,
                                    instanceName=instance_name)
            self._slave.instantiate(loggingOn=logging_on, logMessage=log)  # (fmpy keeps the callback alive)
        except BaseException:
            if self._owns_dir:
                shutil.rmtree(self._unzip_dir, ignore_errors=True)
            raise
        rate = self.variables.get("a_floor_rate")
        self.dll = _Fmi3Calls(self._slave.dll, rate.valueReference if rate is not None else None)
        self.component = self._slave.component
        self._fresh = True
        self._native_loop = None
        self._callbacks = None
        self._finalizer = weakref.finalize(self, _release, self._slave, self._unzip_dir, self._owns_dir, None, 0)

    @property
    def foreign(self) -> bool:
        """True for an FMU under a mapping other than our own FMU's names
        (the lab then sets only its own parameters and skips our model's)."""
        return self.mapping is not None and not self.mapping.native

    @property
    def provides(self) -> frozenset:
        """The lab outputs this FMU gives (a_seat, a_suspension, travel,
        travel_velocity, stop_impacts): the lab leaves out the metrics of the others."""
        if self.mapping is not None:
            return self.mapping.provides
        return frozenset(n for n in ("a_seat", "a_suspension", "travel", "travel_velocity", "stop_impacts")
                         if n in self.variables)

    def _lab(self, name: str) -> tuple[str | None, float]:
        """(FMU variable, scale to SI) of a lab name."""
        if self.mapping is None:
            return name, 1.0
        return self.mapping.variable(name)

    def _type(self, name: str) -> str:
        """The variable's type by its FMI 2.0 name (Real, Integer, Boolean)."""
        t = self._variable(name).type
        return _FMI2_TYPE.get(t, t)

    # -- lifecycle --------------------------------------------------------

    def close(self) -> None:
        """Free the instance and its unzipped copy (again: nothing)."""
        self._finalizer()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def warnings(self) -> list[str]:
        """What the FMU warned about since the last ``start`` (each message
        without its status and category prefix)."""
        return [m.partition("] ")[2].partition(": ")[2] or m for m in self.messages if m.startswith("[warning]")]

    def _check(self, function: str, status: int) -> None:
        if status > 1:
            head, _, rest = function.partition(" ")
            call = getattr(self.dll, head, None) if self.fmi_version == 3 else None
            if call is not None:  # named by the FMI 3.0 call it made
                function = f"{call.__name__} {rest}".strip()
            # (an fmi2Discard's reason is logged with that status)
            raise FMIError(function, status, [m for m in self.messages
                                              if m.startswith(("[error]", "[fatal]", "[discard]"))])

    # -- variables --------------------------------------------------------

    def _variable(self, name: str):
        try:
            return self.variables[name]
        except KeyError:
            raise ValueError(f"unknown FMU variable {name!r}") from None

    def set_parameters(self, params: dict, resolved: bool = False) -> None:
        """Set parameters by name (a coded Integer such as ``driver`` also by
        its name, e.g. ``"two_dof"``). ``resolved``: the values are already
        as :func:`seatfmu.fmu.parameters.resolve` gives them (not converted again)."""
        from fmpy.fmi2 import fmi2Integer, fmi2Real, fmi2ValueReference

        from .parameters import convert

        # one fmi2SetReal and one fmi2SetInteger for the whole set (a set of
        # the linearisation's checks is ~100 values: one call each cost more than the rest)
        by_kind: dict[str, tuple[list, list]] = {"Real": ([], []), "Integer": ([], [])}
        for name, value in params.items():
            v, kind = self._parameter(name)
            if not resolved:
                value = convert(name, value, self.path)
            if kind == "Boolean" and self.fmi_version == 2:
                from fmpy.fmi2 import fmi2Boolean

                vr = (fmi2ValueReference * 1)(v.valueReference)
                self._check("fmi2SetBoolean",
                            self.dll.fmi2SetBoolean(self.component, vr, 1, (fmi2Boolean * 1)(int(bool(value)))))
            elif kind in by_kind:
                by_kind[kind][0].append(v.valueReference)
                by_kind[kind][1].append(value)
            else:
                raise ValueError(f"parameter {name} of type {v.type} is not supported")
        for kind, ctype, call in (("Real", fmi2Real, self.dll.fmi2SetReal),
                                  ("Integer", fmi2Integer, self.dll.fmi2SetInteger)):
            vrs, values = by_kind[kind]
            if vrs:
                n = len(vrs)
                self._check(call.__name__, call(self.component, (fmi2ValueReference * n)(*vrs), n, (ctype * n)(*values)))

    def _parameter(self, name: str):
        """(variable, FMI 2.0 type) of a parameter, looked up once."""
        try:
            return self._parameters_seen[name]
        except AttributeError:
            self._parameters_seen = {}
        except KeyError:
            pass
        v = self._variable(name)
        if v.causality != "parameter":
            raise ValueError(f"{name} is not a parameter of the FMU")
        self._parameters_seen[name] = found = (v, self._type(name))
        return found

    # -- simulation -------------------------------------------------------

    def start(
        self,
        params: dict | None = None,
        a_floor: float = 0.0,
        start_time: float = 0.0,
        outputs: tuple[str, ...] = DEFAULT_OUTPUTS,
        tolerance: float | None = None,
        resolved: bool = False,
    ) -> dict[str, float]:
        """Reset, set parameters and initialise at rest at ``start_time``
        with floor acceleration ``a_floor``; later ``advance`` calls return
        ``outputs``. Returns the outputs at the start. ``resolved``: see
        :meth:`set_parameters`."""
        from fmpy.fmi2 import fmi2Boolean, fmi2Integer, fmi2Real, fmi2ValueReference

        dll, comp = self.dll, self.component
        if not self._fresh:
            watchdog.calling("fmi2Reset")
            self._check("fmi2Reset", dll.fmi2Reset(comp))
        self._fresh = False
        self.messages.clear()
        if params:
            watchdog.calling("parameters")
            self.set_parameters(params, resolved)
        name_in, scale_in = self._lab("a_floor")
        self._in_scale = scale_in  # FMU input x scale = SI: the FMU gets SI / scale
        # derivatives only to an FMU that can take them; else it holds each value over its step
        self._derivatives = self.mapping is None or self.mapping.input_derivatives
        self._vr_in = (fmi2ValueReference * 1)(self._variable(name_in).valueReference)
        a_floor = a_floor / scale_in if scale_in != 1.0 else a_floor
        self._value_in = (fmi2Real * 1)(a_floor)
        self._value_der = (fmi2Real * 1)(0.0)
        self._order = (fmi2Integer * 1)(1)
        watchdog.calling("fmi2SetReal", start_time)
        self._check("fmi2SetReal", dll.fmi2SetReal(comp, self._vr_in, 1, self._value_in))
        watchdog.calling("fmi2SetupExperiment")
        self._check(
            "fmi2SetupExperiment",
            dll.fmi2SetupExperiment(comp, tolerance is not None, tolerance or 0.0, start_time, False, 0.0),
        )
        watchdog.calling("fmi2EnterInitializationMode")
        self._check("fmi2EnterInitializationMode", dll.fmi2EnterInitializationMode(comp))
        watchdog.calling("fmi2ExitInitializationMode")
        self._check("fmi2ExitInitializationMode", dll.fmi2ExitInitializationMode(comp))
        self.time = float(start_time)

        # Outputs grouped by type, each group read with one call per step
        # (groups hold the lab's names; an output the FMU lacks reads as zero).
        fmu_names = {n: self._lab(n) for n in outputs}
        self._missing = [n for n in outputs if fmu_names[n][0] is None]
        self._scales = {n: sc for n, (v, sc) in fmu_names.items() if v is not None and sc != 1.0}
        self._groups = []
        for kind, getter, ctype in (
            ("Real", dll.fmi2GetReal, fmi2Real),
            ("Integer", dll.fmi2GetInteger, fmi2Integer),
            ("Boolean", dll.fmi2GetBoolean, fmi2Boolean),
        ):
            names = [n for n in outputs if fmu_names[n][0] is not None and self._type(fmu_names[n][0]) == kind]
            if names:
                vrs = (fmi2ValueReference * len(names))(*[self.variables[fmu_names[n][0]].valueReference
                                                          for n in names])
                self._groups.append((names, getter, vrs, (ctype * len(names))()))
        initial = dict.fromkeys(self._missing, 0.0)
        for names, getter, vrs, buf in self._groups:
            watchdog.calling(getter.__name__, start_time)
            self._check(getter.__name__, getter(comp, vrs, len(names), buf))
            initial.update(zip(names, buf))
        watchdog.idle()
        for n, sc in self._scales.items():
            initial[n] = initial[n] * sc
        return initial

    # A discarded step is retried in halves this many times at most.
    MAX_HALVINGS = 10

    def advance(self, t: np.ndarray, a_floor: np.ndarray, a_floor_slope: np.ndarray | None = None) -> dict:
        """Step over the communication points ``t`` (t[0] = the current time).

        On [t[k], t[k+1]) the FMU gets a_floor[k] (m/s2) and, if given, the
        slope a_floor_slope[k] (m/s3) through fmi2SetRealInputDerivatives.
        Returns each output at t[1:], read right after the step to it.

        A step the FMU discards (fmi2Discard: its integrator could not finish
        it) is retried in halves, up to MAX_HALVINGS times, when the FMU can
        save and restore its state; the outputs are still read at t[k+1].
        """
        t = np.asarray(t, dtype=float)
        a = np.asarray(a_floor, dtype=float)
        n_steps = len(t) - 1
        if n_steps < 1 or len(a) < n_steps:
            raise ValueError("need at least two communication points and one input value per step")
        slope = None if a_floor_slope is None or not self._derivatives else np.asarray(a_floor_slope, dtype=float)
        a = a[:n_steps]
        slope = None if slope is None else slope[:n_steps]
        if self._in_scale != 1.0:  # the FMU's own input unit
            a = a / self._in_scale
            slope = None if slope is None else slope / self._in_scale
        stores = [np.empty((n_steps, len(names))) for names, *_ in self._groups]
        can_retry = bool(getattr(self.model_description.coSimulation, "canGetAndSetFMUstate", False))
        try:
            self._advance(t, a, slope, n_steps, stores, can_retry)
        finally:
            watchdog.idle()
        self.time = float(t[-1])
        result = {}
        for (names, *_), store in zip(self._groups, stores):
            for j, name in enumerate(names):
                result[name] = store[:, j].copy()
        for name, sc in self._scales.items():
            result[name] *= sc
        for name in self._missing:
            result[name] = np.zeros(n_steps)
        return result

    def _advance(self, t, a, slope, n_steps: int, stores, can_retry: bool) -> None:
        k0 = 0
        while k0 < n_steps:
            # The state at the segment's start, so that a discarded step can be
            # reached again: one fmi2GetFMUstate per segment, none per step.
            if can_retry:
                self._save_state("_segment_state")
            failure = self._run_segment(t, a, slope, k0, n_steps, stores)
            if failure is None:
                break
            status, k, call = failure
            if not (status == 2 and call == "fmi2DoStep" and can_retry):
                when = t[k + 1] if call.startswith("fmi2Get") else t[k]
                self._check(f"{call} at t = {when:.6g} s", status)
            # back to step k's start: restore the segment's start and repeat
            # its steps (the same calls, so the same values), then halve step k
            self._restore_state("_segment_state")
            if k > k0 and self._run_segment(t, a, slope, k0, k, stores) is not None:
                raise RuntimeError(f"repeating the steps from t = {t[k0]:.6g} s to {t[k]:.6g} s did not repeat them")
            self._retry_in_halves(t, a, slope, k, stores)
            k0 = k + 1

    def _save_state(self, slot: str) -> None:
        state = getattr(self, slot, None)
        if state is None:
            state = ctypes.c_void_p()
            setattr(self, slot, state)
        # into the same handle each time (FMI 2.0: an existing state is overwritten)
        watchdog.calling("fmi2GetFMUstate", self.time)
        self._check("fmi2GetFMUstate", self.dll.fmi2GetFMUstate(self.component, ctypes.byref(state)))

    def _restore_state(self, slot: str) -> None:
        watchdog.calling("fmi2SetFMUstate", self.time)
        self._check("fmi2SetFMUstate", self.dll.fmi2SetFMUstate(self.component, getattr(self, slot)))

    def _run_segment(self, t, a, slope, k0: int, k1: int, stores):
        """Steps k0..k1-1, outputs into stores; None, or (status, step, call)
        of the call that returned worse than fmi2Warning."""
        if self._native_loop is not None:
            return self._segment_native(t, a, slope, k0, k1, stores)
        comp = self.component
        vr_in, value_in, value_der, order = self._vr_in, self._value_in, self._value_der, self._order
        set_real, set_der, do_step = self.dll.fmi2SetReal, self.dll.fmi2SetRealInputDerivatives, self.dll.fmi2DoStep
        groups = [(getter, vrs, len(names), buf, store)
                  for (names, getter, vrs, buf), store in zip(self._groups, stores)]
        beat, do_step_code = watchdog.current(), watchdog.CODES["fmi2DoStep"]
        for k in range(k0, k1):
            if beat is not None:  # the step in progress, as the native loop writes it (nothing without a watchdog)
                beat.call, beat.t, beat.count = do_step_code, t[k], beat.count + 1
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
                return status, k, "fmi2DoStep"
            for getter, vrs, n, buf, store in groups:
                status = getter(comp, vrs, n, buf)
                if status > 1:
                    return status, k, getter.__name__
                store[k] = buf
        return None

    def _segment_native(self, t, a, slope, k0: int, k1: int, stores):
        """``_run_segment`` through the native loop: the same FMI calls in the same order."""
        from . import native

        kinds = {"fmi2GetReal": "Real", "fmi2GetInteger": "Integer", "fmi2GetBoolean": "Boolean"}
        vrs = {kinds[getter.__name__]: list(refs) for _, getter, refs, _ in self._groups}
        out, status, k, call = native.step(self._native_loop, self.dll, self.component, self._vr_in[0],
                                           t[k0:k1 + 1], a[k0:k1], None if slope is None else slope[k0:k1], vrs,
                                           beat=watchdog.current())
        done = k if status > 1 else k1 - k0  # rows filled
        for (names, getter, _, _), store in zip(self._groups, stores):
            store[k0:k0 + done] = out[kinds[getter.__name__]][:done].astype(float)  # as the Python loop stores them
        return (status, k0 + k, call) if status > 1 else None

    def _retry_in_halves(self, t, a, slope, k: int, stores) -> None:
        """Step k again from its start in 2, 4, ... equal parts (the input held,
        or continued along its slope), each part restored and halved again if
        discarded; then read the outputs at t[k+1] into stores[k]."""
        from fmpy.fmi2 import fmi2Real

        dll, comp = self.dll, self.component
        t0, t1 = float(t[k]), float(t[k + 1])
        level, done = 1, 0  # done parts of 2**level
        value, der = (fmi2Real * 1)(), (fmi2Real * 1)()
        while done < 2 ** level:
            ts = t0 + done * (t1 - t0) / 2 ** level
            te = t1 if done + 1 == 2 ** level else t0 + (done + 1) * (t1 - t0) / 2 ** level
            self._save_state("_part_state")
            value[0] = a[k] if slope is None else a[k] + slope[k] * (ts - t0)
            self._check(f"fmi2SetReal at t = {ts:.6g} s", dll.fmi2SetReal(comp, self._vr_in, 1, value))
            if slope is not None:
                der[0] = slope[k]
                self._check(f"fmi2SetRealInputDerivatives at t = {ts:.6g} s",
                            dll.fmi2SetRealInputDerivatives(comp, self._vr_in, 1, self._order, der))
            watchdog.calling("fmi2DoStep", ts)
            status = dll.fmi2DoStep(comp, ts, te - ts, 0)
            if status == 2:
                if level == self.MAX_HALVINGS:
                    self._check(f"fmi2DoStep at t = {ts:.6g} s (the step from {t0:.6g} s to {t1:.6g} s halved "
                                f"{level} times, to {te - ts:.3g} s)", status)
                self._restore_state("_part_state")
                level, done = level + 1, 2 * done
                continue
            self._check(f"fmi2DoStep at t = {ts:.6g} s", status)
            done += 1
        for (names, getter, vrs, buf), store in zip(self._groups, stores):
            self._check(f"{getter.__name__} at t = {t1:.6g} s", getter(comp, vrs, len(names), buf))
            store[k] = buf

    def get(self, names) -> dict:
        """Current values of any variables, by name (one call per type); under
        a mapping the lab's names in SI units, zero for an output the FMU lacks."""
        from fmpy.fmi2 import fmi2Boolean, fmi2Integer, fmi2Real, fmi2ValueReference

        lab = {n: self._lab(n) for n in names}
        values = {n: 0 if n == "stop_impacts" else 0.0 for n, (v, _) in lab.items() if v is None}
        for kinds, getter, ctype in ((("Real",), self.dll.fmi2GetReal, fmi2Real),
                                     (("Integer", "Enumeration"), self.dll.fmi2GetInteger, fmi2Integer),
                                     (("Boolean",), self.dll.fmi2GetBoolean, fmi2Boolean)):
            sel = [n for n in names if lab[n][0] is not None and self._type(lab[n][0]) in kinds]
            if sel:
                buf = (ctype * len(sel))()
                vrs = (fmi2ValueReference * len(sel))(*[self.variables[lab[n][0]].valueReference for n in sel])
                self._check(getter.__name__, getter(self.component, vrs, len(sel), buf))
                values.update(zip(sel, buf))
        for n, (v, sc) in lab.items():
            if v is not None and sc != 1.0:
                values[n] = values[n] * sc
        return values

    def simulate(
        self,
        t: np.ndarray,
        a_floor: np.ndarray,
        a_floor_slope: np.ndarray | None = None,
        params: dict | None = None,
        outputs: tuple[str, ...] = DEFAULT_OUTPUTS,
        tolerance: float | None = None,
    ) -> dict[str, np.ndarray]:
        """Run from rest over the communication points ``t`` with the input
        convention of ``advance``; returns each output at every t[k]."""
        initial = self.start(params, float(np.asarray(a_floor)[0]), float(t[0]), outputs, tolerance)
        rest = self.advance(t, a_floor, a_floor_slope)
        return {name: np.concatenate(([initial[name]], rest[name])) for name in rest}


_checker = None  # the process's one instance for check_parameters


def check_parameters(params: dict) -> dict:
    """Ask the FMU whether it accepts ``params`` (every rule, those of the
    XML and those of the C core): returns the resolved set, or raises
    ParameterError with the FMU's own message. Loads the FMU once per process."""
    global _checker
    import atexit

    from .parameters import ParameterError, resolve

    full = resolve(params)
    if _checker is None:
        _checker = SeatFMU(instance_name="parameter-check")
        atexit.register(_checker.close)
    try:
        _checker.start(full, resolved=True)
    except FMIError as exc:
        raise ParameterError(exc.messages[-1].partition(": ")[2] if exc.messages else str(exc)) from None
    return full
