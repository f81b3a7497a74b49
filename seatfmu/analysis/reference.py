"""Reference (oracle) simulation of the seat-suspension-driver model.

Written from ``shared/MODEL.md`` (sections 4 and 5) alone, independently of the
FMU's C core, so that the FMU can be tested against it. It trades speed for
clarity and accuracy:

* every nonlinearity is a *hybrid mode*, never a smoothed function: the spring
  region (free / extension stop / compression stop), the damper stage (bleed /
  blow-off, with its sign) and the friction state (sticking, or sliding up or
  down, with true stick-slip);
* each switch is located by a terminal event of :func:`scipy.integrate.solve_ivp`
  (DOP853, tight tolerances) and the integration restarts in the new mode;
* the integration also restarts at every communication point, where the input
  may jump (FMI co-simulation convention, see :func:`simulate`).

Choices where MODEL.md leaves room (kept visible here and in the code):

* ``FCD = 0`` means no friction element: the suspension never sticks and no
  velocity-zero events are tracked;
* ``Vs = 0`` means a linear damper of rate ``C1B`` (no knee);
* ``stiction_ratio < 1`` is rejected (a break-away at FCS would slide against
  the net force and chatter);
* at zero sliding velocity: stick if ``|Ff_req| <= FCS``, else slide on in the
  direction of ``Ff_req``; a break-away is placed at the first instant where
  ``|Ff_req| > FCS`` strictly (a few ulps after the located root), so the new
  sliding motion starts in the right direction even with ``stiction_ratio = 1``;
* ``theta(x1) = atan2(MH + x1, HD)``, equal to ``atan((MH + x1) / HD)`` for HD > 0.

Body models as a tree (the brief of issue 9, restating MODEL.md section 5 for
any number of bodies): the root is ``m0``, the mass on the cushion; tree masses
``i = 1..nb`` each hang from a parent (``m0`` or an earlier tree mass) through a
spring and a damper: the force on mass i is ``-(k (z_i - z_parent) + c (z_i' -
z_parent'))``, its reaction acts on the parent. ``driver`` 1 (rigid) has no tree
mass, 2 (one_dof) ``m1, K1, C1`` on m0, 3 (two_dof) ``m1, K1, C1`` and ``m2, K2,
C2`` both on m0, 4 (body_tree) ``body_count`` masses ``body_mass_i`` on
``body_k_i, body_c_i`` from ``body_parent_i``; see :func:`body_tree`.

Contact element (body_tree only, ``contact_k > 0``): the cushion (``Kc, Cc``,
between the seat frame z1 and a massless interface point zp) and the contact
(``contact_k, contact_c``, between zp and m0) act in series. The point is one
first-order state, the cushion deflection ``xc = zp - z1``, whose rate follows
from the force balance ``Kc xc + Cc xc' = contact_k (x2 - xc) + contact_c (x2' -
xc')``. If ``Cc = contact_c = 0`` the point is algebraic (two springs in series,
``xc = contact_k x2 / (Kc + contact_k)``) and no state is added. The FMU
refuses that case (its first-order state needs damping on one side), and so
does :func:`simulate`, which takes the FMU's rules; the model class keeps it. ``a_seat`` is then ``zp''`` (the
seat-pad accelerometer), ``a_body0`` is m0's acceleration.

Parameters are taken as the FMU takes them: every value through the model
description's types and bounds and the FMU's own rules
(:func:`seatfmu.fmu.check_parameters`, which asks the FMU), a parameter not
given at its start value; coded parameters by code or name.

Sign convention (MODEL.md section 2): absolute displacements ``z0`` (floor),
``z1`` (suspension mass ``ms``), ``z2`` (``m0`` on the cushion), then the tree
masses (``z3`` = ``m1``, ``z4`` = ``m2`` for the thesis drivers), positive up,
from static equilibrium. States are the relative coordinates ``x1 = z1 - z0``,
``x2 = z2 - z1``, ``x_{2+i} = z_i - z_parent(i)`` (tree mass i; ``x3 = z3 - z2``,
``x4 = z4 - z2`` for the thesis drivers) and their rates; the state vector is
``[x1, ..., xn, v1, ..., vn]`` with ``n = 2 + nb`` (2 rigid, 3 one_dof, 4
two_dof), followed by ``xc`` when the contact element adds its state. Without a
contact element ``x2`` is the cushion deflection; with one it is the cushion
plus the contact deflection. SI units throughout (m, m/s, m/s^2, N, rad).
"""

