"""Tests of seatfmu.linearized (MODEL.md section 8).

The oracles are built independently of the module: energies per cycle and
Fourier coefficients by numerical quadrature of the piecewise force laws, and
the linear transfer functions assembled in *absolute* coordinates (the module
works in relative ones).
"""

import math

import numpy as np
import pytest


from seatfmu import linearized as L
from seatfmu import presets

C1A, C1B, VS = 710.0, 592.0, 0.032
N_QUAD = 400_000  # points per cycle for the periodic quadratures


def _phi(n=N_QUAD):
    return np.linspace(0.0, 2 * np.pi, n, endpoint=False)


def _cycle_mean(y):
    """(1/2pi) int_0^2pi y dphi by the periodic rectangle rule."""
    return float(np.mean(y))


def bilinear_damper_force(vr, c1a=C1A, c1b=C1B, vs=VS):
    """MODEL.md section 4, written out directly."""
    vr = np.asarray(vr, dtype=float)
    return np.where(np.abs(vr) <= vs, c1a * vr, c1a * vs * np.sign(vr) + c1b * (vr - vs * np.sign(vr)))


def spring_force(x, k1a, kext, kcomp, beta):
    x = np.asarray(x, dtype=float)
    return np.where(
        x > beta, k1a * beta + kext * (x - beta), np.where(x < -beta, -k1a * beta + kcomp * (x + beta), k1a * x)
    )


# ---------------------------------------------------------------- damper
def test_damper_below_knee_is_bleed():
    V = np.array([0.0, 1e-6, 0.5 * VS, VS])
    np.testing.assert_allclose(L.damper_equivalent(C1A, C1B, VS, V), C1A, rtol=0, atol=1e-12)


def test_damper_high_velocity_tends_to_blowoff():
    C = L.damper_equivalent(C1A, C1B, VS, [1e3 * VS, 1e7 * VS])
    # C - C1B ~ (C1A - C1B) * 4 Vs / (pi V) for V >> Vs
    assert C[0] - C1B == pytest.approx((C1A - C1B) * 4e-3 / np.pi, rel=1e-3)
    assert abs(C[1] - C1B) < 1e-6 * C1B
    # the thesis's printed sign would tend to 2*C1A - C1B = 828
    assert abs(C[1] - (2 * C1A - C1B)) > 200


@pytest.mark.parametrize("ratio", [1.05, 1.5, 3.0, 10.0])
def test_damper_energy_per_cycle(ratio):
    V = ratio * VS
    omega = 2 * np.pi * 1.7
    phi = _phi()
    vr = V * np.cos(phi)
    # E = int F dx = int F(vr) vr dt over one period = (2pi/omega) * mean(F vr)
    E = 2 * np.pi / omega * _cycle_mean(bilinear_damper_force(vr) * vr)
    C_num = E / (np.pi * V**2 / omega)
    assert L.damper_equivalent(C1A, C1B, VS, V) == pytest.approx(C_num, rel=1e-7)


@pytest.mark.parametrize("X", [0.002, 0.01, 0.03])
def test_vertical_damping_is_csh_sin2theta_energy(X):
    p = presets.parameters("sifra", "rigid", {"FCD": 0.0})
    th = p["theta"]
    omega = 2 * np.pi * 1.4
    phi = _phi()
    x1dot = omega * X * np.cos(phi)
    Fv = bilinear_damper_force(np.sin(th) * x1dot) * np.sin(th)  # vertical component
    E = 2 * np.pi / omega * _cycle_mean(Fv * x1dot)
    C_num = E / (np.pi * omega * X**2)
    co = L.equivalent_coefficients(p, X, omega)
    assert float(co["C_damper"]) == pytest.approx(C_num, rel=1e-7)
    assert float(co["C_friction"]) == 0.0


# ---------------------------------------------------------------- spring and stops
STOPS = [(4900.0, 10000.0, 10000.0), (5300.0, 69000.0, 69000.0), (4900.0, 66000.0, 28000.0), (4900.0, 1000.0, 30000.0)]


