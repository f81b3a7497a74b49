"""Seated-body models on a rigid seat (seatfmu.analysis.body): the ISO 5982
target as transcribed, each model's apparent mass at its low-frequency
limit, the linear model against an independent rigid-base calculation and
against FMU sine runs, the scaling rule, the shipped files, the command."""

import json
import math

import numpy as np
import pytest

from seatfmu import cli
from seatfmu.analysis import body
from seatfmu.analysis.reference import body_tree
from seatfmu.fmu import SeatFMU, parameters, presets
from seatfmu.lab import iso5982
from conftest import ROOT

MODELS = ("rigid", "one_dof", "two_dof", "four_dof", "four_dof_55kg", "four_dof_98kg")


def model(name):
    return presets.parameters("isri", name)


# -- ISO 5982:2001 target -------------------------------------------------------

def test_iso5982_transcription_matches_its_stated_values():
    """The values the transcription is said to give: 1.00 at 0.5 Hz, about
    1.47 at 4 and 5 Hz (ISO Table 3: 1.45, 1.47), peak about 1.50 near 4.5 Hz."""
    h = iso5982.stht_modulus
    assert h(0.5) == pytest.approx(1.00, abs=0.005)
    assert h(4.0) == pytest.approx(1.47, abs=0.01) and h(5.0) == pytest.approx(1.47, abs=0.01)
    assert h(20.0) == pytest.approx(0.50, abs=0.01)
    f = np.linspace(0.5, 20.0, 19501)
    peak = h(f)
    assert peak.max() == pytest.approx(1.50, abs=0.01)
    assert 4.3 <= f[np.argmax(peak)] <= 4.7


def test_iso5982_is_one_at_zero_frequency_and_causal():
    """A seated body moves with the seat as f -> 0 (|H(0)| = 275 prod B / prod D
    is 1 to the transcription's rounding), and its phase lags."""
    assert abs(iso5982.stht(0.0)) == pytest.approx(1.0, abs=5e-4)
    assert np.all(np.angle(iso5982.stht([1.0, 4.5, 10.0, 20.0])) < 0)


# -- the linear model -----------------------------------------------------------

def rigid_base(params, f):
    """Independent of seatfmu: the body tree on a base that moves with unit
    acceleration, assembled from its elements in displacements relative to
    the base; with a contact element m0 hangs on it, without one m0 is the
    base. Returns the apparent mass and every body mass's transmissibility."""
    tree = body_tree(params)
    masses = np.array((tree.m0,) + tree.masses)
    links = [(i + 1, parent, k, c) for i, (parent, k, c) in enumerate(zip(tree.parents, tree.k, tree.c))]
    free = list(range(len(masses))) if tree.contact_k > 0 else list(range(1, len(masses)))
    if tree.contact_k > 0:
        links.append((0, None, tree.contact_k, tree.contact_c))  # m0 to the base
    am, trans = [], []
    for w in 2 * np.pi * np.atleast_1d(f):
        n = len(masses)
        Z = np.diag(-w * w * masses).astype(complex)
        for i, j, k, c in links:
            z = k + 1j * w * c
            Z[i, i] += z
            if j is not None:
                Z[j, j] += z
                Z[i, j] -= z
                Z[j, i] -= z
        # unit base acceleration: the inertia load -m on each free mass
        U = np.zeros(n, dtype=complex)
        U[free] = np.linalg.solve(Z[np.ix_(free, free)], -masses[free])
        A = 1.0 - w * w * U  # absolute accelerations; m0 rigid with the base: U = 0, A = 1
        am.append(np.sum(masses * A))
        trans.append(A[1:])
    return np.array(am), np.array(trans)


@pytest.mark.parametrize("name", MODELS)
def test_apparent_mass_tends_to_the_total_mass(name):
    p = model(name)
    lin = body.linear_response(p, [0.05])
    tree = body_tree(p)
    total = tree.m0 + sum(tree.masses)
    assert lin.total_mass_kg == pytest.approx(total, rel=1e-12)
    assert abs(lin.apparent_mass[0]) == pytest.approx(total, rel=1e-3)


