"""Physics tests of the reference (oracle) implementation, seatfmu/reference.py.

Each test checks the oracle against something derived independently here:
an analytic linear frequency response, exact rest, mechanical-energy
conservation and balance, the stick-slip rules of MODEL.md section 4 and the
damper-angle geometry.
"""

import math

import numpy as np
import pytest


from seatfmu import presets
from seatfmu import reference as ref

DRIVERS = ("rigid", "one_dof", "two_dof")


# --------------------------------------------------------------------------
# independent helpers
# --------------------------------------------------------------------------
def linear_matrices(p):
    """M, D, K in absolute coordinates [z1, z2, (z3), (z4)] and the floor
    coupling (Df, Kf), MODEL.md section 5 with a linear damper and no friction."""
    n = {1: 2, 2: 3, 3: 4}[p["driver"]]  # degrees of freedom of rigid, one_dof, two_dof
    cs = p["C1A"] * math.sin(p["theta"]) ** 2  # vertical damper rate
    masses = [p["ms"], p["m0"], p["m1"], p["m2"]][:n]
    M = np.diag(masses)
    K = np.zeros((n, n))
    D = np.zeros((n, n))

    def link(i, j, k, c):  # element between bodies i and j
        for A, v in ((K, k), (D, c)):
            A[i, i] += v
            A[j, j] += v
            A[i, j] -= v
            A[j, i] -= v

    K[0, 0] += p["K1A"]
    D[0, 0] += cs
    link(0, 1, p["Kc"], p["Cc"])
    if n >= 3:
        link(1, 2, p["K1"], p["C1"])
    if n >= 4:
        link(1, 3, p["K2"], p["C2"])
    Kf = np.zeros(n)
    Df = np.zeros(n)
    Kf[0] = p["K1A"]
    Df[0] = cs
    return M, D, K, Df, Kf


def linear_response(p, f):
    """Complex Z/Z0 of all bodies at frequency f (Hz): (-w^2 M + jw D + K) Z = (jw Df + Kf) Z0."""
    M, D, K, Df, Kf = linear_matrices(p)
    w = 2 * math.pi * f
    return np.linalg.solve(-(w**2) * M + 1j * w * D + K, 1j * w * Df + Kf)


def slowest_decay_rate(p):
    """Smallest -Re(eigenvalue) (1/s) of the free linear system."""
    M, D, K, _, _ = linear_matrices(p)
    n = len(M)
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ D]])
    return float(np.min(-np.linalg.eigvals(A).real))


def spring_energy(p, x1):
    """Potential energy (J) of the suspension spring with its stops."""
    x1 = np.asarray(x1, dtype=float)
    b, k = p["beta"], p["K1A"]
    u_free = 0.5 * k * x1**2
    de = x1 - b
    dc = x1 + b
    u_ext = 0.5 * k * b**2 + k * b * de + 0.5 * p["K1B_ext"] * de**2
    u_comp = 0.5 * k * b**2 - k * b * dc + 0.5 * p["K1B_comp"] * dc**2
    return np.where(x1 > b, u_ext, np.where(x1 < -b, u_comp, u_free))


def mechanical_energy(p, r):
    """Kinetic + potential energy (J) with the floor at rest (zero input)."""
    vz1 = r["travel_velocity"]
    vz2 = vz1 + r["cushion_velocity"]
    vz3 = vz2 + r["body1_velocity"]
    vz4 = vz2 + r["body2_velocity"]
    n = {1: 2, 2: 3, 3: 4}[p["driver"]]
    kin = 0.5 * p["ms"] * vz1**2 + 0.5 * p["m0"] * vz2**2
    pot = spring_energy(p, r["travel"]) + 0.5 * p["Kc"] * r["cushion_deflection"] ** 2
    if n >= 3:
        kin = kin + 0.5 * p["m1"] * vz3**2
        pot = pot + 0.5 * p["K1"] * r["body1_deflection"] ** 2
    if n >= 4:
        kin = kin + 0.5 * p["m2"] * vz4**2
        pot = pot + 0.5 * p["K2"] * r["body2_deflection"] ** 2
    return kin + pot


