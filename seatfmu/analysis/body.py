"""The seated body alone on a rigid seat: driving-point apparent mass and
seat-to-head transmissibility (STHT), from the linear model and checked by
FMU sine runs; and seated bodies scaled to a person's mass.

What is computed (``seatfmu body``, docs/body_models.md):

* **Apparent mass** ``M(f) = F / a_seat``, the force the seat surface exerts
  on the body over the seat surface's acceleration (complex; modulus in kg,
  phase in degrees).  The force is the body's rate of momentum,
  ``F = m0 a_body0 + sum_i m_i a_body_i`` (gravity is balanced at static
  equilibrium and does not enter).  ``M(0)`` is the body's total mass.
* **STHT** ``a_head / a_seat``, for a body that has a head mass: a body
  tree (``driver = 4``) whose *last* body mass is the head (the convention of
  the shipped files; ``head=`` chooses another).  The thesis's rigid, 1-DOF
  and 2-DOF drivers have no head mass (the 1-DOF's m1 is the whole upper body,
  the 2-DOF's m2 head and chest lumped), so their STHT is left out: NaN in
  the arrays, empty in ``body.csv``, null in ``body.json``.

Both are properties of the body alone: the ratio to the seat surface's own
acceleration (``a_seat``, the driver-seat interface point) removes whatever
carries the seat surface.  The runs use a rigid seat all the same
(:func:`rigid_seat`): the suspension locked by friction far above any force
of the run (the FMU then holds the travel exactly at zero), and the cushion
made rigid (a stiff, damped cushion; with a contact element a cushion far
stiffer and far more damped than the contact in series), so the seat surface
moves with the floor; ``seat_base_max_deviation`` reports how closely.

The linear model is ``seatfmu.analysis.linearized.harmonic_response`` (with
the suspension locked it is exactly linear); the FMU check runs each check
frequency as a sine of constant acceleration amplitude until steady and
takes the ratios of the fundamentals, as the laboratory sweep does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import UsageError
from ..fmu.parameters import code_name
from ..fmu.presets import SEATED_FRACTION
from ..lab import iso5982
from .reference import body_tree

__all__ = [
    "DEFAULT_FREQUENCIES_HZ", "CHECK_FREQUENCIES_HZ", "SEATED_FRACTION", "BodyResponse",
    "head_index", "total_mass", "rigid_seat", "linear_response", "fmu_response", "summary",
    "scale_body", "write_scaled", "write_body", "analyse", "summary_lines", "BodyError",
]

DEFAULT_FREQUENCIES_HZ = tuple(round(0.5 + 0.1 * i, 10) for i in range(196))  # 0.5-20 Hz by 0.1 Hz
CHECK_FREQUENCIES_HZ = (0.5, 1.0, 2.0, 3.0, 4.0, 4.5, 5.0, 6.0, 8.0, 10.0, 12.5, 16.0, 20.0)
ACCELERATION = 1.0  # m/s2: amplitude of the floor sine of the runs (the body is linear: any will do)

# The rigid seat of the runs (docs/body_models.md, "The rigid seat").
LOCKING_FRICTION = 1.0e6  # N: FCD, four orders above the run's largest force (~1e2 N at 1 m/s2)
RIGID_CUSHION_K = 1.0e9  # N/m
RIGID_CUSHION_C_WITH_CONTACT = 1.0e9  # N s/m: in series with the contact, far stiffer and more damped
RIGID_CUSHION_ZETA = 0.5  # without contact: m0 on the stiff cushion, damping ratio of that mode (~1.3 kHz)


class BodyError(UsageError, ValueError):
    """A body model or an option of its analysis that cannot be used (``key`` names the option)."""


def head_index(params: dict, head: int | None = None) -> int | None:
    """1-based body mass taken as the head: ``head`` if given (0: none), else
    the last body mass of a body tree; None for the thesis drivers (no head)."""
    tree = body_tree(params)
    n = len(tree.masses)
    if head is not None:
        if head == 0:
            return None
        if not 1 <= head <= n:
            raise BodyError(f"head = {head}: the body has {n} body masses above m0 (choose 1..{n}, or 0 for none)",
                            key="head", value=head)
        if code_name("driver", params["driver"]) != "body_tree":
            raise BodyError(f"head = {head}: only a body tree (driver = body_tree) has a head mass", key="head",
                            value=head)
        return head
    if code_name("driver", params["driver"]) == "body_tree" and n > 0:
        return n
    return None


def total_mass(params: dict) -> float:
    """m0 plus every body mass (kg)."""
    tree = body_tree(params)
    return tree.m0 + sum(tree.masses)


def rigid_seat(params: dict) -> dict:
    """``params`` with the seat made rigid: suspension locked by friction,
    cushion rigid (module docstring)."""
    from ..fmu import presets

    p = dict(presets.parameters(overrides=params), FCD=LOCKING_FRICTION, Kc=RIGID_CUSHION_K)
    if body_tree(p).contact_k > 0:
        p["Cc"] = RIGID_CUSHION_C_WITH_CONTACT
    else:
        p["Cc"] = 2.0 * RIGID_CUSHION_ZETA * math.sqrt(RIGID_CUSHION_K * p["m0"])
    return p


@dataclass
class BodyResponse:
    """Per frequency: complex apparent mass (kg) and STHT (NaN without a head),
    and the seat surface over the floor (how rigid the seat was)."""

    frequency_hz: np.ndarray
    apparent_mass: np.ndarray
    stht: np.ndarray
    seat_over_floor: np.ndarray
    total_mass_kg: float
    head: int | None
    method: str
    extra: dict = field(default_factory=dict)


def _ratios(f, base, body0, bodies, masses, m0, head):
    """Apparent mass and STHT from complex accelerations, over ``base``
    (the seat surface's, or the floor's: 1)."""
    force = m0 * body0 + (bodies @ np.asarray(masses) if len(masses) else 0.0)
    am = force / base
    stht = bodies[:, head - 1] / base if head else np.full(f.shape, np.nan + 0j)
    return am, stht


def linear_response(params: dict, frequencies_hz=DEFAULT_FREQUENCIES_HZ, head: int | None = None,
                    over: str = "seat") -> BodyResponse:
    """The body on the rigid seat by the linear model (linearized.harmonic_response;
    with the suspension locked the system is linear). ``over="seat"``: the
    ratios to the seat surface's acceleration, the body's own apparent mass
    and STHT; ``over="floor"``: to the floor's, as :func:`fmu_response`
    measures them."""
    if over not in ("seat", "floor"):
        raise ValueError(f"over must be 'seat' or 'floor', not {over!r}")
    from . import linearized

    p = rigid_seat(params)
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    h = head_index(p, head)
    w = 2 * np.pi * f
    res = linearized.harmonic_response(p, f, 2.0 * ACCELERATION / w**2)
    if not np.all(res.locked):
        raise RuntimeError("the rigid seat's suspension did not lock in the linear model")
    tree = body_tree(p)
    base = res.T_seat if over == "seat" else np.ones(f.shape)
    am, stht = _ratios(f, base, res.T_body0, res.T_body, tree.masses, tree.m0, h)
    return BodyResponse(f, am, stht, res.T_seat, total_mass(p), h, f"linear, over the {over}")


def _run_frequency(fmu, p: dict, f: float, outputs: tuple, samples_per_cycle: int = 200,
                   ramp_cycles: float = 3.0, min_cycles: int = 8, steady_tol: float = 1e-5,
                   max_cycles: int = 200) -> dict:
    """Steady fundamentals (complex, per unit floor acceleration as the FMU
    received it) of ``outputs`` under a floor sine of amplitude ACCELERATION."""
    from ..lab.excitation import sine_floor

    n = samples_per_cycle
    period = 1.0 / f
    dt = period / n
    pp = 2.0 * ACCELERATION / (2 * np.pi * f) ** 2
    ramp_s = ramp_cycles * period
    fmu.start(p, 0.0, 0.0, outputs)
    k = np.arange(n + 1)
    basis = np.exp(-2j * np.pi * k[1:] / n)
    gain = np.sinc(1.0 / n) ** 2  # the received piecewise-linear signal's fundamental over the samples'
    last, settled, locked = None, False, True
    for c in range(max_cycles):
        t = (c * n + k) * dt
        a = sine_floor(t, f, pp, ramp_s)[0]
        out = fmu.advance(t, a, np.diff(a) / dt)
        floor = 2.0 * np.mean(a[1:] * basis) * gain
        now = {name: 2.0 * np.mean(out[name] * basis) / floor for name in outputs if name != "travel"}
        locked &= bool(np.all(out["travel"] == 0.0))
        if c + 1 >= max(min_cycles, math.ceil(ramp_cycles) + 2) and last is not None:
            change = max(abs(now[n_] - last[n_]) / max(abs(now[n_]), 1e-12) for n_ in now)
            if change <= steady_tol:
                settled = True
                break
        last = now
    return {**now, "settled": settled, "locked": locked, "cycles": c + 1}


def fmu_response(params: dict, frequencies_hz=CHECK_FREQUENCIES_HZ, head: int | None = None,
                 fmu=None) -> BodyResponse:
    """The body on the rigid seat by FMU sine runs (one instance for all):
    apparent mass and STHT over the floor acceleration, to compare with
    ``linear_response(..., over="floor")``."""
    from ..fmu import SeatFMU

    p = rigid_seat(params)
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    h = head_index(p, head)
    tree = body_tree(p)
    n = len(tree.masses)
    outputs = ("a_seat", "a_body0", *[f"a_body{i}" for i in range(1, n + 1)], "travel")
    own = fmu is None
    fmu = fmu or SeatFMU(instance_name="body")
    try:
        rows = [_run_frequency(fmu, p, float(x), outputs) for x in f]
    finally:
        if own:
            fmu.close()
    seat = np.array([r["a_seat"] for r in rows])
    body0 = np.array([r["a_body0"] for r in rows])
    bodies = np.array([[r[f"a_body{i}"] for i in range(1, n + 1)] for r in rows]).reshape(f.size, n)
    # Over the floor's acceleration as the FMU received it: a_seat, sampled,
    # carries the sampling of the piecewise-linear input (its fundamental
    # from the samples is the samples', 1 + 8e-5 off the signal's).
    am, stht = _ratios(f, np.ones(f.shape), body0, bodies, tree.masses, tree.m0, h)
    extra = {"settled": [r["settled"] for r in rows], "locked": [r["locked"] for r in rows],
             "cycles": [r["cycles"] for r in rows]}
    return BodyResponse(f, am, stht, seat, total_mass(p), h, "fmu", extra)


def _iso_band(f):
    lo, hi = iso5982.VALID_HZ
    return (f >= lo - 1e-9) & (f <= hi + 1e-9)


def summary(lin: BodyResponse, comparison: list[dict] | None = None) -> dict:
    """The body.json figures: peaks on the frequency grid (no interpolation;
    ``apparent_mass_peak_hz`` null for a flat apparent mass, a rigid body);
    ``iso5982_max_deviation`` the largest |STHT| - |ISO 5982 target| in
    modulus (signed: the one of largest size) over the grid's 0.5-20 Hz."""
    f = lin.frequency_hz
    mod = np.abs(lin.apparent_mass)
    i = int(np.argmax(mod))
    out = {"total_mass_kg": lin.total_mass_kg, "apparent_mass_peak_kg": float(mod[i]),
           "apparent_mass_peak_hz": float(f[i]), "stht_peak": None, "stht_peak_hz": None,
           "iso5982_max_deviation": None, "iso5982_max_deviation_hz": None,
           "head_body_mass": lin.head,
           "seat_base_max_deviation": float(np.max(np.abs(lin.seat_over_floor - 1.0))),
           "stht_note": ("a_body%d / a_seat (body mass %d taken as the head)" % (lin.head, lin.head)) if lin.head
           else "left out: this body model has no head mass"}
    if np.ptp(mod) <= 1e-9 * mod.max():  # a rigid mass: flat, no peak
        out.update(apparent_mass_peak_hz=None, apparent_mass_note="flat: the body is one rigid mass")
    if lin.head:
        s = np.abs(lin.stht)
        j = int(np.argmax(s))
        band = _iso_band(f)
        dev = s[band] - iso5982.stht_modulus(f[band])
        k = int(np.argmax(np.abs(dev)))
        out.update(stht_peak=float(s[j]), stht_peak_hz=float(f[j]), iso5982_max_deviation=float(dev[k]),
                   iso5982_max_deviation_hz=float(f[band][k]))
    if comparison:
        out["fmu_check"] = check_figures(comparison)
    return out