@pytest.mark.parametrize("k1a,kext,kcomp", STOPS)
@pytest.mark.parametrize("xb", [0.4, 1.0, 1.05, 1.7, 4.0])
def test_harmonic_stiffness_is_first_fourier_coefficient(k1a, kext, kcomp, xb):
    beta = 0.0375
    X = xb * beta
    phi = _phi()
    Fk = spring_force(X * np.sin(phi), k1a, kext, kcomp, beta)
    K_num = 2 * _cycle_mean(Fk * np.sin(phi)) / X  # (1/(pi X)) int Fk sin
    K = L.spring_equivalent(k1a, kext, kcomp, beta, X, method="harmonic")
    assert float(K) == pytest.approx(K_num, rel=1e-7)
    # the cosine coefficient vanishes (conservative): nothing hides in damping
    assert abs(2 * _cycle_mean(Fk * np.cos(phi)) / X) < 1e-6 * k1a
    # mean force (ignored by the linear model, reported)
    F0 = L.spring_mean_force(k1a, kext, kcomp, beta, X)
    assert float(F0) == pytest.approx(_cycle_mean(Fk), rel=1e-6, abs=1e-6)
    if kext == kcomp:
        assert float(F0) == 0.0


@pytest.mark.parametrize("k1a,kext,kcomp", STOPS)
@pytest.mark.parametrize("xb", [0.4, 1.0, 1.3, 2.0, 6.0])
def test_energy_stiffness_peak_energy_and_model_formula(k1a, kext, kcomp, xb):
    from scipy.integrate import quad

    beta = 0.0375
    X = xb * beta
    f = lambda x: float(spring_force(x, k1a, kext, kcomp, beta))  # noqa: E731
    U_plus = quad(f, 0, X, points=[beta] if X > beta else None)[0]
    U_minus = quad(f, 0, -X, points=[-beta] if X > beta else None)[0]
    K = float(L.spring_equivalent(k1a, kext, kcomp, beta, X, method="energy"))
    assert K == pytest.approx((U_plus + U_minus) / X**2, rel=1e-10)
    if kext == kcomp and X > beta:  # MODEL.md section 8, literally
        k1b = kext
        K_model = (k1a - k1b) * beta**2 / X**2 + 2 * (k1a - k1b) * (X - beta) * beta / X**2 + k1b
        assert K == pytest.approx(K_model, rel=1e-12)
    if X <= beta:
        assert K == k1a
        assert float(L.spring_equivalent(k1a, kext, kcomp, beta, X, method="harmonic")) == k1a


# ---------------------------------------------------------------- friction
@pytest.mark.parametrize("X,fhz", [(0.001, 0.7), (0.02, 3.0)])
def test_friction_energy_per_cycle(X, fhz):
    FCD = 20.0
    omega = 2 * np.pi * fhz
    phi = _phi()
    xdot = omega * X * np.cos(phi)
    E = 2 * np.pi / omega * _cycle_mean(FCD * np.sign(xdot) * xdot)
    assert E == pytest.approx(4 * FCD * X, rel=1e-6)
    C = float(L.friction_equivalent(FCD, X, omega))
    assert np.pi * C * omega * X**2 == pytest.approx(E, rel=1e-6)
    co = L.equivalent_coefficients(presets.parameters(), 0.0, omega)
    assert np.isinf(co["C_friction"]) and bool(co["locked"])


# ---------------------------------------------------------------- linear limit, absolute coordinates
def absolute_transfer(p, f):
    """z1/z0 and z2/z0 of the linear model assembled in absolute coordinates:
    (-w^2 M + j w D + K) Z = (j w Df + Kf) z0, Z = [z1, z2, (z3), (z4)]."""
    ks, cs = p["K1A"], p["C1A"] * math.sin(p["theta"]) ** 2
    kc, cc = p["Kc"], p["Cc"]
    drv = {1: "rigid", 2: "one_dof", 3: "two_dof"}[p["driver"]]
    out1, out2 = [], []
    for w in 2 * np.pi * np.atleast_1d(f):
        if drv == "rigid":
            masses = [p["ms"], p["m0"]]
            links = [(0, 1, kc, cc)]  # (i, j, k, c) between absolute dofs
        elif drv == "one_dof":
            masses = [p["ms"], p["m0"], p["m1"]]
            links = [(0, 1, kc, cc), (1, 2, p["K1"], p["C1"])]
        else:
            masses = [p["ms"], p["m0"], p["m1"], p["m2"]]
            links = [(0, 1, kc, cc), (1, 2, p["K1"], p["C1"]), (1, 3, p["K2"], p["C2"])]
        n = len(masses)
        Kd = np.zeros((n, n), complex)
        for i, j, k, c in links:
            z = k + 1j * w * c
            Kd[i, i] += z
            Kd[j, j] += z
            Kd[i, j] -= z
            Kd[j, i] -= z
        Kd[0, 0] += ks + 1j * w * cs  # suspension to the floor
        A = -(w**2) * np.diag(masses) + Kd
        rhs = np.zeros(n, complex)
        rhs[0] = ks + 1j * w * cs  # (j w Df + Kf) z0 with z0 = 1
        Z = np.linalg.solve(A, rhs)
        out1.append(Z[0])
        out2.append(Z[1])
    return np.array(out1), np.array(out2)


