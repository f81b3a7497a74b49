"""The body tree (driver = 4) and its contact element in the reference model
(seatfmu.reference) and the equivalent linearisation (seatfmu.linearized).

The oracle here is a linear frequency response assembled in this file, in
absolute coordinates, straight from the equations of motion: every mass a
node, every spring and damper a link between two nodes (the floor, or the
massless driver-seat interface point, a node without mass). With friction
off, stops out of reach, C1A = C1B and a fixed angle both methods are linear
and must reproduce it. Further: codes 2 and 3 are the body trees with the same
masses, the low-frequency limit, static rest, energy conservation without
damping, and the same refusals as the FMU.
"""

import math

import numpy as np
import pytest
from scipy.linalg import eig

from seatfmu import linearized as L
from seatfmu import presets
from seatfmu import reference as ref
from seatfmu.fmu import check_parameters as check
from seatfmu.fmu.parameters import ParameterError
from seated_bodies import BODIES, body_parameters

LINEAR = {"FCD": 0.0, "beta": 10.0, "C1A": 710.0, "C1B": 710.0, "damper_mount": "fixed_angle"}


def linear_parameters(name, **over):
    return body_parameters(name, **{**LINEAR, **over})


# --------------------------------------------------------------------------
# independent linear model in absolute coordinates
# --------------------------------------------------------------------------
def nodes_and_links(p):
    """Masses of the nodes [ms, m0, tree masses 1..n, (interface point)] and
    the links (i, j, k, c) between nodes i and j (i = -1: the floor)."""
    n = p["body_count"]
    masses = [p["ms"], p["m0"]] + [p[f"body_mass_{i}"] for i in range(1, n + 1)]
    links = [(-1, 0, p["K1A"], p["C1A"] * math.sin(p["theta"]) ** 2)]  # the suspension
    if p["contact_k"] > 0:
        point = len(masses)
        masses.append(0.0)  # the massless driver-seat interface point
        links += [(0, point, p["Kc"], p["Cc"]), (point, 1, p["contact_k"], p["contact_c"])]
    else:
        links.append((0, 1, p["Kc"], p["Cc"]))
    for i in range(1, n + 1):
        parent = p[f"body_parent_{i}"]
        links.append((1 if parent == 0 else 1 + parent, 1 + i, p[f"body_k_{i}"], p[f"body_c_{i}"]))
    return np.array(masses), links


def matrices(p):
    masses, links = nodes_and_links(p)
    n = len(masses)
    K, D = np.zeros((n, n)), np.zeros((n, n))
    kf, cf = np.zeros(n), np.zeros(n)
    for i, j, k, c in links:
        for A, v, f in ((K, k, kf), (D, c, cf)):
            A[j, j] += v
            if i >= 0:
                A[i, i] += v
                A[i, j] -= v
                A[j, i] -= v
            else:
                f[j] += v  # floor coupling
    return np.diag(masses), D, K, cf, kf


def frequency_response(p, f):
    """Z / Z0 (= z'' / z0'') of every node at each frequency f (Hz): (n_f, n_nodes)."""
    M, D, K, cf, kf = matrices(p)
    return np.array([np.linalg.solve(-(w**2) * M + 1j * w * D + K, kf + 1j * w * cf)
                     for w in 2 * np.pi * np.atleast_1d(f)])


def seat_node(p):
    return len(nodes_and_links(p)[0]) - 1 if p["contact_k"] > 0 else 1


def slowest_decay_rate(p):
    """Smallest -Re(eigenvalue) (1/s) of the free linear system, from the
    generalised eigenproblem (the massless point gives infinite eigenvalues)."""
    M, D, K, _, _ = matrices(p)
    n = len(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -D]])
    B = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]])
    lam = eig(A, B, right=False)
    lam = lam[np.isfinite(lam)]
    return float(np.min(-lam.real))


def sine_amplitude(t, y, f):
    """Least-squares amplitude of the frequency-f component of y(t) (with offset)."""
    w = 2 * math.pi * f
    A = np.column_stack([np.ones_like(t), np.cos(w * t), np.sin(w * t)])
    c = np.linalg.lstsq(A, y, rcond=None)[0]
    return math.hypot(c[1], c[2])