def compare(lin: BodyResponse, fmu: BodyResponse) -> list[dict]:
    """Linear against FMU at the same frequencies, one row per frequency
    (differences in % of the FMU's modulus; degrees for the phases)."""
    if not np.array_equal(lin.frequency_hz, fmu.frequency_hz):
        raise ValueError("compare: the two responses must be at the same frequencies")
    rows = []
    for i, f in enumerate(lin.frequency_hz):
        row = {"frequency_hz": float(f),
               "apparent_mass_linear_kg": abs(lin.apparent_mass[i]), "apparent_mass_fmu_kg": abs(fmu.apparent_mass[i]),
               "apparent_mass_difference_pct": 100 * (abs(lin.apparent_mass[i]) / abs(fmu.apparent_mass[i]) - 1),
               "apparent_mass_phase_difference_deg": _phase_difference(lin.apparent_mass[i], fmu.apparent_mass[i]),
               "stht_linear": abs(lin.stht[i]), "stht_fmu": abs(fmu.stht[i]),
               "stht_difference_pct": 100 * (abs(lin.stht[i]) / abs(fmu.stht[i]) - 1),
               "stht_phase_difference_deg": _phase_difference(lin.stht[i], fmu.stht[i]),
               "suspension_locked": fmu.extra["locked"][i], "settled": fmu.extra["settled"][i]}
        rows.append(row)
    return rows