@pytest.mark.parametrize("seat", ["isri", "sifra"])
@pytest.mark.parametrize("driver", ["rigid", "one_dof", "two_dof"])
def test_linear_limit_matches_absolute_coordinates(seat, driver):
    # the linearisation uses the mid-ride angle whatever the mount; fixed_angle
    # because the FMU (so every method) refuses stops beyond MH with variable_angle
    p = presets.parameters(seat, driver, {"FCD": 0.0, "beta": 1e3, "C1B": 710.0, "C1A": 710.0,
                                          "damper_mount": "fixed_angle"})
    f = np.arange(0.5, 8.0001, 0.1)
    r = L.harmonic_response(p, f, 0.025)
    T1, T2 = absolute_transfer(p, f)
    np.testing.assert_allclose(r.T_suspension, T1, rtol=1e-10)
    np.testing.assert_allclose(r.T_seat, T2, rtol=1e-10)
    np.testing.assert_allclose(r.T_seat_abs, np.abs(T2), rtol=1e-10)
    assert r.converged.all() and not r.locked.any()
    # in the linear limit the amplitude does not matter
    r2 = L.harmonic_response(p, f, 0.0125)
    np.testing.assert_allclose(r2.T_seat, r.T_seat, rtol=1e-10)


# ---------------------------------------------------------------- the fixed point really is one
@pytest.mark.parametrize("seat,driver,pp", [("isri", "rigid", 0.025), ("sifra", "two_dof", 0.0375), ("isri", "one_dof", 0.0125)])
def test_solution_is_a_fixed_point(seat, driver, pp):
    """X reproduces itself through equivalent_coefficients + an independent solve."""
    p = presets.parameters(seat, driver)
    f = np.arange(0.5, 8.0001, 0.1)
    r = L.harmonic_response(p, f, pp)
    assert r.converged.all()
    sl = ~r.locked
    co = L.equivalent_coefficients(p, r.X[sl], 2 * np.pi * f[sl])
    q = presets.parameters(seat, driver)
    for i, (fi, K, C) in enumerate(zip(f[sl], co["K_eq"], co["C_eq"])):
        # absolute-coordinate solve with the suspension replaced by (K, C)
        q["K1A"], q["C1A"], q["theta"] = K, C, math.pi / 2
        T1, _ = absolute_transfer(q, fi)
        X_new = abs(T1[0] - 1.0) * pp / 2
        assert X_new == pytest.approx(r.X[sl][i], rel=1e-8)


# ---------------------------------------------------------------- driver models
@pytest.mark.parametrize("seat", ["isri", "sifra"])
def test_rigid_and_body_models_agree_below_1hz(seat):
    # same total seated mass (49.72 kg, MODEL.md section 3) so that only the
    # body's dynamics differ; its modes are at 4-5 Hz
    f = np.arange(0.5, 1.0001, 0.05)
    rig = L.harmonic_response(presets.parameters(seat, "rigid", {"m0": 49.72}), f, 0.025)
    for drv in ("one_dof", "two_dof"):
        body = L.harmonic_response(presets.parameters(seat, drv), f, 0.025)
        np.testing.assert_allclose(body.T_seat_abs, rig.T_seat_abs, rtol=0.02)
        np.testing.assert_allclose(body.T_suspension_abs, rig.T_suspension_abs, rtol=0.02)
        assert body.T_body.shape == (f.size, 1 if drv == "one_dof" else 2)


# ---------------------------------------------------------------- amplitude dependence
def test_larger_amplitude_higher_peak_lower_frequency_isri():
    f = np.arange(0.5, 4.0001, 0.01)
    p = presets.parameters("isri", "rigid")
    s = [L.harmonic_summary(L.harmonic_response(p, f, pp)) for pp in (0.0125, 0.025, 0.0375)]
    for a, b in zip(s, s[1:]):
        assert b["peak_seat"] > a["peak_seat"]
        assert b["peak_seat_frequency_hz"] < a["peak_seat_frequency_hz"]
        assert b["peak_suspension"] > a["peak_suspension"]
        assert b["breakaway_frequency_hz"] < a["breakaway_frequency_hz"]