def hold_gain(f, dt):
    """|fundamental| of the oracle's first-order-hold input over the sine's
    (see tests/analysis/test_reference.py::hold_gain)."""
    x = 2 * math.pi * f * dt
    i1 = (1 - np.exp(-1j * x)) / (1j * x)
    i2 = (1j / x) * ((1j * x + 1) * np.exp(-1j * x) - 1)
    return abs(i1 + i2)


def test_independent_model_low_frequency_limit():
    """The oracle itself: everything moves with the floor as f -> 0."""
    for name in BODIES:
        H = frequency_response(linear_parameters(name), 1e-5)
        assert np.allclose(H, 1.0, rtol=0, atol=1e-6), name


# --------------------------------------------------------------------------
# the linearisation against the independent linear model
# --------------------------------------------------------------------------
F_GRID = np.arange(0.5, 20.0001, 0.25)


@pytest.mark.parametrize("name", BODIES)
def test_linearisation_matches_frequency_response(name):
    p = linear_parameters(name)
    H = frequency_response(p, F_GRID)
    r = L.harmonic_response(p, F_GRID, 0.025)
    assert r.converged.all() and not r.locked.any()
    np.testing.assert_allclose(r.T_suspension, H[:, 0], rtol=1e-9)
    np.testing.assert_allclose(r.T_seat, H[:, seat_node(p)], rtol=1e-9)
    np.testing.assert_allclose(r.T_body0, H[:, 1], rtol=1e-9)
    assert r.T_body.shape == (F_GRID.size, 3)
    np.testing.assert_allclose(r.T_body, H[:, 2:5], rtol=1e-9)
    if p["contact_k"] > 0:  # |z2 - zp| per unit Z0, and the cushion deflection |zp - z1|
        point = seat_node(p)
        np.testing.assert_allclose(r.contact_deflection, np.abs(H[:, 1] - H[:, point]) * r.Z0, rtol=1e-9)
        np.testing.assert_allclose(r.cushion_deflection, np.abs(H[:, point] - H[:, 0]) * r.Z0, rtol=1e-9)
    else:
        assert np.all(r.contact_deflection == 0)
        np.testing.assert_allclose(r.T_seat, r.T_body0, rtol=0, atol=0)


@pytest.mark.parametrize("name", BODIES)
@pytest.mark.parametrize("method", ["bands", "statistical"])
def test_random_linearisation_matches_frequency_response(name, method):
    p = linear_parameters(name)
    f = np.arange(0.5, 8.0001, 0.05)
    S = 5.5 * np.exp(-((f - 2.65) ** 2) / (2 * 0.30**2))
    r = L.random_response(p, f, S, weighting=None, method=method)
    H = frequency_response(p, f)
    assert r.converged
    np.testing.assert_allclose(r.psd_seat, np.abs(H[:, seat_node(p)]) ** 2 * S, rtol=1e-9)
    np.testing.assert_allclose(r.psd_suspension, np.abs(H[:, 0]) ** 2 * S, rtol=1e-9)
    w = 2 * np.pi * f
    np.testing.assert_allclose(r.psd_travel, np.abs(H[:, 0] - 1) ** 2 / w**4 * S, rtol=1e-9)


def test_linearisation_low_frequency_limit():
    for name in BODIES:
        r = L.harmonic_response(linear_parameters(name), [1e-3], 0.025)
        for T in (r.T_suspension, r.T_seat, r.T_body0, *r.T_body.T):
            assert abs(T[0] - 1) < 1e-5, name


