"""The body tree (driver = 4) and its contact element through the FMU.

A seated body given only as parameters (body_count, body_mass_i,
body_parent_i, body_k_i, body_c_i, contact_k, contact_c) against an
independent linear frequency response assembled here from the equations of
motion; the thesis drivers (codes 2 and 3) against the same bodies given as
a tree; rest at static equilibrium; bad tree parameters refused by name."""

import ctypes

import numpy as np
import pytest
from fmpy.fmi2 import fmi2Integer, fmi2Real, fmi2ValueReference

from conftest import fundamental_amplitude, linear_node_response, sine_input
from seatfmu import presets
from seatfmu.fmu import FMIError, SeatFMU

ISRI = presets.parameters("isri")

# Masses (kg), stiffnesses (N/m), damping (N.s/m) of a three-mass body:
# plausible seated-body numbers, damped enough to settle within seconds.
BODIES = [(20.0, 30000.0, 600.0), (15.0, 20000.0, 400.0), (6.0, 12000.0, 150.0)]
CHAIN = (0, 1, 2)     # m0 <- 1 <- 2 <- 3
BRANCHED = (0, 1, 1)  # m0 <- 1, and 2 and 3 both on 1
M0 = 12.0


def tree_params(parents, contact=(0.0, 0.0), **extra):
    """Driver 4 with BODIES hung as ``parents`` says, on the ISRI seat made
    linear: no friction, stops out of reach, C1A = C1B, fixed angle."""
    p = {"driver": "body_tree", "m0": M0, "body_count": len(parents), "FCD": 0.0, "C1B": ISRI["C1A"],
         "damper_mount": "fixed_angle", "beta": 10.0, "contact_k": contact[0], "contact_c": contact[1]}
    for i, ((m, k, c), parent) in enumerate(zip(BODIES, parents), start=1):
        p.update({f"body_mass_{i}": m, f"body_k_{i}": k, f"body_c_{i}": c, f"body_parent_{i}": parent})
    p.update(extra)
    return presets.parameters("isri", "rigid", p)


def linear_system(p):
    """Mass vector, element list and node names of the linearised seat in
    absolute coordinates: floor (-1), ms (0), m0 (1), the interface point
    (massless, with a contact element), then the body masses. Each element
    (i, j, k, c) acts between nodes i and j with force k dz + c dz'."""
    s2 = np.sin(p["theta"]) ** 2
    masses, names = [p["ms"], p["m0"]], ["a_suspension", "a_body0"]
    links = [(-1, 0, p["K1A"], p["C1A"] * s2)]
    if p["contact_k"] > 0:
        masses.append(0.0)
        names.append("interface")
        point = 2
        links += [(0, point, p["Kc"], p["Cc"]), (point, 1, p["contact_k"], p["contact_c"])]
    else:
        links.append((0, 1, p["Kc"], p["Cc"]))
    first_body = len(masses)
    for i in range(1, p["body_count"] + 1):
        masses.append(p[f"body_mass_{i}"])
        names.append(f"a_body{i}")
        parent = p[f"body_parent_{i}"]
        node = 1 if parent == 0 else first_body + parent - 1
        links.append((node, first_body + i - 1, p[f"body_k_{i}"], p[f"body_c_{i}"]))
    return np.array(masses), links, names


def linear_response(p, f):
    """|Z_node / Z_floor| (= acceleration ratio) of every node at f Hz:
    numpy's complex solve of the equations of motion."""
    masses, links, names = linear_system(p)
    Z = linear_node_response(masses, links, 2 * np.pi * f)
    out = dict(zip(names, np.abs(Z)))
    out["a_seat"] = out.get("interface", out["a_body0"])
    return out


def slowest_decay_rate(p):
    """Smallest |Re(lambda)| of the free linear system: how long its
    transient takes to die out (massless point: a first-order mode)."""
    masses, links, _ = linear_system(p)
    n = len(masses)
    K, C = np.zeros((n, n)), np.zeros((n, n))
    for i, j, k, c in links:
        for M, v in ((K, k), (C, c)):
            M[j, j] += v
            if i >= 0:
                M[i, i] += v
                M[i, j] -= v
                M[j, i] -= v
    # First-order pencil E y' = A y, y = (z, v): z' = v and M v' = -K z - C v
    # (the massless point's row is algebraic: an infinite eigenvalue, dropped).
    from scipy.linalg import eig

    eye, zero = np.eye(n), np.zeros((n, n))
    E = np.block([[eye, zero], [zero, np.diag(masses)]])
    A = np.block([[zero, eye], [-K, -C]])
    lam = eig(A, E, right=False)
    lam = lam[np.isfinite(lam)]
    return float(np.min(np.abs(lam.real)))


OUTPUTS = ("a_seat", "a_suspension", "a_body0", "a_body1", "a_body2", "a_body3", "stop_contact", "friction_locked")


