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

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0")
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
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster:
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


# -- the study plots: what is drawn is the study's numbers ---------------------------------------------------------


@pytest.fixture
def figures(monkeypatch):
    """The figures the study plots draw, kept open instead of only written."""
    import seatfmu.report

    drawn = []

    def keep(fig, path, title=""):
        drawn.append(fig)
        fig.savefig(path)  # the file, without closing the figure
        return path

    monkeypatch.setattr(seatfmu.report, "save_figure", keep)
    yield drawn
    import matplotlib.pyplot as plt

    for fig in drawn:
        plt.close(fig)


def _oat_rows():
    """One at a time, by factors, by absolute values (given unsorted), one value alone,
    and a parameter whose every case fails (the FMU refuses ms < 0)."""
    base = presets.parameters("isri")
    vary = {"K1A": parse_values("x0.5,x1.5", base["K1A"]), "FCD": parse_values("40,10,25", 0),
            "Kc": parse_values("x2", base["Kc"]), "ms": parse_values("-1,-2", 0)}
    return base, run_serial(one_at_a_time(base, vary))


def test_tornado_bars_are_the_change_from_the_baseline_sorted_by_swing(figures, tmp_path):
    from seatfmu.workflows.study import SENSITIVITY_METRICS, plot_sensitivity, tornado

    _, rows = _oat_rows()
    base = rows[0]
    plot_sensitivity(rows, tmp_path / "s.png")
    table = {s["parameter"]: s for s in sensitivity(rows)}
    assert set(table) == {"K1A", "FCD", "Kc"}  # ms: every case failed
    for ax, m in zip(figures[0].axes, SENSITIVITY_METRICS):
        entries = tornado(rows, m)
        assert [e["parameter"] for e in entries][-1] == "ms" and entries[-1]["low_pct"] is None
        swings = [e["swing"] for e in entries[:-1]]
        assert swings == sorted(swings, reverse=True)
        expected = []
        for e in entries[:-1]:
            sel = sorted((r for r in rows if r["parameter"] == e["parameter"]), key=lambda r: float(r["value"]))
            lo, hi = (100 * (r[m] / base[m] - 1) for r in (sel[0], sel[-1]))  # straight from the rows
            assert e["low_pct"] == pytest.approx(table[e["parameter"]][f"{m}_change_pct_low"], rel=1e-12)
            assert e["low_pct"] == pytest.approx(lo, rel=1e-12)
            assert e["swing"] == pytest.approx(max(lo, hi, 0) - min(lo, hi, 0), rel=1e-12)
            expected += [lo] if len(sel) == 1 else [lo, hi]
        bars = sorted(ax.patches, key=lambda p: -p.get_y())  # drawn top down
        assert [b.get_width() for b in bars] == pytest.approx(expected, rel=1e-12)
        ticks = sorted(zip(ax.get_yticks(), (t.get_text() for t in ax.get_yticklabels())), reverse=True)
        assert [label for _, label in ticks] == [e["parameter"] for e in entries]  # the largest swing on top
        assert ax.get_xlim()[0] < 0 < ax.get_xlim()[1]
    k1a = next(e for e in tornado(rows, "peak_seat") if e["parameter"] == "K1A")
    fcd = next(e for e in tornado(rows, "peak_seat") if e["parameter"] == "FCD")
    assert (k1a["low_label"], k1a["high_label"]) == ("×0.5", "×1.5")
    assert (fcd["low_label"], fcd["high_label"]) == ("10 N", "40 N")  # absolute values, sorted


def test_grid_heat_maps_hold_the_study_rows_on_sorted_axes(figures, tmp_path):
    """Absolute values given out of order, one failing column: each cell is its
    case's metric, NaN where the case failed, the ticks the values in order."""
    from seatfmu.workflows.study import SENSITIVITY_METRICS, plot_grid, plot_problems

    base = presets.parameters("isri")
    rows = run_serial(grid(base, {"K1A": parse_values("6000,3000,-5", 0), "FCD": parse_values("40,20", 0)}))
    plot_grid(rows, tmp_path / "g.png", base)
    axes = [ax for ax in figures[0].axes if ax.images]
    assert len(axes) == len(SENSITIVITY_METRICS)
    for ax, m in zip(axes, SENSITIVITY_METRICS):
        cells = np.ma.filled(ax.images[0].get_array().astype(float), np.nan)
        assert [t.get_text() for t in ax.get_xticklabels()] == ["-5", "3000", "6000"]
        assert [t.get_text() for t in ax.get_yticklabels()] == ["20", "40"]
        for r in rows:
            k1a, fcd = r["params"]["K1A"], r["params"]["FCD"]
            cell = cells[[20, 40].index(fcd), [-5, 3000, 6000].index(k1a)]
            assert np.isnan(cell) if r["error"] else cell == r[m]
        assert np.isnan(cells[:, 0]).all() and not np.isnan(cells[:, 1:]).any()
    assert plot_problems(rows) == ["grid.png: 2 of 6 cases failed, shown as n/a"]