def hermite_path(t, x, v):
    """Cumulative path length integral |x'| dt (m) from samples of x and x',
    exact for the cubic Hermite interpolant of each interval."""
    out = [0.0]
    for k in range(len(t) - 1):
        h = t[k + 1] - t[k]
        xa, xb, va, vb = x[k], x[k + 1], v[k] * h, v[k + 1] * h

        def xs(s):
            return ((2 * s**3 - 3 * s**2 + 1) * xa + (s**3 - 2 * s**2 + s) * va
                    + (-2 * s**3 + 3 * s**2) * xb + (s**3 - s**2) * vb)

        c2 = 6 * xa + 3 * va - 6 * xb + 3 * vb
        c1 = -6 * xa - 4 * va + 6 * xb - 2 * vb
        c0 = va
        roots = [r.real for r in np.roots([c2, c1, c0]) if abs(r.imag) < 1e-12 and 0 < r.real < 1] \
            if (c2 or c1) else []
        pts = [0.0] + sorted(roots) + [1.0]
        out.append(out[-1] + sum(abs(xs(b) - xs(a)) for a, b in zip(pts[:-1], pts[1:])))
    return np.array(out)


def sine_amplitude(t, y, f):
    """Least-squares amplitude of the frequency-f component of y(t) (with offset)."""
    w = 2 * math.pi * f
    A = np.column_stack([np.ones_like(t), np.cos(w * t), np.sin(w * t)])
    c = np.linalg.lstsq(A, y, rcond=None)[0]
    return math.hypot(c[1], c[2])


def linear_params(driver):
    return presets.parameters("isri", driver, {
        "FCD": 0.0, "beta": 10.0, "C1B": 710.0, "C1A": 710.0, "damper_mount": "fixed_angle",
    })


def undamped(driver, **over):
    # no damper, so its mount is immaterial; fixed_angle because the FMU (and
    # so the oracle) refuses stops beyond MH with the variable-angle mount
    base = {"Cc": 0.0, "C1A": 0.0, "C1B": 0.0, "C1": 0.0, "C2": 0.0, "FCD": 0.0, "beta": 10.0,
            "damper_mount": "fixed_angle"}
    base.update(over)
    return presets.parameters("isri", driver, base)


# --------------------------------------------------------------------------
# (1) linear limit: transmissibility equals the analytic frequency response
# --------------------------------------------------------------------------
def hold_gain(f, dt):
    """|fundamental| of the oracle's input over that of the sine it samples.

    On each step the input is a(t_k) + a'(t_k) tau (first-order hold with the
    exact slope); for a = exp(jwt) its component at w is
    (1/dt) int_0^dt (1 + jw tau) exp(-jw tau) dtau = 1 + (w dt)^2 / 6 + ...
    """
    x = 2 * math.pi * f * dt
    i1 = (1 - np.exp(-1j * x)) / (1j * x)
    i2 = (1j / x) * ((1j * x + 1) * np.exp(-1j * x) - 1)
    return abs(i1 + i2)


@pytest.mark.parametrize("driver", DRIVERS)
def test_linear_transmissibility(driver):
    p = linear_params(driver)
    settle = 16.0 / slowest_decay_rate(p)  # transient below e^-16 of its start
    dt = 1e-3
    for f in (1.2, 4.0) if driver != "rigid" else (1.4, 2.6):
        cycles = math.ceil(1.0 * f)  # fit over an integer number of periods, >= 1 s
        duration = math.ceil((settle + cycles / f) / dt) * dt
        r = ref.simulate_sine(p, f, 0.02, duration, dt)
        nfit = int(round(cycles / f / dt))
        sl = slice(len(r["time"]) - nfit, len(r["time"]))
        a_sine = (2 * math.pi * f) ** 2 * 0.01
        H = linear_response(p, f)
        # (output, index of its body in H = [z1, z2, z3, z4] / z0, tolerance)
        checks = [("a_seat", 1, 1e-6), ("a_suspension", 0, 1e-4)]
        if driver != "rigid":
            checks.append(("a_body1", 2, 1e-4))
        for key, i, tol in checks:
            T_sim = sine_amplitude(r["time"][sl], r[key][sl], f) / a_sine
            # the requirement: 0.1 % against the sine's own amplitude ...
            assert T_sim == pytest.approx(abs(H[i]), rel=1e-3), (driver, f, key)
            # ... and much tighter once the input's first-order hold is accounted
            # for (the remainder is its aliased images, largest on the suspension)
            assert T_sim / hold_gain(f, dt) == pytest.approx(abs(H[i]), rel=tol), (driver, f, key)