from __future__ import annotations

import math
from collections import deque
from typing import Mapping, NamedTuple

import numpy as np

from ..errors import RunError
from ..fmu import parameters
from ..fmu.parameters import code_name
from ..fmu.presets import damper_horizontal_distance

__all__ = [
    "BodyTree",
    "Modes",
    "ZenoError",
    "body_tree",
    "derivatives",
    "output_names",
    "simulate",
    "simulate_sine",
]

MAX_BODIES = 5  # tree masses above m0 (the model description's body_count max)

# Outputs, in the order documented in simulate(); the extras are the oracle's
# own (not FMU outputs): time, the input in force and the velocities a
# mechanical-energy check needs.
_OUTPUTS = (
    "travel", "travel_velocity", "cushion_deflection", "body1_deflection",
    "body2_deflection", "a_suspension", "a_seat", "a_body1", "a_body2",
    "F_spring", "F_damper", "F_friction", "F_cushion", "F_suspension",
    "damper_angle", "stop_contact", "friction_locked", "damper_stage",
    "stop_impacts", "body3_deflection", "body4_deflection", "body5_deflection",
    "a_body3", "a_body4", "a_body5", "a_body0", "contact_deflection",
)
_EXTRAS = ("time", "a_floor", "cushion_velocity", "body1_velocity", "body2_velocity",
           "body3_velocity", "body4_velocity", "body5_velocity", "contact_velocity")

STUCK = 0  # friction mode value for "sticking"; sliding is +1 (x1' > 0) or -1


class BodyTree(NamedTuple):
    """The seated body above the cushion as a tree rooted at m0.

    masses, parents, k, c: one entry per tree mass i = 1..nb (parent 0 = m0,
    else an earlier tree mass), spring and damper to the parent.
    contact_k, contact_c: the contact element between cushion and m0
    (contact_k = 0: none, the cushion acts on m0 directly).
    """

    m0: float
    masses: tuple
    parents: tuple
    k: tuple
    c: tuple
    contact_k: float
    contact_c: float


def body_tree(params: Mapping) -> BodyTree:
    """The body tree a parameter set describes (``driver`` by code or name):
    rigid no tree mass; one_dof m1 on K1, C1 from m0; two_dof m1 on K1, C1 and
    m2 on K2, C2, both from m0; body_tree ``body_count`` masses ``body_mass_i``
    on ``body_k_i``, ``body_c_i`` from ``body_parent_i``, and the contact
    element ``contact_k``, ``contact_c`` (used by body_tree only)."""
    driver = code_name("driver", params["driver"])
    rows = []
    ck = cc = 0.0
    if driver in ("one_dof", "two_dof"):
        rows.append((params["m1"], 0, params["K1"], params["C1"]))
    if driver == "two_dof":
        rows.append((params["m2"], 0, params["K2"], params["C2"]))
    if driver == "body_tree":
        count = int(params["body_count"])
        if not 0 <= count <= MAX_BODIES:
            raise ValueError(f"body_count must be 0..{MAX_BODIES}, not {count}")
        for i in range(1, count + 1):
            parent = int(params[f"body_parent_{i}"])
            if not 0 <= parent < i:
                raise ValueError(f"body_parent_{i} = {parent} must be 0 (m0) or an earlier body mass 1..{i - 1}")
            rows.append((params[f"body_mass_{i}"], parent, params[f"body_k_{i}"], params[f"body_c_{i}"]))
        ck, cc = float(params["contact_k"]), float(params["contact_c"])
        if ck == 0:
            cc = 0.0  # contact_k = 0: no contact element at all
    elif driver not in ("rigid", "one_dof", "two_dof"):
        raise ValueError(f"driver {driver!r} has no body model")
    cols = list(zip(*rows)) if rows else [(), (), (), ()]
    return BodyTree(float(params["m0"]), tuple(map(float, cols[0])), tuple(map(int, cols[1])),
                    tuple(map(float, cols[2])), tuple(map(float, cols[3])), ck, cc)