def _phase_difference(a: complex, b: complex) -> float:
    return float(np.degrees(np.angle(a / b))) if np.isfinite(a) and np.isfinite(b) else math.nan


def check_figures(rows: list[dict]) -> dict:
    """The FMU check's figures for body.json: the largest differences over the check frequencies."""
    def worst(key):
        v = [abs(r[key]) for r in rows if np.isfinite(r[key])]
        return max(v) if v else None

    return {"frequencies_hz": [r["frequency_hz"] for r in rows],
            "max_apparent_mass_difference_pct": worst("apparent_mass_difference_pct"),
            "max_apparent_mass_phase_difference_deg": worst("apparent_mass_phase_difference_deg"),
            "max_stht_difference_pct": worst("stht_difference_pct"),
            "max_stht_phase_difference_deg": worst("stht_phase_difference_deg"),
            "suspension_locked": all(r["suspension_locked"] for r in rows),
            "settled": all(r["settled"] for r in rows)}


# --------------------------------------------------------------------------
# Bodies scaled to a person's mass
# --------------------------------------------------------------------------
_MASSES = ("m0", "m1", "m2", *[f"body_mass_{i}" for i in range(1, 6)])
_STIFFNESSES = ("K1", "K2", "contact_k", *[f"body_k_{i}" for i in range(1, 6)])
_DAMPINGS = ("C1", "C2", "contact_c", *[f"body_c_{i}" for i in range(1, 6)])