# ---------------------------------------------------------------- lock-up
def test_lockup_suspension_moves_with_floor():
    p = presets.parameters("isri", "rigid")
    f = np.arange(0.5, 3.0001, 0.05)
    r = L.harmonic_response(p, f, 0.0125)
    assert r.locked[0] and not r.locked[-1]
    lk = r.locked
    assert np.all(r.T_suspension[lk] == 1.0)  # exactly
    assert np.all(r.X[lk] == 0.0) and np.all(r.converged)
    # seat = cushion on a rigid frame
    w = 2 * np.pi * f[lk]
    kc = p["Kc"] + 1j * w * p["Cc"]
    np.testing.assert_allclose(r.T_seat[lk], kc / (kc - w**2 * p["m0"]), rtol=1e-12)
    # locked exactly where the holding force ms a + m0 a T_cushion <= 4 FCD/pi
    w = 2 * np.pi * f
    kc = p["Kc"] + 1j * w * p["Cc"]
    Fh = np.abs(p["ms"] + p["m0"] * kc / (kc - w**2 * p["m0"])) * w**2 * 0.0125 / 2
    np.testing.assert_array_equal(r.locked, Fh <= 4 * p["FCD"] / np.pi)
    # locked frequencies form one low band; break-away is the crossing
    n_lk = int(lk.sum())
    assert lk[:n_lk].all() and not lk[n_lk:].any()
    s = L.harmonic_summary(r)
    assert f[n_lk - 1] < s["breakaway_frequency_hz"] < f[n_lk]
    Fb = L.holding_force(p, [s["breakaway_frequency_hz"]], 0.0125)[0]
    assert Fb == pytest.approx(4 * p["FCD"] / np.pi, rel=1e-8)
    # just above break-away the travel grows continuously from 0
    assert 0 < r.X[n_lk] < 0.2 * r.X.max()
    # the FMU's stick-slip would fully stick only below FCD (not 4 FCD/pi)
    assert np.all(r.full_stick <= r.locked)


def test_no_friction_never_locks():
    p = presets.parameters("isri", "rigid", {"FCD": 0.0})
    r = L.harmonic_response(p, np.arange(0.5, 8.0001, 0.5), 0.0125)
    assert not r.locked.any() and r.converged.all()
    assert L.harmonic_summary(r)["breakaway_frequency_hz"] is None


def test_nonconvergence_is_reported():
    p = presets.parameters("isri", "rigid")
    f = np.arange(0.5, 3.0001, 0.1)
    r = L.harmonic_response(p, f, 0.025, tol=1e-14, max_iter=1)
    # locked frequencies are exact; sliding ones cannot converge in one step
    np.testing.assert_array_equal(r.converged, r.locked)
    assert not L.harmonic_summary(r)["all_converged"]
    assert (r.iterations[~r.locked] == 1).all()


def test_unbounded_response_is_reported(monkeypatch):
    # undamped, frictionless, no stops near the natural frequency: the response
    # exceeds the scanned range (shrunk here to 1 Z0), so there is no bracket
    # the linearisation uses the mid-ride angle whatever the mount; fixed_angle
    # because the FMU (so every method) refuses stops beyond MH with variable_angle
    p = presets.parameters("isri", "rigid", {"FCD": 0.0, "C1A": 0.0, "C1B": 0.0, "Cc": 0.0, "beta": 1e3,
                                             "damper_mount": "fixed_angle"})
    from scipy.linalg import eigh

    K = np.array([[p["K1A"] + p["Kc"], -p["Kc"]], [-p["Kc"], p["Kc"]]])
    w_n = np.sqrt(eigh(K, np.diag([p["ms"], p["m0"]]), eigvals_only=True))[0]
    monkeypatch.setattr(L, "_SCAN_DECADES", (-9.0, 0.0))
    r = L.harmonic_response(p, np.array([0.3, 1.0, 0.5]) * w_n / (2 * np.pi), 0.025)
    assert list(r.converged) == [True, False, True]
    assert np.isnan(r.X[1]) and np.isnan(r.T_seat[1])


def test_spring_method_option_and_stops_reached():
    # soft spring, tight stops: travel exceeds beta near resonance
    p = presets.parameters("isri", "rigid", {"beta": 0.005, "K1B_comp": 30000.0})
    f = np.arange(0.8, 3.0001, 0.1)
    re = L.harmonic_response(p, f, 0.0375, spring_method="energy")
    rh = L.harmonic_response(p, f, 0.0375, spring_method="harmonic")
    assert re.converged.all() and rh.converged.all()
    assert (re.X > p["beta"]).any()
    assert (re.K_eq > p["K1A"]).any()
    with pytest.raises(ValueError):
        L.harmonic_response(p, f, 0.0375, spring_method="bogus")