def checked_parameters(params: Mapping) -> dict:
    """The parameter set as the FMU takes it, or ParameterError (a ValueError)
    with the FMU's own message: the model description's types and bounds,
    start values for parameters not given, and the rules of the FMU's C core
    (:func:`seatfmu.fmu.check_parameters` asks the FMU itself)."""
    from ..fmu.slave import check_parameters

    return check_parameters(dict(params))


class Modes(NamedTuple):
    """Discrete state of the hybrid model.

    stop:  -1 compression stop (x1 < -beta), 0 free travel, +1 extension stop.
    stage: 0 bleed (|Vr| <= Vs), +1 / -1 blow-off with Vr > Vs / Vr < -Vs.
    fric:  0 stuck (x1' held at 0), +1 / -1 sliding with Ff = +FCD / -FCD.
    """

    stop: int
    stage: int
    fric: int


class ZenoError(RunError, RuntimeError):
    """Mode switches accumulate in time (chattering / Zeno behaviour)."""


def output_names() -> tuple[str, ...]:
    """Names of the arrays returned by :func:`simulate` (FMU outputs, then extras)."""
    return _OUTPUTS + _EXTRAS


def _sign(v: float) -> int:
    return (v > 0) - (v < 0)


class _Model:
    """Parameters and force laws of MODEL.md sections 4-5 (scalar, plain floats)."""

    def __init__(self, params: Mapping):
        p = checked_parameters(params)
        mount = code_name("damper_mount", p["damper_mount"])
        # the suspension's force laws use these (the body tree's: body_tree())
        for k in ("ms", "Kc", "Cc", "K1A", "K1B_ext", "K1B_comp", "beta", "theta", "MH", "C1A", "C1B", "Vs",
                  "FCD", "stiction_ratio"):
            setattr(self, k, float(p[k]))
        tree = body_tree(p)
        self.m0 = tree.m0
        self.nb = len(tree.masses)
        self.n = 2 + self.nb
        self.body_m, self.body_k, self.body_c = tree.masses, tree.k, tree.c
        self.parent = tree.parents
        # children of m0 (index 0) and of each tree mass i (index i), in order
        self.children = [[j + 1 for j in range(self.nb) if tree.parents[j] == i] for i in range(self.nb + 1)]
        mass = "body_mass_{}" if code_name("driver", p["driver"]) == "body_tree" else "m{}"
        for name, v in [("ms", self.ms), ("m0", self.m0)] + [(mass.format(i + 1), v)
                                                            for i, v in enumerate(tree.masses)]:
            if not v > 0:
                raise ValueError(f"parameter {name} = {v!r} kg must be positive")
        self.contact = tree.contact_k > 0
        self.ck, self.cc = tree.contact_k, tree.contact_c
        # The interface point is a state unless it is massless and undamped on
        # both sides: then it is algebraic (two springs in series).
        self.point_state = self.contact and (self.Cc + self.cc) > 0
        self.size = 2 * self.n + (1 if self.point_state else 0)
        # stiction_ratio < 1 would make a break-away at FCS slide against the
        # net force and chatter for ever; MODEL.md requires >= 1.
        if self.stiction_ratio < 1:
            raise ValueError("stiction_ratio must be >= 1")
        self.FCS = self.stiction_ratio * self.FCD
        # FCD = 0: no friction element at all; nothing ever sticks.
        self.has_friction = self.FCD > 0
        # Vs = 0: the damper is linear with slope C1B, there is no knee.
        self.has_knee = self.Vs > 0
        self.variable_angle = mount == "variable_angle"
        if self.variable_angle:
            if self.MH <= 0 or not 0 < self.theta < math.pi / 2:
                raise ValueError("variable_angle needs MH > 0 and 0 < theta < pi/2")
            self.HD = float(damper_horizontal_distance(p))
        else:
            self.HD = math.nan
        self.sin_fixed = math.sin(self.theta)

    # -- force laws (MODEL.md section 4) ------------------------------------
    def angle(self, x1: float) -> float:
        """Damper angle theta (rad) at travel x1 (m)."""
        if self.variable_angle:
            # theta(x1) = atan((MH + x1) / HD); atan2 is the same for HD > 0.
            return math.atan2(self.MH + x1, self.HD)
        return self.theta

    def sin_angle(self, x1: float) -> float:
        if self.variable_angle:
            u = self.MH + x1
            return u / math.hypot(u, self.HD)  # = sin(atan(u / HD))
        return self.sin_fixed

    def spring(self, x1: float, stop: int) -> float:
        """Fk (N): spring plus bump stops, continuous at +-beta."""
        if stop == 0:
            return self.K1A * x1
        if stop > 0:
            return self.K1A * self.beta + self.K1B_ext * (x1 - self.beta)
        return -self.K1A * self.beta + self.K1B_comp * (x1 + self.beta)

    def damper(self, x1: float, v1: float, stage: int) -> float:
        """Fd (N): vertical component of the damper force FD sin(theta)."""
        s = self.sin_angle(x1)
        vr = v1 * s
        if stage == 0 or not self.has_knee:
            fa = (self.C1A if self.has_knee else self.C1B) * vr
        else:
            fa = self.C1A * self.Vs * stage + self.C1B * (vr - self.Vs * stage)
        return fa * s

    def cushion(self, q: list) -> tuple[float, float, float]:
        """(xc, xc', Fc): cushion deflection zp - z1 (m), its rate (m/s) and the
        cushion force Kc xc + Cc xc' (N), which the contact element carries on."""
        n = self.n
        if not self.contact:
            return q[1], q[n + 1], self.Kc * q[1] + self.Cc * q[n + 1]
        x2, v2 = q[1], q[n + 1]
        if self.point_state:
            xc = q[2 * n]
            # Kc xc + Cc xc' = ck (x2 - xc) + cc (x2' - xc'), solved for xc'
            vc = (self.ck * (x2 - xc) + self.cc * v2 - self.Kc * xc) / (self.Cc + self.cc)
        else:
            xc = self.ck * x2 / (self.Kc + self.ck)
            vc = self.ck * v2 / (self.Kc + self.ck)
        return xc, vc, self.Kc * xc + self.Cc * vc

    def cushion_acceleration(self, q: list, vc: float, ax2: float) -> float:
        """xc'' (m/s^2), the time derivative of the force balance in cushion()."""
        if not self.contact:
            return ax2
        v2 = q[self.n + 1]
        if self.point_state:
            return (self.ck * (v2 - vc) + self.cc * ax2 - self.Kc * vc) / (self.Cc + self.cc)
        return self.ck * ax2 / (self.Kc + self.ck)

    def body_forces(self, q: list) -> list:
        """Force (N) of each tree spring and damper, k x + c x' (positive in tension)."""
        n = self.n
        return [self.body_k[i] * q[2 + i] + self.body_c[i] * q[n + 2 + i] for i in range(self.nb)]

    def accelerations(self, q: list, fc: float) -> list:
        """Absolute accelerations of m0 (index 0) and of each tree mass (1..nb)."""
        fb = self.body_forces(q)
        acc = []
        for i, kids in enumerate(self.children):
            f = 0.0
            for j in kids:
                f += fb[j - 1]  # the reaction of each child's spring and damper
            if i == 0:
                acc.append((f - fc) / self.m0)
            else:
                acc.append((f - fb[i - 1]) / self.body_m[i - 1])
        return acc

    def holding_force(self, q: list, a0: float, stop: int) -> float:
        """Ff_req (N): friction force that keeps x1' = 0, from ms a0 = -(Fk + Ff) + Fc.

        Valid at x1' = 0, where the damper force is zero.
        """
        fc = self.cushion(q)[2]
        return fc - self.spring(q[0], stop) - self.ms * a0

    # -- equations of motion (MODEL.md section 5) ----------------------------
    def suspension_acceleration(self, q: list, a0: float, m: Modes, fc: float) -> float:
        """x1'' (m/s^2) in mode m."""
        if m.fric == STUCK:
            return 0.0  # x1 held: the suspension mass moves with the floor
        n = self.n
        fk = self.spring(q[0], m.stop)
        fd = self.damper(q[0], q[n], m.stage)
        # Written as (Ff_req - Ff) / ms so that its sign right after a
        # break-away agrees bit for bit with the break-away test.
        return ((fc - fk - fd - self.ms * a0) - m.fric * self.FCD) / self.ms

    def rhs(self, y: np.ndarray, a0: float, m: Modes) -> np.ndarray:
        n = self.n
        q = y.tolist()
        xc, vc, fc = self.cushion(q)
        acc = self.accelerations(q, fc)
        ax1 = self.suspension_acceleration(q, a0, m, fc)
        az1 = ax1 + a0
        d = [0.0] * self.size
        d[:n] = q[n:2 * n]
        d[n] = ax1
        d[n + 1] = acc[0] - az1
        for i in range(self.nb):
            d[n + 2 + i] = acc[i + 1] - acc[self.parent[i]]
        if self.point_state:
            d[2 * n] = vc
        return np.array(d)

    def outputs(self, t: float, y: np.ndarray, a0: float, m: Modes, impacts: int) -> dict:
        n = self.n
        q = y.tolist()
        x1, v1 = q[0], q[n]
        xc, vc, fc = self.cushion(q)
        acc = self.accelerations(q, fc)
        fk = self.spring(x1, m.stop)
        if m.fric == STUCK:
            fd = 0.0
            ff = self.holding_force(q, a0, m.stop)
            az1 = a0
            stage = 0
        else:
            fd = self.damper(x1, v1, m.stage)
            ff = m.fric * self.FCD
            az1 = (-(fk + fd + ff) + fc) / self.ms
            stage = 1 if (m.stage != 0 or (not self.has_knee and v1 != 0.0)) else 0
        # the driver-seat interface: zp = z1 + xc (m0 itself without a contact element)
        a_seat = az1 + self.cushion_acceleration(q, vc, acc[0] - az1) if self.contact else acc[0]
        out = {
            "travel": x1,
            "travel_velocity": v1,
            "cushion_deflection": xc,
            "a_suspension": az1,
            "a_seat": a_seat,
            "a_body0": acc[0],
            "contact_deflection": q[1] - xc if self.contact else 0.0,
            "F_spring": fk,
            "F_damper": fd,
            "F_friction": ff,
            "F_cushion": fc,
            "F_suspension": fk + fd + ff,
            "damper_angle": self.angle(x1),
            "stop_contact": m.stop,
            "friction_locked": 1 if m.fric == STUCK else 0,
            "damper_stage": stage,
            "stop_impacts": impacts,
            "time": t,
            "a_floor": a0,
            "cushion_velocity": vc,
            "contact_velocity": q[n + 1] - vc if self.contact else 0.0,
        }
        for i in range(MAX_BODIES):
            inside = i < self.nb
            out[f"body{i + 1}_deflection"] = q[2 + i] if inside else 0.0
            out[f"a_body{i + 1}"] = acc[i + 1] if inside else 0.0
            out[f"body{i + 1}_velocity"] = q[n + 2 + i] if inside else 0.0
        return out

    # -- mode logic ------------------------------------------------------------
    def region_modes(self, y: np.ndarray) -> tuple[int, int]:
        """Spring region and damper stage implied by a state (used at t0 only;
        later the modes follow the located events)."""
        x1, v1 = float(y[0]), float(y[self.n])
        stop = 1 if x1 > self.beta else (-1 if x1 < -self.beta else 0)
        vr = v1 * self.sin_angle(x1)
        stage = 0
        if self.has_knee and abs(vr) > self.Vs:
            stage = _sign(vr)
        return stop, stage

    def friction_at_rest(self, q: list, a0: float, stop: int) -> int:
        """Friction mode at x1' = 0: stick if |Ff_req| <= FCS, else slide along Ff_req."""
        if not self.has_friction:
            return 1
        ff_req = self.holding_force(q, a0, stop)
        if abs(ff_req) <= self.FCS:
            return STUCK
        return _sign(ff_req)

    def events(self, m: Modes, a: float, b: float, tk: float) -> list:
        """Terminal event functions active in mode m, each tagged with .kind."""
        n = self.n
        ev = []

        def add(fun, direction, kind):
            fun.terminal = True
            fun.direction = direction
            fun.kind = kind
            ev.append(fun)

        if m.fric == STUCK:
            # Sticking lasts while |Ff_req| <= FCS; x1 and the stop region are frozen.
            def ff_minus(t, y, m=m):
                return self.holding_force(y.tolist(), a + b * (t - tk), m.stop) - self.FCS

            def ff_plus(t, y, m=m):
                return self.holding_force(y.tolist(), a + b * (t - tk), m.stop) + self.FCS

            add(ff_minus, 1, "breakaway_up")
            add(ff_plus, -1, "breakaway_down")
            return ev

        beta = self.beta
        if m.stop == 0:
            add(lambda t, y: y[0] - beta, 1, "enter_ext")
            add(lambda t, y: y[0] + beta, -1, "enter_comp")
        elif m.stop > 0:
            add(lambda t, y: y[0] - beta, -1, "leave_ext")
        else:
            add(lambda t, y: y[0] + beta, 1, "leave_comp")

        if self.has_knee:
            vs = self.Vs

            def vr_minus(t, y):
                return y[n] * self.sin_angle(y[0]) - vs

            def vr_plus(t, y):
                return y[n] * self.sin_angle(y[0]) + vs

            if m.stage == 0:
                add(vr_minus, 1, "blowoff_up")
                add(vr_plus, -1, "blowoff_down")
            elif m.stage > 0:
                add(vr_minus, -1, "bleed")
            else:
                add(vr_plus, 1, "bleed")

        if self.has_friction:
            s = m.fric
            # Sliding ends when s * x1' falls to zero.
            add(lambda t, y: s * y[n], -1, "rest")
        return ev