def _driver_file(preset) -> dict:
    from ..fmu import presets

    params = presets.load(preset, "driver") if not isinstance(preset, dict) else dict(preset)
    if "driver" not in params:
        raise ValueError(f"{preset!r} does not set driver: not a body model")
    return params


def scale_body(preset, person_mass_kg: float, seated_fraction: float = SEATED_FRACTION) -> tuple[dict, float]:
    """A body model (a driver preset name, an .ssv path, or a driver file's
    parameters) scaled to a person of ``person_mass_kg``; returns the
    parameters and the factor ``r``.

    The rule: the model's total mass is the seated share of the person it
    stands for, ``seated_fraction`` of the person's mass (default 5/7, the
    thesis's share of the driver's weight the seat carries), so
    ``r = seated_fraction * person_mass_kg / total mass``; every mass, every
    stiffness and every damping of the body (contact element included, the
    seat's cushion not) is multiplied by ``r``.  The mass, stiffness and
    damping matrices all scale by ``r``: the natural frequencies, the
    damping ratios and the STHT are those of the model, the apparent mass is
    ``r`` times the model's.
    """
    if not (math.isfinite(person_mass_kg) and person_mass_kg > 0):
        raise ValueError(f"person mass {person_mass_kg!r} kg must be positive")
    if not 0 < seated_fraction <= 1:
        raise ValueError(f"seated_fraction {seated_fraction!r} must be in (0, 1]")
    params = _driver_file(preset)
    from ..fmu import presets

    r = seated_fraction * person_mass_kg / total_mass(presets.parameters(overrides=params))
    scaled = {k: (v * r if k in _MASSES + _STIFFNESSES + _DAMPINGS else v) for k, v in params.items()}
    return scaled, r