# ---------------------------------------------------------------- random
@pytest.mark.parametrize("method", ["bands", "statistical"])
def test_random_linear_limit_and_rms(method):
    p = presets.parameters("sifra", "one_dof", {"FCD": 0.0, "beta": 1e3, "C1B": 710.0})
    f = np.arange(0.5, 8.0001, 0.05)
    S = 5.5 * np.exp(-((f - 2.65) ** 2) / (2 * 0.30**2))
    r = L.random_response(p, f, S, weighting=lambda x: np.ones_like(x), method=method)
    assert r.method == method and r.converged
    T1, T2 = absolute_transfer(p, f)
    np.testing.assert_allclose(r.psd_seat, np.abs(T2) ** 2 * S, rtol=1e-9)
    np.testing.assert_allclose(r.psd_suspension, np.abs(T1) ** 2 * S, rtol=1e-9)
    w = 2 * np.pi * f
    np.testing.assert_allclose(r.psd_travel, np.abs(T1 - 1) ** 2 / w**4 * S, rtol=1e-9)
    df = 0.05
    assert r.rms_floor == pytest.approx(np.sqrt(np.sum(S) * df), rel=1e-9)
    assert r.rms_seat == pytest.approx(np.sqrt(np.sum(r.psd_seat) * df), rel=1e-9)
    assert r.rms_travel_rate == pytest.approx(np.sqrt(np.sum(w**2 * r.psd_travel) * df), rel=1e-9)
    assert r.seat_value == pytest.approx(r.rms_seat / r.rms_floor, rel=1e-12)
    if method == "statistical":
        # one linear system: the small-motion coefficients, reached in one step
        assert r.iterations == 1 and r.residual == 0.0 and r.amplitude is None
        assert r.K_eq == p["K1A"]
        assert r.C_damper == pytest.approx(p["C1A"] * math.sin(p["theta"]) ** 2, rel=1e-14)
        assert r.C_friction == 0.0 and not r.locked
        return
    np.testing.assert_allclose(r.amplitude, np.sqrt(2 * S * df), rtol=1e-12)
    np.testing.assert_allclose(r.Z0, np.where(S > 0, r.amplitude, 1e-12) / w**2, rtol=1e-12)
    assert r.seat_value == pytest.approx(r.rms_seat / r.rms_floor, rel=1e-12)


def test_random_band_amplitude_fixes_coefficients():
    p = presets.parameters("isri", "rigid")
    f = np.arange(0.5, 8.0001, 0.1)
    S = lambda x: 5.5 * np.exp(-((x - 2.65) ** 2) / (2 * 0.30**2))  # noqa: E731
    r = L.random_response(p, f, S, weighting=None, method="bands")
    assert r.seat_value is None and r.rms_seat_w is None
    h = L.harmonic_response(p, f, 2 * r.Z0)
    np.testing.assert_allclose(r.H_seat, h.T_seat, rtol=1e-12)
    assert r.harmonic.converged.all()
    # far from the spectral peak the bands are tiny: friction locks the suspension
    assert r.harmonic.locked[0] and r.harmonic.locked[-1]
    np.testing.assert_allclose(r.H_suspension[r.harmonic.locked], 1.0)


def test_random_weighted_with_iso2631_if_available():
    iso = pytest.importorskip("seatfmu.lab.iso2631")
    if not hasattr(iso, "weighting_response"):
        pytest.skip("iso2631.weighting_response not there yet")
    p = presets.parameters("isri", "rigid")
    f = np.arange(0.5, 8.0001, 0.05)
    S = 5.5 * np.exp(-((f - 2.65) ** 2) / (2 * 0.30**2))
    r = L.random_response(p, f, S)
    W2 = np.abs(iso.weighting_response(f, weighting="Wk")) ** 2
    assert r.rms_floor_w == pytest.approx(np.sqrt(np.sum(W2 * S) * 0.05), rel=1e-9)
    assert 0 < r.seat_value < 2


# ---------------------------------------------------------------- statistical (Gaussian) linearisation
def _gauss_mean(fun, sigma, breaks=()):
    """E[fun(y)] for y ~ N(0, sigma^2), by quadrature on y >= 0 of the folded
    integrand fun(y) + fun(-y), split at the kinks."""
    from scipy.integrate import quad

    pdf = lambda y: np.exp(-0.5 * (y / sigma) ** 2) / (sigma * math.sqrt(2 * math.pi))  # noqa: E731
    pts = sorted({0.0, 12 * sigma, *[abs(b) for b in breaks if 0 < abs(b) < 12 * sigma]})
    g = lambda y: (fun(y) + fun(-y)) * pdf(y)  # noqa: E731
    return sum(quad(g, lo, hi, epsabs=0, epsrel=1e-12, limit=200)[0] for lo, hi in zip(pts[:-1], pts[1:]))