def derivatives(params: Mapping, y, a0: float, modes: Modes) -> np.ndarray:
    """Time derivative of the state y = [x1..xn, v1..vn, (xc)] (SI, module
    docstring) for floor acceleration a0 (m/s^2) in the hybrid mode ``modes``
    (a :class:`Modes`)."""
    return _Model(params).rhs(np.asarray(y, dtype=float), float(a0), Modes(*modes))


class _ZenoGuard:
    """Raise ZenoError when `count` mode switches fall within `window` seconds."""

    def __init__(self, count: int = 100, window: float = 1e-6):
        self.count = count
        self.window = window
        self.times: deque = deque(maxlen=count)

    def event(self, t: float, kind: str) -> None:
        self.times.append(t)
        if len(self.times) == self.count and self.times[-1] - self.times[0] <= self.window:
            raise ZenoError(
                f"{self.count} mode switches within {self.window:g} s before t = {t:.9g} s "
                f"(last: {kind}); the hybrid model chatters here"
            )


def _initial_state(model: _Model, initial_state: Mapping | None) -> np.ndarray:
    n = model.n
    y = np.zeros(model.size)
    if not initial_state:
        return y
    top = 2 + MAX_BODIES
    names = [f"x{i}" for i in range(1, top + 1)] + [f"v{i}" for i in range(1, top + 1)] + ["xc"]
    for key, value in initial_state.items():
        if key not in names:
            raise ValueError(f"unknown initial-state key {key!r}; use x1..x{top}, v1..v{top} or xc")
        if key == "xc":
            if not model.point_state:
                raise ValueError("xc (cushion deflection) is a state only with a damped contact element")
            y[2 * n] = float(value)
            continue
        i = int(key[1:]) - 1
        if i >= n:
            if value != 0:
                raise ValueError(f"{key} does not exist for this driver model")
            continue
        y[i + (n if key[0] == "v" else 0)] = float(value)
    if not np.all(np.isfinite(y)):
        raise ValueError("initial state must be finite")
    return y