# --------------------------------------------------------------------------
# the reference model's steady state against the independent linear model
# --------------------------------------------------------------------------
@pytest.mark.parametrize("name", BODIES)
def test_reference_transmissibility_matches_frequency_response(name):
    p = linear_parameters(name)
    settle = 16.0 / slowest_decay_rate(p)  # transient below e^-16 of its start
    dt = 1e-3
    worst = 0.0
    for f in (1.5, 5.0):
        cycles = math.ceil(f)  # an integer number of periods, >= 1 s
        duration = math.ceil((settle + cycles / f) / dt) * dt
        r = ref.simulate_sine(p, f, 0.02, duration, dt)
        nfit = int(round(cycles / f / dt))
        sl = slice(len(r["time"]) - nfit, len(r["time"]))
        a_sine = (2 * math.pi * f) ** 2 * 0.01 * hold_gain(f, dt)
        H = frequency_response(p, f)[0]
        # measured: bodies and seat within 1e-6, the suspension within 6e-6
        # at 5 Hz (the input's first-order-hold images alias onto the
        # fundamental, most on the frame, see tests/analysis/test_reference.py)
        checks = [("a_suspension", 0), ("a_seat", seat_node(p)), ("a_body0", 1),
                  ("a_body1", 2), ("a_body2", 3), ("a_body3", 4)]
        for key, node in checks:
            T_sim = sine_amplitude(r["time"][sl], r[key][sl], f) / a_sine
            worst = max(worst, abs(T_sim / abs(H[node]) - 1))
            assert T_sim == pytest.approx(abs(H[node]), rel=1e-5), (name, f, key)
    print(f"{name}: max relative difference {worst:.2e}")


# --------------------------------------------------------------------------
# codes 2 and 3 are body trees
# --------------------------------------------------------------------------
def as_tree(p):
    """The same body as driver = 4: m1 (and m2) on m0."""
    n = 1 if p["driver"] == 2 else 2
    tree = {"driver": "body_tree", "body_count": n}
    for i in range(1, n + 1):
        tree.update({f"body_mass_{i}": p[f"m{i}"], f"body_parent_{i}": 0, f"body_k_{i}": p[f"K{i}"],
                     f"body_c_{i}": p[f"C{i}"]})
    return {**p, **tree}


@pytest.mark.parametrize("driver", ["one_dof", "two_dof"])
def test_codes_2_and_3_are_body_trees(driver):
    p = presets.parameters("isri", driver)  # the full nonlinear model: friction, stops, variable angle
    q = as_tree(p)
    t, a, s = ref.sine_input(1.4, 0.0375, 1.5, 2e-3)
    r1, r2 = ref.simulate(p, t, a, s), ref.simulate(q, t, a, s)
    assert r1["friction_locked"].any() and not r1["friction_locked"].all()
    for key in ref.output_names():
        np.testing.assert_allclose(r2[key], r1[key], rtol=1e-13, atol=0, err_msg=key)
    f = np.arange(0.5, 8.0001, 0.25)
    h1, h2 = L.harmonic_response(p, f, 0.025), L.harmonic_response(q, f, 0.025)
    for key in ("T_suspension", "T_seat", "T_body0", "T_body", "X"):
        np.testing.assert_allclose(h2[key], h1[key], rtol=1e-13, atol=0, err_msg=key)
    psd = 5.5 * np.exp(-((f - 2.65) ** 2) / (2 * 0.30**2))
    g1, g2 = L.random_response(p, f, psd), L.random_response(q, f, psd)
    assert g2.seat_value == pytest.approx(g1.seat_value, rel=1e-13)


# --------------------------------------------------------------------------
# rest, energy, the interface point
# --------------------------------------------------------------------------
@pytest.mark.parametrize("name", BODIES)
@pytest.mark.parametrize("fcd", [0.0, 20.0])
def test_static_equilibrium(name, fcd):
    p = body_parameters(name, FCD=fcd)
    t = np.linspace(0.0, 1.0, 101)
    r = ref.simulate(p, t, np.zeros(101))
    for key in ref.output_names():
        if key not in ("time", "damper_angle", "friction_locked"):
            assert np.all(r[key] == 0), key
    assert np.all(r["friction_locked"] == (1 if fcd > 0 else 0))


def mechanical_energy(p, r):
    """Kinetic + potential energy (J) of the free, undamped system (floor at
    rest, no damper, stops out of reach), from the oracle's deflections and
    their rates."""
    vz = {0: r["travel_velocity"] + r["cushion_velocity"] + r["contact_velocity"]}  # m0
    kin = 0.5 * p["ms"] * r["travel_velocity"] ** 2 + 0.5 * p["m0"] * vz[0] ** 2
    pot = 0.5 * p["K1A"] * r["travel"] ** 2 + 0.5 * p["Kc"] * r["cushion_deflection"] ** 2
    pot = pot + 0.5 * p["contact_k"] * r["contact_deflection"] ** 2
    for i in range(1, p["body_count"] + 1):
        vz[i] = vz[p[f"body_parent_{i}"]] + r[f"body{i}_velocity"]
        kin = kin + 0.5 * p[f"body_mass_{i}"] * vz[i] ** 2
        pot = pot + 0.5 * p[f"body_k_{i}"] * r[f"body{i}_deflection"] ** 2
    return kin + pot