@pytest.mark.parametrize("name", MODELS)
def test_linear_model_against_an_independent_rigid_base(name):
    """The apparent mass and STHT of seatfmu's linear model (the body on the
    rigid seat, over the seat surface) are the body's own, as the body tree
    alone on a moving base gives them."""
    p = model(name)
    f = np.array([0.5, 1.0, 2.0, 4.5, 7.0, 12.0, 20.0])
    lin = body.linear_response(p, f)
    am, trans = rigid_base(p, f)
    np.testing.assert_allclose(lin.apparent_mass, am, rtol=1e-9)
    if lin.head:
        np.testing.assert_allclose(lin.stht, trans[:, lin.head - 1], rtol=1e-9)
    else:
        assert np.all(np.isnan(lin.stht))


def test_the_rigid_seat_moves_with_the_floor():
    for name in MODELS:
        lin = body.linear_response(model(name))
        assert np.max(np.abs(lin.seat_over_floor - 1.0)) < 1e-3, name


@pytest.fixture(scope="module")
def fmu():
    with SeatFMU(instance_name="body-test") as instance:
        yield instance


@pytest.mark.parametrize("name", MODELS)
def test_fmu_sine_runs_match_the_linear_model(name, fmu):
    """Rigid seat, a sine at each check frequency until steady: the FMU's
    apparent mass and STHT within 1 % of the linear model's at every one
    (both over the floor acceleration the FMU received)."""
    p = model(name)
    f = body.CHECK_FREQUENCIES_HZ
    check = body.fmu_response(p, f, fmu=fmu)
    assert all(check.extra["locked"]) and all(check.extra["settled"])
    rows = body.compare(body.linear_response(p, f, over="floor"), check)
    for r in rows:
        assert abs(r["apparent_mass_difference_pct"]) < 1.0, r
        assert abs(r["apparent_mass_phase_difference_deg"]) < 0.5, r
        if check.head:
            assert abs(r["stht_difference_pct"]) < 1.0, r
            assert abs(r["stht_phase_difference_deg"]) < 0.5, r


# -- models, scaling, files -------------------------------------------------------

def test_four_dof_is_the_quoted_parameter_set():
    p = presets.load("four_dof")
    assert p["driver"] == parameters.codes("driver")["body_tree"] == 4
    tree = body_tree(model("four_dof"))
    assert tree.m0 == 12.78 and tree.masses == (8.62, 28.49, 5.31) and tree.parents == (0, 1, 2)
    assert tree.k == (162800.0, 183000.0, 310000.0) and tree.c == (4585.0, 4750.0, 400.0)
    assert (tree.contact_k, tree.contact_c) == (90000.0, 2064.0)
    assert body.head_index(model("four_dof")) == 3


def test_scaling_keeps_frequencies_and_scales_the_apparent_mass():
    """Every mass, stiffness and damping times r: the same STHT, r times the
    apparent mass, the seated share of the person's mass in total."""
    base = model("four_dof")
    f = np.array([0.5, 3.0, 4.5, 8.0, 20.0])
    ref = body.linear_response(base, f)
    for person in (55.0, 77.0, 98.0):
        scaled, r = body.scale_body("four_dof", person)
        p = presets.parameters("isri", "rigid", scaled)
        assert body.total_mass(p) == pytest.approx(body.SEATED_FRACTION * person, rel=1e-12)
        lin = body.linear_response(p, f)
        np.testing.assert_allclose(lin.stht, ref.stht, rtol=1e-9)
        np.testing.assert_allclose(lin.apparent_mass, r * ref.apparent_mass, rtol=1e-9)


@pytest.mark.parametrize("person", [55, 98])
def test_shipped_scaled_files_are_what_write_scaled_writes(person, tmp_path):
    path = body.write_scaled("four_dof", person, tmp_path / f"four_dof_{person}kg.ssv")
    assert presets.load(path) == presets.load(f"four_dof_{person}kg")
    assert (("outside ISO 5982" in path.read_text()) == (person > iso5982.VALID_MASS_KG[1]))
    assert "could not confirm" in path.read_text()