def _advance(model: _Model, y: np.ndarray, m: Modes, tk: float, tk1: float, a: float, b: float,
             rtol: float, atol: float, h_hint: float, guard: _ZenoGuard, impacts: int):
    """Integrate over one communication interval [tk, tk1] with input a + b (t - tk).

    Returns (y, modes, impacts, h_hint) at tk1.
    """
    from scipy.integrate import solve_ivp  # here, not at the top: commands that never call it start faster

    n = model.n
    t = tk

    def fun(s, yy):
        return model.rhs(yy, a + b * (s - tk), m)

    while t < tk1:
        events = model.events(m, a, b, tk)
        first = min(h_hint, tk1 - t)
        res = solve_ivp(
            fun, (t, tk1), y, method="DOP853", rtol=rtol, atol=atol, events=events or None,
            first_step=first if first > 0 else None,
            # A stuck segment needs the interpolant to place its break-away
            # just past the threshold (see below).
            dense_output=(m.fric == STUCK),
        )
        if res.status < 0:
            raise RuntimeError(f"integration failed at t = {t:.9g} s: {res.message}")
        if len(res.t) > 2:
            h_hint = float(np.max(np.diff(res.t[:-1])))
        elif len(res.t) == 2 and res.status == 0:
            h_hint = max(h_hint, float(res.t[1] - res.t[0]))
        if res.status == 0:
            return res.y[:, -1].copy(), m, impacts, h_hint

        # A terminal event: exactly one of the (all terminal) events fired.
        i = next(j for j, te in enumerate(res.t_events) if len(te))
        kind = events[i].kind
        te = float(res.t_events[i][0])
        ye = np.array(res.y_events[i][0], dtype=float)
        guard.event(te, kind)
        stop, stage, fric = m

        if kind in ("enter_ext", "enter_comp"):
            stop = 1 if kind == "enter_ext" else -1
            impacts += 1
        elif kind in ("leave_ext", "leave_comp"):
            stop = 0
        elif kind == "blowoff_up":
            stage = 1
        elif kind == "blowoff_down":
            stage = -1
        elif kind == "bleed":
            stage = 0
        elif kind == "rest":
            # x1' reached zero: hold it there exactly, then stick, or slide on
            # in the direction of the required holding force.
            ye[n] = 0.0
            stage = 0
            fric = model.friction_at_rest(ye.tolist(), a + b * (te - tk), stop)
        elif kind in ("breakaway_up", "breakaway_down"):
            s = 1 if kind == "breakaway_up" else -1
            x1_held = float(y[0])
            # The root is only located to a few ulps; step to the first instant
            # where s * Ff_req > FCS strictly, so that the sliding motion starts
            # in direction s (with stiction_ratio = 1 its initial acceleration
            # is ~0 and a root just short of the threshold would reverse it).
            delta = 4 * np.finfo(float).eps * max(abs(te), 1.0)
            tn, yn = te, ye
            for _ in range(60):
                if s * model.holding_force(yn.tolist(), a + b * (tn - tk), stop) > model.FCS:
                    break
                tc = te + delta
                if tc > tk1:
                    break
                tn, yn = tc, np.array(res.sol(tc), dtype=float)
                delta *= 2
            te, ye = tn, yn
            ye[0] = x1_held
            ye[n] = 0.0
            stage = 0
            fric = s
        else:  # pragma: no cover - all kinds are handled above
            raise AssertionError(kind)

        m = Modes(stop, stage, fric)
        y, t = ye, te
    return y, m, impacts, h_hint