def test_linear_response_limits():
    """The analytic reference itself: transmissibility -> 1 as f -> 0."""
    for driver in DRIVERS:
        H = linear_response(linear_params(driver), 1e-4)
        assert np.allclose(np.abs(H), 1.0, atol=1e-6)


# --------------------------------------------------------------------------
# (2) static equilibrium stays exactly at rest
# --------------------------------------------------------------------------
@pytest.mark.parametrize("driver", DRIVERS)
@pytest.mark.parametrize("fcd", [0.0, 20.0])
def test_static_equilibrium(driver, fcd):
    p = presets.parameters("isri", driver, {"FCD": fcd})
    t = np.linspace(0.0, 1.0, 101)
    r = ref.simulate(p, t, np.zeros(101))
    for key in ref.output_names():
        if key in ("time", "damper_angle", "friction_locked"):
            continue
        assert np.all(r[key] == 0), key
    assert np.all(r["damper_angle"] == p["theta"])
    assert np.all(r["friction_locked"] == (1 if fcd > 0 else 0))


# --------------------------------------------------------------------------
# (3) energy conservation without dissipation
# --------------------------------------------------------------------------
@pytest.mark.parametrize("driver", DRIVERS)
def test_energy_conserved_free_vibration(driver):
    p = undamped(driver)
    t = np.arange(0.0, 3.0 + 1e-9, 2e-3)
    r = ref.simulate(p, t, np.zeros(len(t)), initial_state={"x1": 0.02})
    E = mechanical_energy(p, r)
    assert E[0] == pytest.approx(0.5 * p["K1A"] * 0.02**2)
    assert np.max(np.abs(E - E[0])) < 1e-7 * E[0]
    assert np.all(r["stop_impacts"] == 0)
    assert r["travel"].min() < -0.015  # it really oscillates


@pytest.mark.parametrize("driver", ("rigid", "two_dof"))
def test_energy_conserved_with_stops(driver):
    p = undamped(driver, beta=0.01, K1B_ext=30000.0, K1B_comp=18000.0)
    t = np.arange(0.0, 3.0 + 1e-9, 2e-3)
    r = ref.simulate(p, t, np.zeros(len(t)), initial_state={"x1": 0.025})
    E = mechanical_energy(p, r)
    assert np.max(np.abs(E - E[0])) < 1e-7 * E[0]
    # both stops are hit, and every entry is counted
    assert set(np.unique(r["stop_contact"])) == {-1, 0, 1}
    entries = np.sum((r["stop_contact"][1:] != 0) & (r["stop_contact"][:-1] == 0))
    assert r["stop_impacts"][-1] >= entries >= 4
    # force continuity at the stops: F_spring follows the piecewise law
    x = r["travel"]
    fk = np.where(x > 0.01, p["K1A"] * 0.01 + 30000.0 * (x - 0.01),
                  np.where(x < -0.01, -p["K1A"] * 0.01 + 18000.0 * (x + 0.01), p["K1A"] * x))
    assert np.allclose(r["F_spring"], fk, rtol=1e-12, atol=1e-9)


# --------------------------------------------------------------------------
# (4) stick-slip
# --------------------------------------------------------------------------
def test_stuck_moves_with_floor():
    p = presets.parameters("isri", "rigid")
    r = ref.simulate_sine(p, 0.5, 0.0125, 4.0, 1e-3)  # |Ff_req| ~ (m0+ms) a0 ~ 4 N < 20 N
    assert np.all(r["friction_locked"] == 1)
    assert np.all(r["travel"] == 0.0)
    assert np.all(r["travel_velocity"] == 0.0)
    assert np.all(r["a_suspension"] == r["a_floor"])
    assert np.max(np.abs(r["F_friction"])) < p["FCD"]
    # the held force balances the suspension mass: Fc - Ff = ms a0 (Fk = Fd = 0)
    assert np.allclose(r["F_cushion"] - r["F_friction"], p["ms"] * r["a_floor"], atol=1e-12)