@pytest.mark.parametrize("case", ["chain", "branched", "chain with contact", "branched with contact"])
def test_linear_tree_matches_an_independent_frequency_response(seat, case):
    parents = CHAIN if case.startswith("chain") else BRANCHED
    contact = (40000.0, 300.0) if "contact" in case else (0.0, 0.0)
    p = tree_params(parents, contact)
    settle = 18.5 / slowest_decay_rate(p)  # transient below 1e-8 of its start
    assert settle < 10.0, settle  # the chosen bodies are damped enough for a short test
    for f in (1.0, 2.5, 6.0):
        duration = np.ceil(settle) + 2.0
        t, a, da = sine_input(f, 0.025, duration, 1e-3)
        out = seat.simulate(t, a, da, params=p, outputs=OUTPUTS)
        tail = t > duration - 2.0
        received = (2 * np.pi * f) ** 2 * 0.0125 * np.sinc(f * 1e-3) ** 2  # the interpolated input's fundamental
        expected = linear_response(p, f)
        for name in ("a_seat", "a_suspension", "a_body0", "a_body1", "a_body2", "a_body3"):
            measured = fundamental_amplitude(t[tail], out[name][tail], f) / received
            assert measured == pytest.approx(expected[name], rel=1e-5), (case, f, name)
        assert not out["stop_contact"].any() and not out["friction_locked"][1:].any()
        if contact[0] == 0.0:
            assert np.array_equal(out["a_seat"], out["a_body0"])