def _mse_coefficient(F, sigma, breaks=()):
    """argmin_c E[(F(y) - c y)^2] = E[F(y) y] / sigma^2 (Gaussian y, no derivative used)."""
    return _gauss_mean(lambda y: float(F(y)) * y, sigma, breaks) / sigma**2


@pytest.mark.parametrize("ratio", [0.2, 1.0, 2.5, 10.0, 100.0])
def test_gaussian_damper_is_mse_optimal(ratio):
    sig = ratio * VS
    c = _mse_coefficient(bilinear_damper_force, sig, (-VS, VS))
    assert float(L.gaussian_damper_equivalent(C1A, C1B, VS, sig)) == pytest.approx(c, rel=1e-9)
    # = the expected slope (Atalik-Utku), integrated from the force law
    slope = _gauss_mean(lambda v: C1A if abs(v) <= VS else C1B, sig, (-VS, VS))
    assert c == pytest.approx(slope, rel=1e-9)


@pytest.mark.parametrize("sigma_v", [0.01, 0.06, 0.3])
def test_gaussian_vertical_damper_and_friction_mse_optimal(sigma_v):
    p = presets.parameters("sifra", "rigid")
    th = p["theta"]
    s = math.sin(th)
    Fv = lambda v: bilinear_damper_force(s * v) * s  # noqa: E731
    c_d = _mse_coefficient(Fv, sigma_v, (-VS / s, VS / s))
    c_f = _mse_coefficient(lambda v: p["FCD"] * np.sign(v), sigma_v, (0.0,))
    co = L.gaussian_coefficients(p, 0.01, sigma_v)
    assert float(co["C_damper"]) == pytest.approx(c_d, rel=1e-9)
    assert float(co["C_friction"]) == pytest.approx(c_f, rel=1e-9)
    assert float(co["sigma_vr"]) == pytest.approx(sigma_v * s, rel=1e-15)
    assert float(co["C_eq"]) == pytest.approx(c_d + c_f, rel=1e-9)


@pytest.mark.parametrize("k1a,kext,kcomp", STOPS)
@pytest.mark.parametrize("sb", [0.2, 0.5, 1.0, 3.0])
def test_gaussian_spring_is_mse_optimal_and_mean_force(k1a, kext, kcomp, sb):
    beta = 0.0375
    sig = sb * beta
    F = lambda x: spring_force(x, k1a, kext, kcomp, beta)  # noqa: E731
    k = _mse_coefficient(F, sig, (-beta, beta))
    assert float(L.gaussian_spring_equivalent(k1a, kext, kcomp, beta, sig)) == pytest.approx(k, rel=1e-9)
    slope = _gauss_mean(lambda x: k1a if abs(x) <= beta else (kext if x > beta else kcomp), sig, (-beta, beta))
    assert k == pytest.approx(slope, rel=1e-9)
    F0 = _gauss_mean(lambda x: float(F(x)), sig, (-beta, beta))
    assert float(L.gaussian_spring_mean_force(k1a, kext, kcomp, beta, sig)) == pytest.approx(F0, rel=1e-8, abs=1e-9)


def test_gaussian_coefficients_monte_carlo_least_squares():
    """The coefficients are the least-squares fits of F(y) on Gaussian samples."""
    rng = np.random.default_rng(1)
    n = 400_000
    beta = 0.0375
    x = rng.normal(0.0, 0.03, n)
    v = rng.normal(0.0, 0.05, n)
    fits = {
        "damper": (bilinear_damper_force(v), v, L.gaussian_damper_equivalent(C1A, C1B, VS, 0.05)),
        "friction": (20.0 * np.sign(v), v, L.gaussian_friction_equivalent(20.0, 0.05)),
        "spring": (spring_force(x, 4900.0, 66000.0, 28000.0, beta), x,
                   L.gaussian_spring_equivalent(4900.0, 66000.0, 28000.0, beta, 0.03)),
    }
    for name, (F, y, c) in fits.items():
        A = np.stack([y, np.ones_like(y)], axis=1)  # slope and mean (the spring's is not 0)
        c_fit = np.linalg.lstsq(A, F, rcond=None)[0][0]
        assert c_fit == pytest.approx(float(c), rel=0.01), name


