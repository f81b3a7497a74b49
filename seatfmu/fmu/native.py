"""The native stepping loop (native_loop.c), loaded with ctypes.

``pip install .`` compiles it beside the FMU into the package; in a source
checkout it is compiled on first use into build/native/. Where it cannot be
built (no C compiler) or ``SEATFMU_NATIVE_LOOP=0`` is set, ``library()``
returns None and the harness steps from Python instead, with the same calls
in the same order and so the same results.
"""

from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
import sys
import tempfile
from functools import lru_cache
from pathlib import Path

SOURCE = Path(__file__).resolve().with_name("native_loop.c")
LIBRARY_NAME = "_native_loop" + (".dll" if sys.platform == "win32" else ".dylib" if sys.platform == "darwin" else ".so")
CFLAGS = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-fPIC", "-fvisibility=hidden", "-shared"]

CALLS = {1: "fmi2SetReal", 2: "fmi2SetRealInputDerivatives", 3: "fmi2DoStep", 4: "fmi2GetReal",
         5: "fmi2GetInteger", 6: "fmi2GetBoolean",
         # the closed loop's (seat_closed_loop)
         7: "fmi2GetReal (sensors)", 8: "fmi2GetReal (controller)", 9: "fmi2SetReal (controller)",
         10: "fmi2SetReal (commands)", 11: "fmi2DoStep (controller)"}


class Controller(ctypes.Structure):
    """native_loop.c's Controller: a controller FMU in the loop (seatfmu.fmu.closed_loop)."""

    _fields_ = [("component", ctypes.c_void_p), ("get_real", ctypes.c_void_p), ("set_real", ctypes.c_void_p),
                ("do_step", ctypes.c_void_p), ("vr_sensor_seat", ctypes.c_void_p),
                ("vr_sensor_controller", ctypes.c_void_p), ("n_sensor", ctypes.c_size_t),
                ("vr_command_controller", ctypes.c_void_p), ("vr_command_seat", ctypes.c_void_p),
                ("n_command", ctypes.c_size_t), ("sensor", ctypes.c_void_p), ("command", ctypes.c_void_p),
                ("record", ctypes.c_void_p)]


def compile_library(output: Path, cc: str | None = None) -> Path:
    """Compile native_loop.c into ``output`` (atomically); raises RuntimeError."""
    cc = cc or os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not cc:
        raise RuntimeError("no C compiler found for the native stepping loop (install gcc, or set CC)")
    output.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=output.parent) as tmp:
        tmp_lib = Path(tmp) / output.name
        result = subprocess.run([cc, *CFLAGS, str(SOURCE), "-o", str(tmp_lib)], capture_output=True, text=True)
        if result.returncode != 0:
            raise RuntimeError(f"compiling {SOURCE.name} failed: {result.stderr.strip()}")
        os.replace(tmp_lib, output)
    return output


def _library_path() -> Path | None:
    from ..locations import BUILD_DIR, PACKAGE_DIR, in_checkout

    if in_checkout():
        built = BUILD_DIR / "native" / LIBRARY_NAME
        if not built.exists() or built.stat().st_mtime < SOURCE.stat().st_mtime:
            try:
                compile_library(built)
            except (RuntimeError, OSError):
                return None
        return built
    packaged = PACKAGE_DIR / LIBRARY_NAME
    return packaged if packaged.exists() else None


@lru_cache(maxsize=None)
def _load():
    if os.environ.get("SEATFMU_NATIVE_LOOP") == "0":
        return None
    path = _library_path()
    if path is None:
        return None
    try:
        lib = ctypes.CDLL(str(path))
    except OSError:
        return None
    P = ctypes.c_void_p
    args = [P, P, P, P, P, P, P, ctypes.c_uint, P, P, P, ctypes.c_size_t,
            P, ctypes.c_size_t, P, P, ctypes.c_size_t, P, P, ctypes.c_size_t, P]
    tail = [ctypes.POINTER(ctypes.c_size_t), ctypes.POINTER(ctypes.c_int), P]  # failed step, call; the beat
    fn, closed = lib.seat_native_loop, lib.seat_closed_loop
    fn.restype = closed.restype = ctypes.c_int
    fn.argtypes = args + tail
    closed.argtypes = args + [ctypes.POINTER(Controller)] + tail
    return fn, closed


def library():
    """The loop function, or None where the native loop is not available."""
    loaded = _load()
    return None if loaded is None else loaded[0]


def closed_loop_library():
    """The loop function with a controller in the loop (seat_closed_loop), or None."""
    loaded = _load()
    return None if loaded is None else loaded[1]


def address(dll, name: str) -> int:
    return ctypes.cast(getattr(dll, name), ctypes.c_void_p).value


def step(loop, dll, component, vr_in: int, t, a, slope, vrs: dict[str, list[int]], controller=None, beat=None):
    """Run ``len(t) - 1`` steps with ``loop`` (from :func:`library`) on the
    FMU instance ``component`` of the loaded library ``dll``.

    ``vrs`` maps "Real", "Integer", "Boolean" to the value references to read
    after each step. Returns ``(outputs, status, failed_step, failed_call)``:
    outputs maps each type to an array (steps x variables) whose rows up to
    the failed step are filled; failed_call names the FMI function that
    stopped the loop, or is None. ``controller``: a :class:`Controller`, for
    ``loop`` from :func:`closed_loop_library`. ``beat``: a seatfmu.fmu.watchdog.Beat the
    loop updates before each call (None: no watchdog).
    """
    import numpy as np

    t = np.ascontiguousarray(t, dtype=np.float64)
    a = np.ascontiguousarray(a, dtype=np.float64)
    n = len(t) - 1
    s = None if slope is None else np.ascontiguousarray(slope, dtype=np.float64)
    out = {kind: np.zeros((n, len(vrs.get(kind, ()))), dtype=np.float64 if kind == "Real" else np.intc)
           for kind in ("Real", "Integer", "Boolean")}
    refs = {kind: np.ascontiguousarray(vrs.get(kind, ()), dtype=np.uintc) for kind in out}
    ptr = lambda x: None if x is None else x.ctypes.data  # noqa: E731
    failed_step, failed_call = ctypes.c_size_t(0), ctypes.c_int(0)
    status = loop(component, address(dll, "fmi2SetReal"), address(dll, "fmi2SetRealInputDerivatives"),
                  address(dll, "fmi2DoStep"), address(dll, "fmi2GetReal"), address(dll, "fmi2GetInteger"),
                  address(dll, "fmi2GetBoolean"), vr_in, ptr(t), ptr(a), ptr(s), n,
                  ptr(refs["Real"]), len(refs["Real"]), ptr(out["Real"]),
                  ptr(refs["Integer"]), len(refs["Integer"]), ptr(out["Integer"]),
                  ptr(refs["Boolean"]), len(refs["Boolean"]), ptr(out["Boolean"]),
                  *(() if controller is None else (ctypes.byref(controller),)),
                  ctypes.byref(failed_step), ctypes.byref(failed_call),
                  None if beat is None else ctypes.addressof(beat))
    call = CALLS.get(failed_call.value) if status > 1 else None
    return out, status, int(failed_step.value), call