def blocky_input(duration=4.0, dt=1e-3, seed=3):
    rng = np.random.default_rng(seed)
    t = np.arange(int(round(duration / dt)) + 1) * dt
    return t, np.repeat(rng.normal(0.0, 3.0, len(t) // 50 + 1), 50)[: len(t)]


ALL_OUTPUTS = ("a_seat", "a_suspension", "travel", "travel_velocity", "cushion_deflection", "body1_deflection",
               "body2_deflection", "a_body1", "a_body2", "a_body0", "F_spring", "F_damper", "F_friction",
               "F_cushion", "F_suspension", "damper_angle", "stop_contact", "stop_impacts", "damper_stage",
               "friction_locked", "body3_deflection", "a_body3", "contact_deflection")


@pytest.mark.parametrize("driver", ["one_dof", "two_dof"])
def test_thesis_drivers_equal_the_same_bodies_as_a_tree(seat, driver):
    """Nonlinear (friction, stops, variable angle, blow-off): code 2 or 3 and
    driver 4 with the same masses hanging from m0 give the same run, to the
    bit (one tree code serves both)."""
    thesis = presets.parameters("sifra", driver)
    n = {"one_dof": 1, "two_dof": 2}[driver]
    tree = dict(thesis, driver="body_tree", body_count=n)
    for i in range(1, n + 1):
        tree.update({f"body_mass_{i}": thesis[f"m{i}"], f"body_k_{i}": thesis[f"K{i}"],
                     f"body_c_{i}": thesis[f"C{i}"], f"body_parent_{i}": 0})
    t, a = blocky_input()
    a = a * 3.0  # hard enough to reach the stops
    one = seat.simulate(t, a, params=thesis, outputs=ALL_OUTPUTS)
    two = seat.simulate(t, a, params=presets.parameters("sifra", "rigid", tree), outputs=ALL_OUTPUTS)
    assert one["stop_impacts"][-1] > 0 and not one["friction_locked"].all()
    for name in ALL_OUTPUTS:
        # the same numbers through the same code: equal, not only close
        assert np.array_equal(two[name], one[name]), name


def test_static_equilibrium_stays_at_rest(seat):
    t = np.arange(0, 5.001, 0.01)
    p = presets.parameters("sifra", "rigid", {k: v for k, v in tree_params(BRANCHED, (40000.0, 300.0)).items()
                                              if k.startswith(("body", "contact", "driver", "m0"))})
    out = seat.simulate(t, np.zeros_like(t), params=p, outputs=ALL_OUTPUTS)
    for name in ALL_OUTPUTS:
        if name not in ("friction_locked", "damper_angle"):
            assert np.all(out[name] == 0.0), name
    assert np.all(out["damper_angle"] == p["theta"])  # at mid-ride
    assert np.all(out["friction_locked"] == 1)


@pytest.mark.parametrize("contact", [(40000.0, 300.0), (0.0, 0.0)])
def test_a_seat_feeds_through_from_a_floor_only_with_a_contact_element(seat, contact):
    """While the friction locks, the seat frame moves with the floor. The
    interface point's acceleration then follows a_floor through the cushion
    damping: d a_seat / d a_floor = Cc / (Cc + contact_c) (the time derivative
    of its force balance); without a contact element a_seat is m0's, which
    depends on the state only (ModelStructure)."""
    p = tree_params(CHAIN, contact, FCD=40.0)
    seat.start(p)
    seat.advance(np.array([0.0, 0.01]), np.zeros(1))
    before = seat.get(["a_seat", "friction_locked"])
    assert before["friction_locked"]
    vr = (fmi2ValueReference * 1)(seat.variables["a_floor"].valueReference)
    assert seat.dll.fmi2SetReal(seat.component, vr, 1, (fmi2Real * 1)(1.0)) == 0
    after = seat.get(["a_seat", "a_body0", "friction_locked"])
    assert after["friction_locked"]  # 15 kg x 1 m/s2 is held by 40 N
    expected = p["Cc"] / (p["Cc"] + p["contact_c"]) if contact[0] > 0 else 0.0
    assert after["a_seat"] - before["a_seat"] == pytest.approx(expected, rel=1e-12, abs=1e-15)


def _raw_set(fmu, name, value):
    """Set one parameter past the Python-side checks: the FMU itself must refuse."""
    v = fmu.variables[name]
    vr = (fmi2ValueReference * 1)(v.valueReference)
    if v.type == "Real":
        return fmu.dll.fmi2SetReal(fmu.component, vr, 1, (fmi2Real * 1)(value))
    return fmu.dll.fmi2SetInteger(fmu.component, vr, 1, (fmi2Integer * 1)(value))


def _exit_init_message(fmu, params):
    dll, c = fmu.dll, fmu.component
    assert dll.fmi2Reset(c) == 0
    fmu.messages.clear()
    for name, value in params.items():
        assert _raw_set(fmu, name, value) == 0, name
    assert dll.fmi2SetupExperiment(c, 0, ctypes.c_double(0.0), ctypes.c_double(0.0), 0, ctypes.c_double(0.0)) == 0
    assert dll.fmi2EnterInitializationMode(c) == 0
    status = dll.fmi2ExitInitializationMode(c)
    errors = [m for m in fmu.messages if m.startswith("[error]")]
    return status, errors[-1] if errors else ""


GOOD = {"driver": 4, "m0": M0, "body_count": 3, "body_mass_1": 20.0, "body_k_1": 3e4, "body_c_1": 600.0,
        "body_mass_2": 15.0, "body_k_2": 2e4, "body_c_2": 400.0, "body_parent_2": 1,
        "body_mass_3": 6.0, "body_k_3": 1.2e4, "body_c_3": 150.0, "body_parent_3": 1}


@pytest.mark.parametrize("bad, named", [
    ({"body_mass_2": 0.0}, "body_mass_2"),
    ({"body_mass_3": -1.0}, "body_mass_3"),
    ({"body_k_1": 0.0}, "body_k_1"),
    ({"body_c_3": -5.0}, "body_c_3"),
    ({"body_mass_1": float("nan")}, "body_mass_1"),
    ({"body_parent_3": 3}, "body_parent_3"),
    ({"body_parent_2": -1}, "body_parent_2"),
    ({"body_count": 6}, "body_count"),
    ({"body_count": -1}, "body_count"),
    ({"contact_k": -1.0}, "contact_k"),
    ({"contact_k": 3e4, "contact_c": -2.0}, "contact_c"),
    ({"contact_k": 3e4, "contact_c": 0.0, "Cc": 0.0}, "contact_k"),
    ({"driver": 5}, "driver"),
])
def test_bad_tree_parameters_are_refused_by_name(bad, named):
    with SeatFMU(instance_name="tree-check") as fmu:
        status, message = _exit_init_message(fmu, GOOD)
        assert status in (0, 1), message  # the good tree is accepted
        status, message = _exit_init_message(fmu, {**GOOD, **bad})
        assert status == 3
        assert f"parameter {named} = " in message, message


def test_unused_tree_slots_are_not_checked_against_the_tree_rules():
    """body_count = 1 uses slot 1 only: zero masses in the others are fine
    (their XML min is 0), and a damping-only contact (Cc > 0, contact_c = 0) too."""
    with SeatFMU(instance_name="tree-check") as fmu:
        status, message = _exit_init_message(fmu, {**GOOD, "body_count": 1, "body_mass_2": 0.0,
                                                   "contact_k": 3e4, "contact_c": 0.0})
        assert status == 0, message


def test_driver_as_integer_through_the_python_harness(seat):
    """driver is an Integer: its code or its name."""
    t, a = blocky_input(duration=1.0)
    by_name = seat.simulate(t, a, params=presets.parameters("isri", "two_dof"), outputs=("a_seat",))
    p = presets.parameters("isri", "two_dof")
    assert p["driver"] == 3
    by_code = seat.simulate(t, a, params=dict(p, driver=3), outputs=("a_seat",))
    assert np.array_equal(by_name["a_seat"], by_code["a_seat"])
    with pytest.raises(FMIError):
        seat.start({"driver": 4, "body_count": 1})  # body_mass_1 = 0: refused