def test_gaussian_coefficient_limits():
    assert float(L.gaussian_damper_equivalent(C1A, C1B, VS, 0.0)) == C1A
    assert float(L.gaussian_damper_equivalent(C1A, C1B, VS, 1e9)) == pytest.approx(C1B, rel=1e-9)
    assert float(L.gaussian_spring_equivalent(4900.0, 66000.0, 28000.0, 0.05, 0.0)) == 4900.0
    assert float(L.gaussian_spring_equivalent(4900.0, 66000.0, 28000.0, 0.05, 1e9)) == pytest.approx(47000.0, rel=1e-6)
    assert np.isinf(L.gaussian_friction_equivalent(20.0, 0.0))
    assert float(L.gaussian_friction_equivalent(0.0, 0.0)) == 0.0
    co = L.gaussian_coefficients(presets.parameters(), 0.0, 0.0)
    assert bool(co["locked"]) and np.isinf(co["C_eq"])


def _class2(x):
    return 5.5 * np.exp(-((np.asarray(x) - 2.65) ** 2) / (2 * 0.30**2))


def _absolute_sigmas(p, f, P, K, C):
    """sigma_x, sigma_v and the seat rms of the linear model with the suspension
    replaced by (K, C), assembled independently in absolute coordinates."""
    q = dict(p, K1A=K, C1A=C, theta=math.pi / 2)
    T1, T2 = absolute_transfer(q, f)
    w = 2 * np.pi * f
    Hx2 = np.abs(T1 - 1) ** 2 / w**4
    return math.sqrt(np.sum(Hx2 * P)), math.sqrt(np.sum(w**2 * Hx2 * P)), math.sqrt(np.sum(np.abs(T2) ** 2 * P))


@pytest.mark.parametrize("seat", ["isri", "sifra"])
@pytest.mark.parametrize("driver", ["rigid", "one_dof", "two_dof"])
def test_statistical_converges_to_a_fixed_point(seat, driver):
    p = presets.parameters(seat, driver)
    f = np.arange(0.1, 20.0001, 0.1)
    S = _class2(f)
    r = L.random_response(p, f, S)  # the default method
    assert r.method == "statistical"
    assert r.converged and not r.locked and 1 < r.iterations < 100 and r.residual <= 1e-10
    assert r.lock_ratio > 1
    P = S * 0.1
    sx, sv, rms_seat = _absolute_sigmas(p, f, P, r.K_eq, r.C_damper + r.C_friction)
    assert r.sigma_x == pytest.approx(sx, rel=1e-9) and r.rms_travel == r.sigma_x
    assert r.sigma_v == pytest.approx(sv, rel=1e-9)
    assert r.rms_seat == pytest.approx(rms_seat, rel=1e-9)
    # the coefficients are the Gaussian ones of these standard deviations
    co = L.gaussian_coefficients(p, sx, sv)
    assert r.K_eq == pytest.approx(float(co["K_eq"]), rel=1e-9)
    assert r.C_damper == pytest.approx(float(co["C_damper"]), rel=1e-9)
    assert r.C_friction == pytest.approx(float(co["C_friction"]), rel=1e-9)
    assert r.sigma_vr == pytest.approx(sv * math.sin(p["theta"]), rel=1e-9)
    assert 0 < r.seat_value < 1.2


@pytest.mark.parametrize("psd_kind", ["array", "callable"])
def test_statistical_is_band_width_independent(psd_kind):
    p = presets.parameters("isri", "rigid")
    out, bands = [], []
    for df in (0.2, 0.1, 0.05):
        f = np.arange(df, 20.0 + 1e-9, df)
        S = _class2(f) if psd_kind == "array" else _class2
        r = L.random_response(p, f, S, method="statistical")
        assert r.converged
        out.append(np.array([r.seat_value, r.rms_seat, r.rms_seat_w, r.rms_travel, r.sigma_v]))
        bands.append(L.random_response(p, f, S, method="bands").seat_value)
    for o in out[1:]:
        np.testing.assert_allclose(o, out[0], rtol=0.01)
    # the thesis's band method is not (the problem the statistical method solves)
    assert abs(bands[2] / bands[0] - 1) > 0.1