def test_scale_body_refuses_bad_input():
    with pytest.raises(ValueError, match="person mass"):
        body.scale_body("four_dof", -70)
    with pytest.raises(ValueError, match="seated_fraction"):
        body.scale_body("four_dof", 70, seated_fraction=1.5)
    with pytest.raises(ValueError, match="not a .*driver|not a body model"):
        body.scale_body("isri", 70)


def test_old_parameter_files_still_load():
    """The thesis drivers keep their codes and values; a file written before
    the body models (no body_* parameters) loads with the tree unused."""
    assert [presets.parameters("isri", d)["driver"] for d in ("rigid", "one_dof", "two_dof")] == [1, 2, 3]
    assert body_tree(model("two_dof")).masses == (29.25, 5.85)
    old = presets.parameters("sifra", "one_dof")
    assert old["body_count"] == 0 and old["contact_k"] == 0.0
    assert body.total_mass(old) == pytest.approx(49.72)


# -- the command --------------------------------------------------------------

def run(argv):
    return cli.main(["body", *argv])


def test_body_command_writes_table_summary_and_plot(tmp_path, capsys):
    from seatfmu import results

    out = tmp_path / "four"
    assert run(["--driver", "four_dof", "--check-frequencies", "1,4.5,15", "--out", str(out)]) == 0
    assert results.verify(out) == []  # written whole, with its manifest
    assert json.loads((out / "manifest.json").read_text())["command"] == "body"
    assert set(json.loads((out / "manifest.json").read_text())["files"]) == {
        "body.csv", "body.json", "body_fmu_check.csv", "body.png", "parameters.ssv"}
    header = (out / "body.csv").read_text().splitlines()[0]
    assert header == ",".join(body.CSV_COLUMNS)
    data = json.loads((out / "body.json").read_text())
    for key in ("total_mass_kg", "apparent_mass_peak_kg", "apparent_mass_peak_hz", "stht_peak", "stht_peak_hz",
                "iso5982_max_deviation"):
        assert isinstance(data[key], float), key
    assert data["total_mass_kg"] == pytest.approx(55.2)
    assert data["fmu_check"]["max_stht_difference_pct"] < 1.0
    assert (out / "body.png").stat().st_size > 10000
    assert "STHT peak" in capsys.readouterr().out


def test_body_command_without_a_head_leaves_stht_out(tmp_path):
    out = tmp_path / "two"
    assert run(["--driver", "two_dof", "--no-fmu-check", "--out", str(out)]) == 0
    data = json.loads((out / "body.json").read_text())
    assert data["stht_peak"] is None and data["iso5982_max_deviation"] is None
    assert "no head" in data["stht_note"]
    first = (out / "body.csv").read_text().splitlines()[1].split(",")
    assert first[3] == "" and first[4] == "" and float(first[5]) == pytest.approx(1.0, abs=0.005)


def test_body_command_bad_head_is_one_line(tmp_path, capsys):
    assert run(["--driver", "four_dof", "--head", "7", "--no-fmu-check", "--out", str(tmp_path / "a")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("seatfmu: error: --head: head = 7"), err
    assert run(["--driver", "nobody", "--out", str(tmp_path / "b")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--driver" in err[0], err
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()  # nothing left behind


def test_example_runs_quick(tmp_path):
    """examples/body_models.py, shortened (1 Hz sweep grid, 30 s random)."""
    import subprocess
    import sys
    from pathlib import Path

    script = ROOT / "examples" / "body_models.py"
    proc = subprocess.run([sys.executable, str(script), str(tmp_path / "out"), "--quick"], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "four_dof_98kg" in proc.stdout and (tmp_path / "out" / "body_models.csv").is_file()


def test_rigid_body_has_a_flat_apparent_mass_and_no_peak(tmp_path):
    out = tmp_path / "rigid"
    assert run(["--driver", "rigid", "--check-frequencies", "2,20", "--out", str(out)]) == 0
    data = json.loads((out / "body.json").read_text())
    assert data["apparent_mass_peak_kg"] == pytest.approx(56.2, rel=1e-9) and data["apparent_mass_peak_hz"] is None