def _base_descriptions(preset) -> tuple[str, dict]:
    """A preset file's own description and its parameters' (their sources)."""
    if isinstance(preset, dict):
        return "", {}
    from lxml import etree

    from ..fmu import presets, ssv

    path = presets.available().get(str(preset), Path(str(preset)))
    root = etree.parse(str(path)).getroot()
    sources = {e.get("name"): e.get("description", "") for e in root.iter(f"{{{ssv.SSV}}}Parameter")}
    return root.get("description", ""), sources


def write_scaled(preset, person_mass_kg: float, path, seated_fraction: float = SEATED_FRACTION,
                 name: str | None = None) -> Path:
    """Write :func:`scale_body` as an SSP parameter file (``--driver path``)."""
    from ..fmu import ssv

    base = _driver_file(preset)
    scaled, r = scale_body(base, person_mass_kg, seated_fraction)
    base_text, base_sources = _base_descriptions(preset)
    label = Path(str(preset)).stem if not isinstance(preset, dict) else "body"
    seated = seated_fraction * person_mass_kg
    outside = "" if iso5982.VALID_MASS_KG[0] <= person_mass_kg <= iso5982.VALID_MASS_KG[1] else (
        f" {person_mass_kg:g} kg lies outside ISO 5982's {iso5982.VALID_MASS_KG[0]:g}-"
        f"{iso5982.VALID_MASS_KG[1]:g} kg.")
    description = (f"The {label} body scaled to a {person_mass_kg:g} kg person: its seated share "
                   f"{seated_fraction:.4g} x {person_mass_kg:g} = {seated:.4g} kg (the part of the weight the seat "
                   f"carries; the rest rests on the feet); every body mass, stiffness and damping times "
                   f"r = {r:.6g} (the model's own {seated / r:.4g} kg standing for a {person_mass_kg / r:.4g} kg "
                   f"person), which keeps the natural frequencies, damping ratios and STHT of {label}.{outside}"
                   + (f" Base model: {base_text}" if base_text else ""))
    sources = {}
    for k in scaled:
        origin = f"{label}: {base_sources[k]}" if base_sources.get(k) else f"as in {label}"
        sources[k] = (f"{origin}; times {r:.6g} (scaled to {person_mass_kg:g} kg)"
                      if k in _MASSES + _STIFFNESSES + _DAMPINGS else origin)
    return ssv.write(path, scaled, name or f"{label}_{person_mass_kg:g}kg", description, sources)


# --------------------------------------------------------------------------
# Writing the results, and the command
# --------------------------------------------------------------------------
CSV_COLUMNS = ("frequency_hz", "apparent_mass_kg", "apparent_mass_phase_deg", "stht", "stht_phase_deg",
               "iso5982_stht")


def rows(lin: BodyResponse) -> list[dict]:
    """body.csv's rows (STHT NaN, written empty, without a head)."""
    iso = iso5982.stht_modulus(lin.frequency_hz)
    band = _iso_band(lin.frequency_hz)
    return [{"frequency_hz": float(f), "apparent_mass_kg": float(abs(am)),
             "apparent_mass_phase_deg": float(np.degrees(np.angle(am))),
             "stht": float(abs(s)), "stht_phase_deg": float(np.degrees(np.angle(s))),
             "iso5982_stht": float(iso[i]) if band[i] else math.nan}
            for i, (f, am, s) in enumerate(zip(lin.frequency_hz, lin.apparent_mass, lin.stht))]