def test_grids_of_one_and_of_three_parameters(figures, tmp_path):
    from seatfmu.workflows.study import GRID_MAX_SLICES, plot_grid, plot_problems

    base = presets.parameters("isri")
    rows = run_serial(grid(base, {"FCD": parse_values("40,10,20", 0)}))
    plot_grid(rows, tmp_path / "g1.png", base)
    line = figures[0].axes[0].lines[0]
    assert list(line.get_xdata()) == [10, 20, 40]  # a monotonic axis
    by_fcd = {r["params"]["FCD"]: r["peak_seat"] for r in rows}
    assert list(line.get_ydata()) == [by_fcd[10], by_fcd[20], by_fcd[40]]
    rows = run_serial(grid(base, {"K1A": parse_values("x0.9,x1.1", base["K1A"]), "FCD": parse_values("x1", base["FCD"]),
                                  "ms": parse_values("x0.8,x1,x1.2", base["ms"]),
                                  "Kc": parse_values("x1,x2", base["Kc"])}))
    plot_grid(rows, tmp_path / "g3.png", base)
    assert sum(1 for ax in figures[1].axes if ax.images) == 4 * GRID_MAX_SLICES  # 6 combinations, the first 4 drawn
    assert plot_problems(rows) == ["grid.png: heat maps over K1A and FCD for the first 4 of 6 combinations of ms, Kc "
                                   "(every case is in study.csv)"]
    xticks = [t.get_text() for t in figures[1].axes[0].get_xticklabels()]
    assert xticks == ["4410\n×0.9", "5390\n×1.1"]  # factors: the value and its factor


def test_study_writes_the_plot_of_its_kind_and_lists_it(tmp_path):
    """A grid of absolute values writes grid.png; one at a time,
    sensitivity.png; a new result in the same directory leaves no plot of the
    old one behind; the manifest lists what is there."""
    import json

    from seatfmu.workflows.study import plot_problems, write_study

    base = presets.parameters("isri")
    rows = run_serial(grid(base, {"K1A": parse_values("3000,5000", 0), "C1A": parse_values("500,900", 0)}))
    write_study(rows, tmp_path, StudySettings(), base)
    manifest = json.loads((tmp_path / "manifest.json").read_text())["files"]
    assert "grid.png" in manifest and (tmp_path / "grid.png").stat().st_size > 10_000
    assert not (tmp_path / "sensitivity.png").exists() and "sensitivity.png" not in manifest
    _, rows = _oat_rows()
    write_study(rows, tmp_path, StudySettings(), base)
    manifest = json.loads((tmp_path / "manifest.json").read_text())["files"]
    assert {"sensitivity.png", "sensitivity.csv"} <= set(manifest) and "grid.png" not in manifest
    assert not (tmp_path / "grid.png").exists()
    assert plot_problems(rows) == ["sensitivity.png: ms n/a: all its cases failed"]
    bad = run_serial(one_at_a_time({**base, "ms": -1.0}, {"FCD": parse_values("10,30", 0)}))
    assert plot_problems(bad) == ["sensitivity.png: no tornado chart: the baseline case failed"]


def test_a_heat_map_of_constant_values_says_so(figures, tmp_path):
    """K1A of about 1 N/m and C1A of about 1 N.s/m (absolute values) are negligible
    in the model: the seat peak stays the same, drawn in one colour, and the title
    says the values are constant."""
    from seatfmu.workflows.study import plot_grid

    base = presets.parameters("isri")
    rows = run_serial(grid(base, {"K1A": parse_values("0.75,1.25", 0), "C1A": parse_values("0.5,1.5", 0)}))
    peaks = [r["peak_seat"] for r in rows]
    assert max(peaks) - min(peaks) < 1e-4 * max(peaks)
    plot_grid(rows, tmp_path / "g.png", base)
    ax = next(ax for ax in figures[0].axes if ax.images)
    assert "constant" in ax.get_title()
    lo, hi = ax.images[0].get_clim()
    assert lo < min(peaks) and max(peaks) < hi and (hi - lo) > 100 * (max(peaks) - min(peaks))