def simulate(params: Mapping, t, a_floor, a_floor_slope=None, rtol: float = 1e-10,
             atol: float = 1e-12, initial_state: Mapping | None = None) -> dict:
    """Simulate the hybrid model for a piecewise-linear floor acceleration.

    Parameters
    ----------
    params : mapping
        Parameter set by FMU name (``presets.parameters``; SI units; coded
        parameters by code or name; a parameter not given takes its start
        value). Refused, with ParameterError (a ValueError), wherever the FMU
        refuses it.
    t : array_like, shape (N+1,)
        Strictly increasing communication points (s).
    a_floor : array_like, shape (N,) or (N+1,)
        Floor acceleration a0 (m/s^2) at the start of each interval; only the
        first N values are used.
    a_floor_slope : array_like, shape (N,) or (N+1,), optional
        d a0 / dt (m/s^3) over each interval; zero (input held) if omitted.
        On [t[k], t[k+1]) the input is ``a_floor[k] + a_floor_slope[k] (s - t[k])``.
    rtol, atol : float
        Tolerances of the DOP853 integration (atol in SI units of the states).
    initial_state : mapping, optional
        Initial x1..x7 (m), v1..v7 (m/s) and xc (m, the cushion deflection
        with a damped contact element) by those names (module docstring);
        default all zero (rest at static equilibrium).

    Returns
    -------
    dict of numpy arrays of length N+1, the outputs at each t[k]. For k >= 1
    they are the left limits at the end of interval k-1 (its input extrapolated
    to t[k], its final mode); for k = 0 the initial state with input a_floor[0].
    Keys: travel, travel_velocity, cushion_deflection (zp - z1),
    contact_deflection (z2 - zp, 0 without a contact element),
    body1_deflection .. body5_deflection (tree mass i relative to its parent;
    m, m/s; 0 where the driver model has no such body), a_suspension, a_seat
    (at the driver-seat interface zp: m0 without a contact element), a_body0
    (m0), a_body1 .. a_body5 (absolute accelerations, m/s^2), F_spring,
    F_damper (vertical), F_friction (holding force while stuck), F_cushion,
    F_suspension (N), damper_angle (rad), stop_contact (-1/0/+1),
    friction_locked (0/1), damper_stage (0 bleed, 1 blow-off), stop_impacts
    (entries into either stop since t[0]); extras not in the FMU: time (s),
    a_floor (the input in force at that output, m/s^2), cushion_velocity,
    contact_velocity, body1_velocity .. body5_velocity (rates of the
    deflections, m/s).

    Raises
    ------
    ValueError on bad parameters or inputs; ZenoError if mode switches
    accumulate (chattering).
    """
    model = _Model(params)
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or len(t) < 1 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise ValueError("t must be a non-empty, finite, strictly increasing 1-D array")
    N = len(t) - 1
    a = np.asarray(a_floor, dtype=float).ravel()
    if len(a) not in (N, N + 1) or len(a) == 0:
        raise ValueError(f"a_floor must have {N} or {N + 1} entries, not {len(a)}")
    slope = np.zeros(max(N, 1)) if a_floor_slope is None else np.asarray(a_floor_slope, dtype=float).ravel()
    if a_floor_slope is not None and len(slope) not in (N, N + 1):
        raise ValueError(f"a_floor_slope must have {N} or {N + 1} entries, not {len(slope)}")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(slope))):
        raise ValueError("a_floor and a_floor_slope must be finite")

    y = _initial_state(model, initial_state)
    stop, stage = model.region_modes(y)
    v1 = float(y[model.n])
    if v1 != 0.0:
        fric = _sign(v1) if model.has_friction else 1
    else:
        fric = model.friction_at_rest(y.tolist(), float(a[0]), stop)
    m = Modes(stop, stage, fric)
    impacts = 0
    guard = _ZenoGuard()

    rows = [model.outputs(float(t[0]), y, float(a[0]), m, impacts)]
    h_hint = float(t[1] - t[0]) if N else 0.0
    for k in range(N):
        ak, bk = float(a[k]), float(slope[k])
        if k > 0 and m.fric == STUCK:
            # The input may jump at a communication point: a stuck suspension
            # breaks away if the holding force needed now exceeds FCS.
            m = m._replace(fric=model.friction_at_rest(y.tolist(), ak, m.stop))
        y, m, impacts, h_hint = _advance(model, y, m, float(t[k]), float(t[k + 1]), ak, bk,
                                         rtol, atol, h_hint, guard, impacts)
        rows.append(model.outputs(float(t[k + 1]), y, ak + bk * float(t[k + 1] - t[k]), m, impacts))

    out = {}
    for key in _OUTPUTS + _EXTRAS:
        dtype = int if key in ("stop_contact", "friction_locked", "damper_stage", "stop_impacts") else float
        out[key] = np.array([r[key] for r in rows], dtype=dtype)
    return out