def test_statistical_lockup_and_its_boundary():
    p = presets.parameters("isri", "rigid")
    f = np.arange(0.1, 20.0001, 0.1)
    w = 2 * np.pi * f
    kc = p["Kc"] + 1j * w * p["Cc"]
    Fh = np.abs(p["ms"] + p["m0"] * kc / (kc - w**2 * p["m0"]))  # holding force per unit a0
    S1 = _class2(f)
    sigma_F1 = math.sqrt(np.sum(Fh**2 * S1 * 0.1))
    a = math.sqrt(2 / math.pi) * p["FCD"]
    r1 = L.random_response(p, f, S1)
    assert r1.lock_ratio == pytest.approx(sigma_F1 / a, rel=1e-12)
    # below the boundary: locked exactly, in no iterations
    lo = L.random_response(p, f, S1 * (0.99 / r1.lock_ratio) ** 2)
    assert lo.locked and lo.converged and lo.iterations == 0
    assert lo.sigma_x == 0.0 and lo.sigma_v == 0.0 and np.all(lo.H_suspension == 1.0)
    np.testing.assert_allclose(lo.H_seat, kc / (kc - w**2 * p["m0"]), rtol=1e-12)
    assert np.isinf(lo.C_friction)
    # above it: sliding, sigma_v -> 0 continuously as the boundary is approached
    sv = []
    for lr in (1.5, 1.05, 1.001, 1.00001):
        r = L.random_response(p, f, S1 * (lr / r1.lock_ratio) ** 2)
        assert r.converged and not r.locked and r.sigma_v > 0
        assert r.lock_ratio == pytest.approx(lr, rel=1e-12)
        sv.append(r.sigma_v)
    assert all(b < 0.2 * a_ for a_, b in zip(sv, sv[1:]))
    # at the boundary the suspension (almost) moves with the floor
    assert r.C_friction * r.sigma_v == pytest.approx(a, rel=1e-12)
    assert np.max(np.abs(r.H_suspension - 1)) < 1e-3
    np.testing.assert_allclose(r.H_seat, lo.H_seat, rtol=1e-2)


def test_statistical_nonconvergence_and_unbounded_are_reported():
    p = presets.parameters("sifra", "rigid")
    f = np.arange(0.1, 20.0001, 0.1)
    with pytest.warns(RuntimeWarning, match="did not converge"):
        r = L.random_response(p, f, _class2(f), tol=1e-14, max_iter=1)
    assert not r.converged and r.iterations == 1 and r.residual > 1e-14
    assert np.isfinite(r.sigma_x) and np.isfinite(r.seat_value)


@pytest.mark.parametrize("FCD", [0.0, 0.5])
def test_statistical_unbounded_is_reported(monkeypatch, FCD):
    # undamped, linear, the dynamic stiffness A0 + K exactly 0 at one frequency
    # (forced: no grid hits a resonance exactly); friction cannot bound it either
    # when that band's holding force exceeds it
    # the linearisation uses the mid-ride angle whatever the mount; fixed_angle
    # because the FMU (so every method) refuses stops beyond MH with variable_angle
    q = presets.parameters("isri", "rigid", {"FCD": FCD, "C1A": 0.0, "C1B": 0.0, "Cc": 0.0, "beta": 1e3,
                                             "damper_mount": "fixed_angle"})
    reduced = L._reduced

    def patched(params, omega):
        Fh, A0, QL, G, sy = reduced(params, omega)
        A0 = A0.copy()
        A0[21] = -params["K1A"]  # 2.6 Hz, near the spectral peak
        return Fh, A0, QL, G, sy

    monkeypatch.setattr(L, "_reduced", patched)
    f = np.arange(0.5, 4.0001, 0.1)
    with pytest.warns(RuntimeWarning, match="unbounded"):
        r = L.random_response(q, f, _class2(f))
    assert not r.converged and np.isnan(r.sigma_x) and np.isnan(r.seat_value)


def test_statistical_stops_reached_and_options():
    from seatfmu import excitation

    p = presets.parameters("isri", "two_dof", {"beta": 0.01, "K1B_ext": 66000.0, "K1B_comp": 28000.0})
    f = np.arange(0.1, 20.0001, 0.1)
    S = excitation.standard_spectrum_psd(f, "EM1")
    r = L.random_response(p, f, S, relaxation=1.0)
    assert r.converged and r.sigma_x > 0.5 * p["beta"]
    assert p["K1A"] < r.K_eq < 28000.0
    assert r.spring_mean_force == pytest.approx(  # coefficients at the last iterate: tol
        float(L.gaussian_spring_mean_force(p["K1A"], 66000.0, 28000.0, p["beta"], r.sigma_x)), rel=1e-8)
    assert r.spring_mean_force > 0
    r2 = L.random_response(p, f, S, relaxation=0.3)
    assert r2.converged and r2.sigma_x == pytest.approx(r.sigma_x, rel=1e-8)
    for bad in ({"method": "bogus"}, {"relaxation": 0.0}, {"spring_method": "bogus"}):
        with pytest.raises(ValueError):
            L.random_response(p, f, S, **bad)