def test_breakaway_at_larger_amplitude():
    p = presets.parameters("isri", "rigid")
    r = ref.simulate_sine(p, 2.0, 0.025, 3.0, 1e-3)
    locked = r["friction_locked"] == 1
    assert locked[0] and not locked.all() and locked.any()
    assert np.max(np.abs(r["travel"])) > 1e-3
    # never held beyond the static limit; sliding friction is exactly +-FCD
    assert np.max(np.abs(r["F_friction"][locked])) <= p["FCD"] * (1 + 1e-12)
    sliding = ~locked
    assert np.allclose(np.abs(r["F_friction"][sliding]), p["FCD"], rtol=0, atol=0)
    # sliding friction opposes the sliding velocity
    moving = sliding & (np.abs(r["travel_velocity"]) > 1e-9)
    assert np.all(np.sign(r["F_friction"][moving]) == np.sign(r["travel_velocity"][moving]))


def test_stiction_ratio_holds_longer():
    # peak (m0+ms) a0 ~ 30 N: above FCD = 20 N, below FCS = 2 FCD = 40 N
    z = 30.0 / 71.2 / (2 * math.pi * 1.0) ** 2
    r1 = ref.simulate_sine(presets.parameters("isri", "rigid"), 1.0, 2 * z, 3.0, 2e-3)
    r2 = ref.simulate_sine(presets.parameters("isri", "rigid", {"stiction_ratio": 2.0}), 1.0, 2 * z, 3.0, 2e-3)
    assert not np.all(r1["friction_locked"] == 1)
    assert np.all(r2["friction_locked"] == 1) and np.all(r2["travel"] == 0.0)
    assert np.max(np.abs(r2["F_friction"])) > 20.0


def test_breakaway_on_input_jump():
    p = presets.parameters("isri", "rigid")
    t = np.arange(0.0, 0.2 + 1e-9, 1e-2)
    a = np.where(t < 0.1 - 1e-9, 0.0, 3.0)  # ms * 3 = 45 N > FCS at the jump
    r = ref.simulate(p, t, a)
    k = int(round(0.1 / 1e-2))
    assert np.all(r["friction_locked"][: k + 1] == 1)  # left limit at the jump: still stuck
    assert r["friction_locked"][k + 1] == 0
    assert r["travel"][k + 1] < 0  # floor accelerates up, the seat lags


def test_no_friction_never_sticks():
    p = presets.parameters("isri", "rigid", {"FCD": 0.0})
    r = ref.simulate_sine(p, 0.5, 0.0125, 2.0, 2e-3)
    assert not r["friction_locked"].any()
    assert np.all(r["F_friction"] == 0.0)
    assert np.max(np.abs(r["travel"])) > 1e-4


# --------------------------------------------------------------------------
# (5) energy balance with friction
# --------------------------------------------------------------------------
@pytest.mark.parametrize("driver,stops", [("rigid", False), ("two_dof", True)])
def test_friction_energy_balance(driver, stops):
    over = {"FCD": 20.0}
    if stops:
        over.update(beta=0.015, K1B_ext=20000.0, K1B_comp=15000.0)
    p = undamped(driver, **over)
    t = np.arange(0.0, 2.0 + 1e-9, 1e-3)
    r = ref.simulate(p, t, np.zeros(len(t)), initial_state={"x1": 0.03})
    E = mechanical_energy(p, r)
    path = hermite_path(t, r["travel"], r["travel_velocity"])
    dissipated = E[0] - E
    assert path[-1] > 0.05
    # tolerance: the Hermite path is O(dt^2) wrong where x1'' jumps by 2 FCD / ms
    # at a reversal (about 2e-6 E0 here); the integration itself is ~1e-12
    assert np.max(np.abs(dissipated - p["FCD"] * path)) < 1e-5 * E[0]
    assert r["friction_locked"].any()  # friction ends the suspension's motion
    if stops:
        assert r["stop_impacts"][-1] > 0