def sine_input(frequency_hz: float, amplitude_pp: float, duration: float, dt: float):
    """Communication points t (s), floor acceleration a0 (m/s^2) and its slope
    (m/s^3) at each point, for the floor displacement
    z0 = (amplitude_pp / 2) sin(2 pi f t) (amplitude_pp in m, peak to peak)."""
    n = int(round(duration / dt))
    if n < 1:
        raise ValueError("duration must be at least one step dt")
    t = np.arange(n + 1) * dt
    w = 2 * math.pi * frequency_hz
    z = amplitude_pp / 2
    a = -(w**2) * z * np.sin(w * t)
    slope = -(w**3) * z * np.cos(w * t)
    return t, a, slope


def simulate_sine(params: Mapping, frequency_hz: float, amplitude_pp: float, duration: float,
                  dt: float, **kwargs) -> dict:
    """Constant-displacement-amplitude sine (laboratory test, MODEL.md section 7).

    Floor displacement z0 = (amplitude_pp / 2) sin(2 pi f t), so
    a0 = -(2 pi f)^2 (amplitude_pp / 2) sin(2 pi f t); frequency in Hz,
    amplitude_pp in m, duration and communication step dt in s. The input is
    sampled at the communication points with its exact slope there (first-order
    hold). Extra keyword arguments go to :func:`simulate`.
    """
    t, a, slope = sine_input(frequency_hz, amplitude_pp, duration, dt)
    return simulate(params, t, a, slope, **kwargs)