def plot_body(lin: BodyResponse, path, title: str = "", check: BodyResponse | None = None) -> Path:
    """Apparent mass (modulus, phase) and STHT with the ISO 5982 target; the
    FMU check's points if given."""
    from .. import report

    plt = report.pyplot()
    f = lin.frequency_hz
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
    ax = axes[0]
    ax.plot(f, np.abs(lin.apparent_mass), color="C0", label="|apparent mass|, linear")
    if check is not None:
        ax.plot(check.frequency_hz, np.abs(check.apparent_mass), "o", mfc="none", color="C0", label="FMU, sine runs")
    ax.axhline(lin.total_mass_kg, color="0.6", lw=0.8, ls="--", label=f"total mass {lin.total_mass_kg:.4g} kg")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("apparent mass (kg)")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ph = ax.twinx()
    phase = np.degrees(np.angle(lin.apparent_mass))
    ph.plot(f, phase, color="C1", lw=1, label="phase")
    ph.set_ylabel("apparent mass phase (deg)", color="C1")
    ph.set_ylim(min(-100.0, float(phase.min()) - 10.0), 10)
    lines = ax.get_legend_handles_labels()
    more = ph.get_legend_handles_labels()
    ax.legend(lines[0] + more[0], lines[1] + more[1], fontsize=8, loc="upper right")
    ax.set_title("driving-point apparent mass, rigid seat")
    ax = axes[1]
    band = _iso_band(f)
    ax.plot(f[band], iso5982.stht_modulus(f[band]), "k--", lw=1.2, label="ISO 5982:2001 target")
    if lin.head:
        ax.plot(f, np.abs(lin.stht), color="C0", label=f"STHT, linear (body mass {lin.head} = head)")
        if check is not None:
            ax.plot(check.frequency_hz, np.abs(check.stht), "o", mfc="none", color="C0", label="FMU, sine runs")
        ax.set_title("seat-to-head transmissibility")
    else:
        ax.set_title("seat-to-head transmissibility\n(left out: this model has no head mass)", fontsize=10)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("STHT |a_head / a_seat|")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return report.save_figure(fig, Path(path), title)


BODY_FILES = ("body.csv", "body.json", "body_fmu_check.csv", "body.png", "parameters.ssv")


def write_body(out_dir, lin: BodyResponse, comparison: list[dict] | None = None, check: BodyResponse | None = None,
               params: dict | None = None, title: str = "") -> dict:
    """body.csv, body.json, body.png (and body_fmu_check.csv, parameters.ssv),
    written whole or not at all (seatfmu.results.write)."""
    from .. import report, results

    def files(out: Path) -> dict:
        written = {"csv": report.write_csv(out / "body.csv", rows(lin), list(CSV_COLUMNS))}
        written["json"] = report.write_json(out / "body.json", {**summary(lin, comparison), "title": title})
        if comparison:
            written["check"] = report.write_csv(out / "body_fmu_check.csv", comparison)
        written["png"] = plot_body(lin, out / "body.png", title, check)
        if params is not None:
            written["parameters"] = report.write_parameters(out, params, "body")
        return written

    return results.write(out_dir, "body", files, known=BODY_FILES)


def analyse(params: dict, frequencies, head: int | None = None, check_frequencies=None):
    """The body on the rigid seat: its linear response over ``frequencies``
    and, at ``check_frequencies`` (None: none), FMU sine runs beside the
    linear model at the same points. Returns (linear, comparison, check)."""
    lin = linear_response(params, frequencies, head)
    if check_frequencies is None:
        return lin, None, None
    check = fmu_response(params, check_frequencies, head)
    return lin, compare(linear_response(params, check_frequencies, head, over="floor"), check), check


def summary_lines(data: dict) -> list[str]:
    peak = data["apparent_mass_peak_hz"]
    out = [f"total mass {data['total_mass_kg']:.4g} kg; apparent mass "
           + (f"peak {data['apparent_mass_peak_kg']:.4g} kg at {peak:g} Hz" if peak is not None
              else f"{data['apparent_mass_peak_kg']:.4g} kg at every frequency (one rigid mass)")]
    if data["stht_peak"] is None:
        out.append(f"STHT {data['stht_note']}")
    else:
        out.append(f"STHT peak {data['stht_peak']:.3f} at {data['stht_peak_hz']:g} Hz "
                   f"(ISO 5982 target: 1.50 at 4.5 Hz); largest deviation from the target "
                   f"{data['iso5982_max_deviation']:+.3f} at {data['iso5982_max_deviation_hz']:g} Hz")
    check = data.get("fmu_check")
    if check:
        stht = check["max_stht_difference_pct"]
        out.append(f"FMU check ({len(check['frequencies_hz'])} sine runs, rigid seat): apparent mass within "
                   f"{check['max_apparent_mass_difference_pct']:.2g} %"
                   + ("" if stht is None else f", STHT within {stht:.2g} %")
                   + ("" if check["suspension_locked"] else "; WARNING: the suspension slid")
                   + ("" if check["settled"] else "; WARNING: not every run settled"))
    out.append(f"seat surface over floor within {data['seat_base_max_deviation']:.1e} of 1 (rigid seat)")
    return out