def test_an_undamped_contact_point_is_refused_by_every_method():
    """Cc = contact_c = 0 leaves the massless interface point without the
    damping its first-order state needs: the FMU refuses it, naming
    contact_k, and so do the reference and the linearisation."""
    p = linear_parameters("contact", Cc=0.0, contact_c=0.0)
    t = np.arange(0.0, 0.1, 1e-3)
    for run in (lambda: ref.simulate(p, t, np.zeros(len(t))), lambda: L.harmonic_response(p, F_GRID, 0.025)):
        with pytest.raises(ValueError, match="contact_k"):
            run()


@pytest.mark.parametrize("name", ["branch"])
def test_energy_conserved_without_damping(name):
    """No damper anywhere."""
    zero = {"Cc": 0.0, "C1A": 0.0, "C1B": 0.0, "contact_c": 0.0, **{f"body_c_{i}": 0.0 for i in (1, 2, 3)}}
    p = body_parameters(name, **{**LINEAR, **zero})
    t = np.arange(0.0, 2.0 + 1e-9, 2e-3)
    r = ref.simulate(p, t, np.zeros(len(t)), initial_state={"x1": 0.02, "x3": 0.005})
    E = mechanical_energy(p, r)
    E0 = 0.5 * p["K1A"] * 0.02**2 + 0.5 * p["body_k_1"] * 0.005**2
    assert E[0] == pytest.approx(E0, rel=1e-12)
    assert np.max(np.abs(E - E0)) < 1e-7 * E0
    assert np.ptp(r["body3_deflection"]) > 1e-4  # the whole tree moves


def test_interface_point_follows_the_floor_through_the_cushion_damper():
    """At rest, locked, a floor acceleration A: the seat frame moves with the
    floor and m0 is still at rest, so the massless point, held between
    Kc, Cc on the frame and contact_k, contact_c on m0, starts with
    zp'' = A Cc / (Cc + contact_c) (the damper forces balance)."""
    p = body_parameters("contact")
    A = 0.5  # holding force (ms + 0) * A far below FCD: stays locked
    r = ref.simulate(p, [0.0, 1e-3], [A])
    assert r["friction_locked"][0] == 1 and r["a_suspension"][0] == A
    assert r["a_body0"][0] == 0
    assert r["a_seat"][0] == pytest.approx(A * p["Cc"] / (p["Cc"] + p["contact_c"]), rel=1e-14)


# --------------------------------------------------------------------------
# one set of rules: every method refuses what the FMU refuses
# --------------------------------------------------------------------------
BAD = [{"Kc": -5.0}, {"m0": 0.0}, {"stiction_ratio": 0.5}, {"body_parent_2": 2}, {"driver": 7},
       {"theta": 2.0}]


@pytest.mark.parametrize("bad", BAD, ids=lambda b: ",".join(f"{k}={v}" for k, v in b.items()))
def test_every_method_refuses_what_the_fmu_refuses(bad):
    p = {**presets.parameters("isri", "two_dof"), **bad}
    calls = {
        "FMU": lambda: check(p),
        "reference": lambda: ref.simulate(p, [0.0, 1e-3], [0.0]),
        "harmonic": lambda: L.harmonic_response(p, [1.0, 2.0], 0.025),
        "random": lambda: L.random_response(p, [1.0, 2.0], [1.0, 1.0]),
        "holding_force": lambda: L.holding_force(p, [1.0], 0.025),
    }
    messages = {}
    for name, call in calls.items():
        with pytest.raises(ParameterError) as err:
            call()
        messages[name] = str(err.value)
    assert len(set(messages.values())) == 1, messages  # the same message, naming the parameter
    assert next(iter(bad)) in messages["FMU"]


def test_body_masses_must_be_positive():
    p = body_parameters("chain", body_mass_2=0.0)
    with pytest.raises(ValueError, match="body"):
        ref.simulate(p, [0.0, 1e-3], [0.0])
    with pytest.raises(ValueError):
        L.harmonic_response(p, [1.0], 0.025)
