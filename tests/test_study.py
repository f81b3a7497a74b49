"""Parametric studies on Dask, and the linearised-versus-FMU cross-check."""

import numpy as np
import pytest

from seatfmu import presets
from seatfmu.analysis.crosscheck import crosscheck, summarise
from seatfmu.workflows.study import (DEFAULT_FACTORS, DEFAULT_VARY, StudySettings, grid, one_at_a_time, parse_values,
                           run_serial, run_study, sensitivity)

QUICK_FMU = StudySettings(method="fmu", frequencies_hz=(1.0, 1.4, 2.6), random_duration_s=20.0)


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    with Client(cluster) as c:
        yield c
    cluster.close()


def test_case_generation():
    base = presets.parameters("isri")
    cases = one_at_a_time(base)
    assert len(cases) == 1 + len(DEFAULT_VARY) * len(DEFAULT_FACTORS)
    k1a = [c for c in cases if c.parameter == "K1A"]
    assert [c.params["K1A"] for c in k1a] == [base["K1A"] * f for f in DEFAULT_FACTORS]
    assert all(c.params["Kc"] == base["Kc"] for c in k1a)
    stops = one_at_a_time(base, {"K1B": parse_values("x2", base["K1B_ext"])})[1]
    assert stops.params["K1B_ext"] == stops.params["K1B_comp"] == 2 * base["K1B_ext"]
    g = grid(base, {"FCD": parse_values("10,30", 0), "ms": parse_values("x1,x2", base["ms"])})
    assert len(g) == 4 and {(c.params["FCD"], c.params["ms"]) for c in g} == {(10, 15), (10, 30), (30, 15), (30, 30)}
    with pytest.raises(ValueError):
        one_at_a_time(base, {"K9": [(1.0, None)]})


def test_dask_study_equals_serial_and_survives_a_failing_case(client):
    base = presets.parameters("sifra")
    cases = one_at_a_time(base, {"FCD": parse_values("10,30", 0), "ms": parse_values("-1", 0)})
    distributed = run_study(cases, QUICK_FMU, client=client, progress=False)
    serial = run_serial(cases, QUICK_FMU)
    for d, s in zip(distributed, serial):
        assert {k: d[k] for k in d if k != "params"} == {k: s[k] for k in s if k != "params"}
    failed = [r for r in distributed if r["error"]]
    assert len(failed) == 1 and failed[0]["params"]["ms"] == -1.0 and "ms = -1" in failed[0]["error"]
    assert all(r["peak_seat"] > 1.0 for r in distributed if not r["error"])


def test_one_at_a_time_directions_match_the_thesis(client):
    """MODEL.md section 10: more friction or more blow-off damping lowers the
    resonant peak and worsens isolation at 2.6 Hz; a stiffer cushion lowers
    the peak; a softer spring isolates better at 2.6 Hz; a heavier
    suspension mass isolates better."""
    base = presets.parameters("isri")
    cases = one_at_a_time(base, {n: parse_values("x0.75,x1.25", base[n]) for n in ("FCD", "C1B", "Kc", "K1A", "ms")})
    rows = run_study(cases, StudySettings(), client=client, progress=False)
    s = {r["parameter"]: r for r in sensitivity(rows)}
    assert s["FCD"]["peak_seat_change_pct_high"] < 0 < s["FCD"]["seat_at_vehicle_frequency_change_pct_high"]
    assert s["C1B"]["peak_seat_change_pct_high"] < 0 < s["C1B"]["seat_at_vehicle_frequency_change_pct_high"]
    assert s["Kc"]["peak_seat_change_pct_high"] < 0
    assert s["K1A"]["seat_at_vehicle_frequency_change_pct_low"] < 0
    assert s["ms"]["seat_at_vehicle_frequency_change_pct_high"] < 0


@pytest.mark.parametrize("seat_name,limit", [("isri", 1.5), ("sifra", 1.0)])
def test_linearisation_agrees_with_the_fmu_away_from_lock_up(seat_name, limit):
    """Measured at 2.5 cm p-p on 0.5-8 Hz: seat within 0.8 % (ISRI) and
    0.5 % (SIFRA) once the suspension slides freely; both locked alike at
    low frequency."""
    rows = crosscheck(presets.parameters(seat_name), 0.025, np.round(np.arange(0.5, 8.01, 0.25), 3), workers=1)
    s = summarise(rows)
    assert s["max_seat_difference_pct_sliding"] < limit
    assert s["sliding_from_hz"] < 1.5
    low = rows[0]
    assert low["locked_fmu"] and low["locked_linearized"]
    assert low["suspension_fmu"] == pytest.approx(1.0, abs=1e-3) and low["suspension_linearized"] == 1.0


@pytest.mark.parametrize("seat_name", ["isri", "sifra"])
def test_statistical_linearisation_agrees_with_fmu_random_test(seat, seat_name):
    """Class II, rigid driver: measured SEAT 0.659 vs 0.671 (ISRI) and 0.729
    vs 0.734 (SIFRA), travel rms within 0.5 %; the thesis's band method is
    far off (about 0.95) and depends on the band width."""
    from seatfmu import linearized
    from seatfmu.lab.excitation import thesis_class_psd
    from seatfmu.lab.random_test import random_test

    p = presets.parameters(seat_name)
    fmu = random_test(p, "class2", duration=150.0, seed=0, fmu=seat).metrics
    f = np.arange(0.1, 20.0001, 0.1)
    lin = linearized.random_response(p, f, thesis_class_psd(f, "class2"))
    assert lin.converged and not lin.locked
    assert lin.seat_value == pytest.approx(fmu["seat_value"], rel=0.03)
    assert lin.rms_travel == pytest.approx(fmu["travel_rms_m"], rel=0.02)


def test_study_on_an_existing_scheduler_by_address():
    """--scheduler ADDRESS: the study connects to a running cluster instead
    of starting its own, and leaves it running."""
    from dask.distributed import LocalCluster

    base = presets.parameters("isri")
    cases = one_at_a_time(base, {"Kc": parse_values("x0.5", base["Kc"])})
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        rows = run_study(cases, StudySettings(), scheduler=cluster.scheduler_address, progress=False)
        assert cluster.scheduler.status.name == "running"
    assert [r["parameter"] for r in rows] == ["baseline", "Kc"] and not any(r["error"] for r in rows)
    assert rows[1]["peak_seat"] > rows[0]["peak_seat"]  # softer cushion, higher peak (MODEL.md section 10)


def test_crosscheck_rows_pair_each_frequency_with_its_own_linearisation():
    """Given unsorted, with a repeat: one row per frequency, increasing, each
    holding the linearisation at that frequency and the FMU's run at it."""
    from seatfmu import linearized
    from seatfmu.lab.sweep import sweep

    p = presets.parameters("isri")
    rows = crosscheck(p, 0.025, [3.0, 1.5, 3.0], workers=1)
    assert [r["frequency_hz"] for r in rows] == [1.5, 3.0]
    lin = linearized.harmonic_response(p, np.array([3.0, 1.5]), 0.025)
    fmu = sweep(p, [0.025], [3.0], vehicle_frequency_hz=3.0, workers=1, progress=False)
    assert rows[1]["seat_linearized"] == pytest.approx(float(lin.T_seat_abs[0]), rel=1e-9)
    assert rows[0]["seat_linearized"] == pytest.approx(float(lin.T_seat_abs[1]), rel=1e-9)
    assert rows[1]["seat_fmu"] == fmu.rows[0]["transmissibility_seat"]