# --------------------------------------------------------------------------
# (6) damper geometry
# --------------------------------------------------------------------------
def test_variable_angle_geometry():
    p = presets.parameters("isri", "rigid")
    assert p["damper_mount"] == 2  # variable_angle
    hd = presets.damper_horizontal_distance(p)
    r = ref.simulate_sine(p, 1.5, 0.0375, 2.0, 2e-3)
    assert np.ptp(r["travel"]) > 0.02
    theta = np.arctan((p["MH"] + r["travel"]) / hd)
    assert np.allclose(r["damper_angle"], theta, rtol=0, atol=1e-14)
    assert r["damper_angle"][0] == pytest.approx(p["theta"], abs=1e-15)
    # vertical damper force = FD(Vr) sin(theta(x1)), bleed/blow-off per stage
    s = np.sin(theta)
    vr = r["travel_velocity"] * s
    fd_axial = np.where(np.abs(vr) <= p["Vs"], p["C1A"] * vr,
                        p["C1A"] * p["Vs"] * np.sign(vr) + p["C1B"] * (vr - p["Vs"] * np.sign(vr)))
    assert np.allclose(r["F_damper"], fd_axial * s, rtol=1e-9, atol=1e-9)
    assert np.all(r["damper_stage"] == (np.abs(vr) > p["Vs"]))

    fixed = presets.parameters("isri", "rigid", {"damper_mount": "fixed_angle"})
    rf = ref.simulate_sine(fixed, 1.5, 0.0375, 2.0, 2e-3)
    assert np.all(rf["damper_angle"] == p["theta"])


def test_mounts_agree_at_mid_ride():
    # same state at x1 = 0: identical angle and damper force for both mounts
    t = np.array([0.0, 1e-3])
    out = []
    for mount in ("fixed_angle", "variable_angle"):
        p = presets.parameters("isri", "rigid", {"damper_mount": mount})
        out.append(ref.simulate(p, t, [0.0], initial_state={"v1": 0.05}))
    assert out[0]["damper_angle"][0] == pytest.approx(out[1]["damper_angle"][0], abs=1e-15)
    assert out[0]["F_damper"][0] == pytest.approx(out[1]["F_damper"][0], rel=1e-14)
    assert out[0]["damper_stage"][0] == out[1]["damper_stage"][0] == 1


# --------------------------------------------------------------------------
# consistency of the integration itself
# --------------------------------------------------------------------------
def test_communication_step_independence():
    """The same piecewise-linear input on a coarse and a fine grid gives the same outputs."""
    p = presets.parameters("isri", "two_dof")
    tc, ac, sc = ref.sine_input(1.6, 0.03, 2.0, 0.05)
    rc = ref.simulate(p, tc, ac, sc)
    fine = 50
    tf = np.arange((len(tc) - 1) * fine + 1) * (0.05 / fine)
    k = np.minimum(np.arange(len(tf)) // fine, len(tc) - 2)
    af = ac[k] + sc[k] * (tf - tc[k])
    rf = ref.simulate(p, tf, af, sc[k])
    for key in ("travel", "a_seat", "a_suspension", "F_friction", "a_body2"):
        assert np.allclose(rf[key][::fine], rc[key], rtol=0, atol=1e-7 * np.max(np.abs(rc[key]))), key
    assert rf["stop_impacts"][-1] == rc["stop_impacts"][-1]


def test_mirror_symmetry():
    """With symmetric stops and a fixed angle, -a0 gives exactly mirrored motion."""
    p = presets.parameters("isri", "one_dof", {"FCD": 30.0, "beta": 0.004, "damper_mount": "fixed_angle"})
    t, a, s = ref.sine_input(1.3, 0.03, 2.0, 2e-3)
    r1 = ref.simulate(p, t, a, s)
    r2 = ref.simulate(p, t, -a, -s)
    assert r1["stop_impacts"][-1] > 0 and r1["friction_locked"].any()
    for key in ("travel", "a_seat", "F_friction", "stop_contact"):
        assert np.allclose(r1[key], -r2[key], rtol=0, atol=1e-12 * max(1.0, np.max(np.abs(r1[key])))), key


def test_rejects_bad_input():
    p = presets.parameters("isri", "rigid")
    with pytest.raises(ValueError):
        ref.simulate({**p, "stiction_ratio": 0.5}, [0.0, 1.0], [0.0])
    with pytest.raises(ValueError):
        ref.simulate(p, [0.0, 1.0, 0.5], [0.0, 0.0])
    with pytest.raises(ValueError):
        ref.simulate(p, [0.0, 1.0], [np.nan])


def test_zeno_guard_raises():
    guard = ref._ZenoGuard(count=10, window=1e-6)
    with pytest.raises(ref.ZenoError):
        for i in range(10):
            guard.event(1.0 + i * 1e-9, "rest")
