"""Frequency-domain analysis by local equivalent linearisation (MODEL.md section 8).

The thesis's method (Afework 1991, ch. 5): at each discrete frequency ``w`` every
nonlinear suspension element is replaced by a linear spring and damper that store
or dissipate the same energy per cycle of the harmonic relative motion
``x1 = X sin(w t)``; the resulting linear system is solved, and the relative
travel amplitude ``X`` it predicts is fed back into the coefficients until it
reproduces itself.

Units: SI throughout, frequencies in Hz at the interface (rad/s internally).

Equivalent coefficients (derivations; see also ``equivalent_coefficients``)
--------------------------------------------------------------------------
Shock absorber.  Axial velocity ``Vr = V cos(phi)``, ``phi = w t``, with
``V = w X sin(theta)``.  An equivalent viscous damper ``C`` dissipates
``E = pi C V^2 / w`` per cycle.  The bilinear force (bleed ``C1A`` up to
``Vs``, blow-off slope ``C1B`` above) is ``FD = C1A Vr - (C1A - C1B)(|Vr| - Vs)
sgn(Vr)`` where ``|Vr| > Vs``, so, with ``u = acos(Vs/V)`` (the phase at which
``|Vr|`` reaches ``Vs``) and the four symmetric quarter-cycles,

    E = (1/w) * int_0^{2 pi} FD(Vr) Vr dphi
      = (pi C1A V^2 - 4 (C1A - C1B) int_0^u (V^2 cos^2 phi - Vs V cos phi) dphi) / w
      = (pi C1A V^2 - (C1A - C1B) V^2 (2u - sin 2u)) / w

using ``Vs V sin u = V^2 cos u sin u``.  Hence

    C_sh = C1A + (C1B - C1A) (2u - sin 2u) / pi      (V > Vs),   C_sh = C1A (V <= Vs).

``u -> pi/2`` as ``V -> inf`` gives ``C1B``; the thesis's printed bracket
``(sin 2u - 2u)`` would give ``2 C1A - C1B`` (a misprint, MODEL.md section 8).
The vertical force is ``FD sin(theta)`` and the axial velocity is
``x1' sin(theta)``, so the vertical equivalent damping is ``C_sh sin^2(theta)``.
For the variable-angle (under-the-seat) mount we use the mid-ride angle
``theta`` throughout: the angle's variation with travel (and the mean force and
even harmonics it creates) is ignored by this linearisation.

Coulomb friction.  ``4 FCD X`` dissipated per cycle = ``pi C w X^2`` gives
``C_CD = 4 FCD / (pi w X)``; its force amplitude ``C_CD w X = 4 FCD / pi`` is
independent of ``X`` (the first harmonic of a square wave).  At ``X -> 0`` the
coefficient diverges: the suspension is locked.  The stiction ratio plays no part
in the linearisation (pure Coulomb friction); it only enters the diagnostic
``full_stick`` flag.

Spring with bump stops.  A conservative element dissipates nothing, so "the same
energy" is ambiguous; two definitions are offered (``spring_method``):

* ``"energy"`` (default, the thesis's formula of MODEL.md section 8): the
  equivalent spring stores the same potential energy at the extreme of the stroke,
  ``K_eq X^2 / 2 = int_0^X Fk dx``.  For asymmetric stops the two extremes store
  different energies; we equate the cycle-average of the two,
  ``K_eq X^2 = U(+X) + U(-X)``, so that, with ``b = beta / X``,

      K_eq = K1A                                              (X <= beta)
      K_eq = (E(K1B_ext) + E(K1B_comp)) / 2,
      E(KB) = KB + (K1A - KB) (2 b - b^2)                    (X > beta),

  which for ``K1B_ext = K1B_comp = K1B`` is exactly MODEL.md's
  ``(K1A - K1B) beta^2/X^2 + 2 (K1A - K1B)(X - beta) beta/X^2 + K1B``.

* ``"harmonic"`` (describing function, harmonic balance): the first Fourier sine
  coefficient ``K_eq X = (1/pi) int_0^{2 pi} Fk(X sin phi) sin phi dphi``.  The
  half cycle ``0 < phi < pi`` sees only the extension stop and the other half only
  the compression stop, so

      K_eq = (N(K1B_ext) + N(K1B_comp)) / 2,
      N(KB) = KB + (K1A - KB) (2/pi) (asin b + b sqrt(1 - b^2))  (X > beta).

  This does **not** reduce to MODEL.md's formula when symmetric (the two agree
  only for ``X <= beta`` and ``X -> inf``).

With asymmetric stops the spring force also has a mean (zeroth harmonic)
``F_mean = (K1B_ext - K1B_comp) X (2 sqrt(1 - b^2) - b (pi - 2 asin b)) / (2 pi)``
that would shift the suspension's mean position; a linear model about mid-ride
ignores it.  It is reported (``spring_mean_force``), not used.

Coordinates of the linear system
--------------------------------
Relative coordinates (MODEL.md section 2, the body tree of
``seatfmu.analysis.reference.body_tree``): ``q = [x1, xc, (xe), y_1..y_nb]``,
``x1 = z1 - z0`` the travel, ``xc`` the cushion deflection, ``xe`` the contact
deflection (only with a contact element, ``contact_k > 0``), ``y_i = z_i -
z_parent(i)`` each tree mass relative to its parent (``x3 = z3 - z2``, ``x4 =
z4 - z2`` for the thesis drivers).  Without a contact element ``xc = z2 - z1``;
with one, ``xc = zp - z1`` and ``xe = z2 - zp`` for the massless interface point
``zp``, which only enters through the cushion and the contact in series.  The
displacements of the masses ``[ms, m0, tree masses]`` relative to the floor are
``z - z0 = T q``.  Then ``M = T^T diag(m) T`` (singular along the massless
point, the dynamic stiffness below is not), the stiffness and damping matrices
are diagonal (``diag(K_eq, Kc, (contact_k), k_1..)``, ``diag(C_eq, Cc,
(contact_c), c_1..)``) and the floor enters as ``-T^T m a0`` with ``a0 = -w^2
Z0``:

    (-w^2 M + j w D + K) Q = w^2 Z0 T^T m.

The seat (the driver-seat interface) is ``x1 + xc`` in both cases.

Only the (0, 0) entry depends on ``X``.  Eliminating the other coordinates
(Schur complement) gives, per unit ``Z0``,
``Q1 = Fh / (A0 + K_eq + j w C_eq)`` where ``Fh`` is the force the suspension must
carry to hold ``x1 = 0`` (the *holding force*, locked system) and ``A0`` the
dynamic stiffness of the rest of the system across the suspension.  With the
friction term written as ``X * j w C_CD = j 4 FCD / pi`` the fixed point is the
scalar equation

    h(X) = | X (A0 + K_eq(X) + j w C_sh(X) sin^2 theta) + j 4 FCD / pi | = Z0 |Fh|.

Lock-up.  ``h(0) = 4 FCD / pi``: if ``Z0 |Fh| <= 4 FCD / pi`` there is no sliding
solution continuing from ``X = 0`` and the suspension is locked (``X = 0``, the
seat frame moves with the floor, suspension transmissibility exactly 1, seat
transmissibility that of the cushion on a rigid frame).  This is the
linearisation's own criterion; for a single mass it coincides with Den Hartog's
boundary of non-stop motion.  A true stick-slip model (the FMU) sticks through the
whole cycle only while ``|Fh| <= stiction_ratio * FCD`` and shows stick-slip in
between (flag ``full_stick``): its break-away happens somewhat earlier.

Solver.  The root of ``g(X) = Z0 |Fh| - h(X)`` is bracketed by a scan of ``g`` on
``X = 0`` and 120 logarithmically spaced points from ``1e-9 Z0`` to ``1e6 Z0``; the
largest root is taken (the branch an upward sweep follows for a hardening stop)
and refined by Illinois regula falsi, which keeps a bracket, so it cannot diverge
near lock-up where the plain fixed-point map is ill-conditioned.  Converged when the
fixed-point relative change ``|X_map(X) - X| / X = |g| / h <= tol`` (default
1e-10); ``converged`` is False (never silent) when no bracket exists (unbounded
response) or the iteration limit is reached.  ``multiple_solutions`` flags
frequencies where the scan found more than one fixed point (jump phenomena); when
the locked state exists it is kept (an upward sweep starts locked).

Random excitation
-----------------
``random_response`` offers two methods.

``method="bands"`` (the thesis's): each frequency band gets its own harmonic of
amplitude ``sqrt(2) * (band rms)`` and the harmonic coefficients above at that
amplitude, band by band.  Each band sees only its own tiny share of the motion,
so friction dominates and the answer depends on the band width.

``method="statistical"`` (default): Gaussian (stochastic) equivalent
linearisation.  The response is taken as a stationary zero-mean Gaussian
process; each nonlinear element ``F(y)`` of the travel ``y = x1`` or the travel
rate ``y = x1'`` is replaced by the coefficient ``c`` minimising the mean-square
error ``E[(F(y) - c y)^2]``, i.e. ``c = E[F(y) y] / sigma_y^2``.  For Gaussian
``y`` integration by parts (``y p(y) = -sigma^2 p'(y)``, Stein's lemma; Atalik
and Utku 1976) turns this into the expected slope ``c = E[dF/dy]`` (for a jump,
the density at the jump times its height).  ``x1`` and ``x1'`` of a stationary
process are uncorrelated (``E[x1 x1'] = d E[x1^2]/dt / 2 = 0``), hence
independent when Gaussian, so each element needs only its own standard
deviation: ``sigma_x`` of ``x1``, ``sigma_v`` of ``x1'``, and
``sigma_vr = sigma_v sin(theta)`` of the axial damper velocity.  With
``erf``/``erfc`` the Gaussian error functions:

* Coulomb friction ``FCD sgn(x1')``: slope ``2 FCD delta(x1')``, so
  ``c_fr = 2 FCD p(0) = sqrt(2/pi) FCD / sigma_v``
  (check: ``E[FCD |v|] / sigma_v^2 = FCD sqrt(2/pi) / sigma_v``);
* bilinear damper (slope ``C1A`` for ``|Vr| <= Vs``, ``C1B`` beyond):
  ``c_sh = C1B + (C1A - C1B) P(|Vr| <= Vs) = C1B + (C1A - C1B) erf(Vs / (sqrt(2) sigma_vr))``
  (axial), vertical ``c_sh sin^2(theta)``; ``C1A`` as ``sigma_vr -> 0``,
  ``C1B`` as ``sigma_vr -> inf``;
* spring with stops (slopes ``K1A`` inside, ``K1B_ext`` above ``beta``,
  ``K1B_comp`` below ``-beta``), ``b = beta / sigma_x``:
  ``k = K1A P(|x1| <= beta) + K1B_ext P(x1 > beta) + K1B_comp P(x1 < -beta)
  = K1A erf(b / sqrt 2) + (K1B_ext + K1B_comp) erfc(b / sqrt 2) / 2``.
  Unlike the harmonic case there is only one definition (``spring_method`` is
  not used).  With asymmetric stops the force has a mean
  ``E[Fk] = (K1B_ext - K1B_comp) (sigma_x phi(b) - beta Q(b))``
  (``phi`` the standard normal density, ``Q(b) = erfc(b / sqrt 2) / 2``), which
  would shift the mean ride position; it is reported
  (``gaussian_spring_mean_force``), not used: the model stays about mid-ride.

The coefficients are the same at all frequencies, so the linear system is one
transfer function ``H(f)`` (assembled as for the harmonic method,
``x1 / a0 = -Fh / (w^2 (A0 + k + j w c))``) and
``sigma_x^2 = sum |H|^2 P_k``, ``sigma_v^2 = sum w_k^2 |H|^2 P_k`` over the
band powers ``P_k``; the result does not depend on the band width beyond the
quadrature error of the grid.

Lock-up and friction.  Write ``a = sqrt(2/pi) FCD`` and ``Z = A0 + k + j w c_d``
(the suspension without friction; ``Im Z >= 0``, the system is passive).  For
fixed ``k``, ``c_d`` the friction consistency ``sigma_v = sigma_v(c_fr = a/sigma_v)``
reads ``r(sigma_v) = 1`` with

    r(s)^2 = sum_k W_k / (s^2 |Z_k|^2 / w_k^2 + a^2 + 2 a s Im(Z_k) / w_k),
    W_k = |Fh_k|^2 P_k / w_k^4,

strictly decreasing in ``s``.  ``sum W_k = sigma_F^2`` is the mean-square force
the suspension must carry to stay locked (``x1 = 0``).  Hence: if
``sigma_F <= a = sqrt(2/pi) FCD`` the only solution is the locked one
(``sigma_v = sigma_x = 0``, suspension transmissibility exactly 1, whatever
``k`` and ``c_d``); otherwise there is exactly one sliding solution, in
``(0, sigma_v without friction)``.  ``lock_ratio = sigma_F / a`` is reported.
(The locked state ``sigma_v = 0``, ``c_fr = inf`` is formally a fixed point as
well, but an unstable one when ``lock_ratio > 1``; the sliding one is taken.)

Iteration.  The fixed point in ``s = (sigma_x, sigma_v)`` is found by damped
fixed-point iteration ``s <- s + lambda (Phi(s) - s)`` where ``Phi`` evaluates
the spring and damper coefficients at ``s``, solves the scalar friction
consistency above exactly (Brent's method on the bracket just given) and
returns the new standard deviations.  Solving friction inside ``Phi`` rather
than iterating on it is what keeps the iteration robust as ``sigma_v -> 0``:
the plain map ``sigma_v -> sigma_v(a / sigma_v)`` has slope -> 1 at lock-up and
stalls.  Start: ``Phi`` of the small-motion coefficients ``(K1A, C1A)``;
``lambda`` = ``relaxation`` (default 0.7), halved whenever the residual grows.
Converged when ``max(|Phi(s) - s| / Phi(s)) <= tol`` (default 1e-10) for both
components; otherwise ``converged`` is False and a ``RuntimeWarning`` is issued
(also for an unbounded response, reported as NaN).  The PSDs and standard
deviations returned are ``Phi(s)`` at the last iterate ``s``: spring and damper
coefficients at ``s`` (within ``tol`` of the returned sigmas), the friction
coefficient exactly ``sqrt(2/pi) FCD / sigma_v`` of the returned ``sigma_v``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, fields

import numpy as np

from ..fmu.parameters import code_name
from ..lab.iso2631 import weighting_response
from ..lab.sweep import DEFAULT_VEHICLE_FREQUENCY_HZ
from .reference import body_tree, checked_parameters

__all__ = [
    "damper_equivalent",
    "spring_equivalent",
    "spring_mean_force",
    "friction_equivalent",
    "equivalent_coefficients",
    "holding_force",
    "harmonic_response",
    "harmonic_responses",
    "HarmonicResult",
    "random_response",
    "LinearRandomResponse",
    "harmonic_summary",
    "breakaway_frequency",
    "gaussian_damper_equivalent",
    "gaussian_spring_equivalent",
    "gaussian_spring_mean_force",
    "gaussian_friction_equivalent",
    "gaussian_coefficients",
    "RANDOM_METHODS",
]

SPRING_METHODS = ("energy", "harmonic")
PSI = math.sqrt(2.0)  # amplitude of a sine with the rms of the band: A = sqrt(2) * rms

_N_SCAN = 120
_SCAN_DECADES = (-9.0, 6.0)


# --------------------------------------------------------------------------
# Equivalent coefficients of the suspension elements
# --------------------------------------------------------------------------
def damper_equivalent(C1A: float, C1B: float, Vs: float, V) -> np.ndarray:
    """Equivalent viscous coefficient (N s/m, axial) of the bilinear damper.

    ``V`` is the axial velocity amplitude (m/s, >= 0), array-like.  Equal energy
    per cycle: ``C1A`` for ``V <= Vs``, else
    ``C1A + (C1B - C1A)(2u - sin 2u)/pi`` with ``u = acos(Vs/V)``.
    """
    V = np.abs(np.asarray(V, dtype=float))
    with np.errstate(divide="ignore", invalid="ignore"):
        # cos u = Vs / V above Vs, else 1 (0/0 and NaN: fmin takes the 1); the
        # linearisation's root scan calls this on every grid point, so no
        # np.where and one transcendental: sin 2u = 2 cos u sqrt(1 - cos^2 u)
        ratio = np.fmin(Vs / np.maximum(V, Vs), 1.0)
    u = np.arccos(ratio)
    return C1A + (C1B - C1A) * (2.0 * u - 2.0 * ratio * np.sqrt(1.0 - ratio * ratio)) / math.pi


def _stop_factor(b: np.ndarray, method: str) -> np.ndarray:
    """Weight of K1A in K_eq = KB + (K1A - KB) * factor(b), b = beta/X (1 inside)."""
    b = np.clip(b, 0.0, 1.0)
    if method == "energy":
        return 2.0 * b - b * b
    if method == "harmonic":
        return (2.0 / math.pi) * (np.arcsin(b) + b * np.sqrt(1.0 - b * b))
    raise ValueError(f"spring_method must be one of {SPRING_METHODS}, not {method!r}")


def spring_equivalent(K1A, K1B_ext, K1B_comp, beta, X, method: str = "energy") -> np.ndarray:
    """Equivalent stiffness (N/m) of the spring with bump stops at amplitude ``X``.

    ``method="energy"``: equal peak potential energy, cycle-averaged over the two
    extremes (MODEL.md's formula when the stops are symmetric).
    ``method="harmonic"``: first Fourier sine coefficient (describing function).
    Both are the mean of the symmetric-stop values for ``K1B_ext`` and ``K1B_comp``.
    """
    X = np.abs(np.asarray(X, dtype=float))
    with np.errstate(divide="ignore", invalid="ignore"):
        b = np.fmin(beta / X, 1.0)  # 1 inside the stops and at X = 0
    fac = _stop_factor(b, method)
    k_ext = K1B_ext + (K1A - K1B_ext) * fac
    k_comp = K1B_comp + (K1A - K1B_comp) * fac
    return np.where(X <= beta, np.asarray(K1A, dtype=float), 0.5 * (k_ext + k_comp))


def spring_mean_force(K1A, K1B_ext, K1B_comp, beta, X) -> np.ndarray:
    """Mean (zeroth-harmonic) spring force (N) over ``x1 = X sin(wt)``.

    Non-zero only with asymmetric stops and ``X > beta``; positive = pushes up.
    The linear model ignores it (it would shift the mean ride position).
    """
    X = np.abs(np.asarray(X, dtype=float))
    with np.errstate(divide="ignore"):
        b = np.clip(np.where(X > 0, beta / np.where(X > 0, X, 1.0), np.inf), 0.0, 1.0)
    G = 2.0 * np.sqrt(1.0 - b * b) - b * (math.pi - 2.0 * np.arcsin(b))
    return np.where(X > beta, (K1B_ext - K1B_comp) * X * G / (2.0 * math.pi), 0.0)


def friction_equivalent(FCD, X, omega) -> np.ndarray:
    """Equivalent viscous coefficient (N s/m) of Coulomb friction: 4 FCD/(pi w X).

    Infinite at ``X = 0`` when ``FCD > 0`` (locked); 0 when ``FCD = 0``.
    """
    X = np.abs(np.asarray(X, dtype=float))
    omega = np.asarray(omega, dtype=float)
    X, omega = np.broadcast_arrays(X, omega)
    FCD = np.asarray(FCD, dtype=float)  # one value, or one per element (a batch of parameter sets)
    if FCD.ndim == 0 and FCD == 0:
        return np.zeros(X.shape)
    with np.errstate(divide="ignore"):
        out = np.where(X * omega > 0, 4.0 * FCD / (math.pi * np.where(X * omega > 0, omega * X, 1.0)), np.inf)
    return np.where(FCD == 0, 0.0, out) if FCD.ndim else out


def _theta(params: dict) -> float:
    """Damper angle used by the linearisation: the (mid-ride) ``theta``.

    For ``damper_mount = variable_angle`` the angle really varies as
    ``atan((MH + x1)/HD)``; the linearisation uses its mid-ride value.
    """
    mount = code_name("damper_mount", params.get("damper_mount", "fixed_angle"))
    if mount not in ("fixed_angle", "variable_angle"):
        raise ValueError(f"damper_mount must be fixed_angle or variable_angle, not {mount!r}")
    return float(params["theta"])


def equivalent_coefficients(params: dict, X, omega, spring_method: str = "energy") -> dict:
    """Local equivalent vertical stiffness and damping of the suspension.

    Parameters
    ----------
    params : dict
        Full parameter set (``presets.parameters``).
    X : array_like
        Relative travel amplitude ``|x1|`` (m).
    omega : array_like
        Angular frequency (rad/s); broadcast against ``X``.
    spring_method : {"energy", "harmonic"}
        Definition of the stop-spring equivalent (module docstring).

    Returns
    -------
    dict of arrays (broadcast shape):
        ``V`` axial damper velocity amplitude (m/s); ``theta`` (rad, mid-ride);
        ``C_sh`` axial equivalent damper (N s/m); ``C_damper`` its vertical
        contribution ``C_sh sin^2 theta``; ``C_friction`` = 4 FCD/(pi w X)
        (inf at X = 0 with friction: locked); ``C_eq`` = ``C_damper +
        C_friction``; ``K_eq`` (N/m); ``friction_force`` = 4 FCD/pi, the
        amplitude of the linearised friction force; ``spring_mean_force`` (N,
        ignored by the linear model); ``locked`` (X = 0 with friction).
    """
    X = np.abs(np.asarray(X, dtype=float))
    omega = np.asarray(omega, dtype=float)
    X, omega = np.broadcast_arrays(X, omega)
    th = _theta(params)
    s = math.sin(th)
    V = omega * X * s
    C_sh = damper_equivalent(params["C1A"], params["C1B"], params["Vs"], V)
    C_fr = friction_equivalent(params["FCD"], X, omega)
    K_eq = spring_equivalent(params["K1A"], params["K1B_ext"], params["K1B_comp"], params["beta"], X, spring_method)
    return {
        "X": X,
        "omega": omega,
        "V": V,
        **_suspension_coefficients(th, C_sh, C_fr, K_eq),
        "friction_force": 4.0 * params["FCD"] / math.pi,
        "spring_mean_force": spring_mean_force(
            params["K1A"], params["K1B_ext"], params["K1B_comp"], params["beta"], X
        ),
        "locked": (X == 0) & (params["FCD"] > 0),
    }


def _suspension_coefficients(theta, C_sh, C_friction, K_eq) -> dict:
    """The linearised suspension's coefficients, as both methods report them:
    the damper's axial rate, its vertical share, friction, their sum, spring."""
    s = math.sin(theta)
    C_damper = C_sh * s * s
    return {"theta": theta, "C_sh": C_sh, "C_damper": C_damper, "C_friction": C_friction,
            "C_eq": C_damper + C_friction, "K_eq": K_eq}


# --------------------------------------------------------------------------
# Gaussian (statistical) equivalent coefficients (module docstring, "Random
# excitation"): c = E[F(y) y] / sigma^2 = E[dF/dy] for zero-mean Gaussian y
# --------------------------------------------------------------------------
_SQRT2 = math.sqrt(2.0)
_SQRT_2_OVER_PI = math.sqrt(2.0 / math.pi)


def gaussian_damper_equivalent(C1A: float, C1B: float, Vs: float, sigma_vr) -> np.ndarray:
    """Gaussian equivalent (axial, N s/m) of the bilinear damper.

    ``C1B + (C1A - C1B) erf(Vs / (sqrt(2) sigma_vr))``, the expected slope for a
    zero-mean Gaussian axial velocity of standard deviation ``sigma_vr`` (m/s);
    ``C1A`` at ``sigma_vr = 0``.
    """
    from scipy.special import erf

    s = np.abs(np.asarray(sigma_vr, dtype=float))
    with np.errstate(divide="ignore"):
        z = np.where(s > 0, Vs / (_SQRT2 * np.where(s > 0, s, 1.0)), np.inf)
    return C1B + (C1A - C1B) * erf(z)


def gaussian_spring_equivalent(K1A, K1B_ext, K1B_comp, beta, sigma_x) -> np.ndarray:
    """Gaussian equivalent stiffness (N/m) of the spring with stops.

    ``K1A P(|x| <= beta) + K1B_ext P(x > beta) + K1B_comp P(x < -beta)`` for
    zero-mean Gaussian travel of standard deviation ``sigma_x`` (m); ``K1A`` at 0.
    """
    from scipy.special import erf, erfc

    s = np.abs(np.asarray(sigma_x, dtype=float))
    with np.errstate(divide="ignore"):
        z = np.where(s > 0, beta / (_SQRT2 * np.where(s > 0, s, 1.0)), np.inf)
    return K1A * erf(z) + 0.5 * (K1B_ext + K1B_comp) * erfc(z)


def gaussian_spring_mean_force(K1A, K1B_ext, K1B_comp, beta, sigma_x) -> np.ndarray:
    """Mean spring force (N) ``E[Fk(x)]`` for zero-mean Gaussian travel.

    ``(K1B_ext - K1B_comp) (sigma_x phi(b) - beta Q(b))``, ``b = beta / sigma_x``;
    zero for symmetric stops.  Ignored by the linear model (reported only).
    """
    from scipy.special import erfc

    s = np.abs(np.asarray(sigma_x, dtype=float))
    with np.errstate(divide="ignore", invalid="ignore"):
        b = np.where(s > 0, beta / np.where(s > 0, s, 1.0), np.inf)
        g = s * np.exp(-0.5 * b * b) / math.sqrt(2 * math.pi) - beta * 0.5 * erfc(b / _SQRT2)
    return (K1B_ext - K1B_comp) * np.where(s > 0, g, 0.0)


def gaussian_friction_equivalent(FCD, sigma_v) -> np.ndarray:
    """Gaussian equivalent viscous coefficient (N s/m) of Coulomb friction.

    ``sqrt(2/pi) FCD / sigma_v``; inf at ``sigma_v = 0`` with friction (locked),
    0 without.
    """
    s = np.abs(np.asarray(sigma_v, dtype=float))
    if FCD == 0:
        return np.zeros(s.shape)
    with np.errstate(divide="ignore"):
        return np.where(s > 0, _SQRT_2_OVER_PI * FCD / np.where(s > 0, s, 1.0), np.inf)


def gaussian_coefficients(params: dict, sigma_x, sigma_v) -> dict:
    """Gaussian equivalent vertical stiffness and damping of the suspension.

    ``sigma_x`` (m) and ``sigma_v`` (m/s): standard deviations of the travel
    ``x1`` and of its rate ``x1'`` (broadcast).  Returns a dict with ``sigma_vr``
    (= sigma_v sin theta, axial damper velocity), ``theta``, ``C_sh`` (axial),
    ``C_damper`` (= C_sh sin^2 theta), ``C_friction``, ``C_eq``, ``K_eq``,
    ``spring_mean_force`` and ``locked`` (sigma_v = 0 with friction).
    """
    sx = np.abs(np.asarray(sigma_x, dtype=float))
    sv = np.abs(np.asarray(sigma_v, dtype=float))
    sx, sv = np.broadcast_arrays(sx, sv)
    th = _theta(params)
    s = math.sin(th)
    svr = sv * s
    C_sh = gaussian_damper_equivalent(params["C1A"], params["C1B"], params["Vs"], svr)
    C_fr = gaussian_friction_equivalent(params["FCD"], sv)
    K_eq = gaussian_spring_equivalent(params["K1A"], params["K1B_ext"], params["K1B_comp"], params["beta"], sx)
    return {
        "sigma_x": sx,
        "sigma_v": sv,
        "sigma_vr": svr,
        **_suspension_coefficients(th, C_sh, C_fr, K_eq),
        "spring_mean_force": gaussian_spring_mean_force(
            params["K1A"], params["K1B_ext"], params["K1B_comp"], params["beta"], sx
        ),
        "locked": (sv == 0) & (params["FCD"] > 0),
    }


# --------------------------------------------------------------------------
# Linear system in relative coordinates
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class _System:
    """The linear system in relative coordinates (module docstring).

    ``q = [x1, xc, (xe), y_1..y_nb]``: travel, cushion deflection, contact
    deflection (with a contact element only) and each tree mass relative to
    its parent; ``M = T^T diag(m) T``; ``k``, ``c`` the diagonal stiffness
    and damping (entry 0, the suspension, left 0: it depends on X).
    """

    M: np.ndarray
    F: np.ndarray  # T^T m: generalised inertia load per unit floor acceleration (with minus sign)
    k: np.ndarray
    c: np.ndarray
    parents: tuple  # of each tree mass: 0 = m0, else 1-based
    contact: bool
    first_body: int  # index in q of the first tree mass


def _system(params: dict) -> _System:
    tree = body_tree(params)
    contact = tree.contact_k > 0
    m = np.array((params["ms"], tree.m0) + tree.masses, dtype=float)
    if np.any(m <= 0):
        raise ValueError("masses must be positive")
    k = [0.0, params["Kc"]] + ([tree.contact_k] if contact else []) + list(tree.k)
    c = [0.0, params["Cc"]] + ([tree.contact_c] if contact else []) + list(tree.c)
    first = 3 if contact else 2
    # rows: ms, m0, tree masses relative to the floor; columns: q
    T = np.zeros((m.size, len(k)))
    T[0, 0] = 1.0  # ms: x1
    T[1, :first] = 1.0  # m0: x1 + xc (+ xe)
    for i, parent in enumerate(tree.parents):  # tree mass i: its parent + y_i
        T[2 + i] = T[1 + parent]
        T[2 + i, first + i] = 1.0
    M = T.T @ np.diag(m) @ T
    return _System(M, T.T @ m, np.array(k), np.array(c), tree.parents, contact, first)


def _reduced(params: dict, omega: np.ndarray):
    """Per frequency: holding force Fh and dynamic stiffness A0 (per unit Z0),
    the locked response Q_r^L and the coupling G = A_rr^{-1} c, and the system."""
    sy = _system(params)
    Fh, A0, QL, G = _reduced_systems([sy], omega)
    return Fh[0], A0[0], QL[0], G[0], sy


def _reduced_systems(systems: list, omega: np.ndarray):
    """:func:`_reduced` of several systems of one shape at once (arrays (set,
    frequency, ...)): one batched solve for every set and frequency."""
    M = np.stack([sy.M for sy in systems])[:, None]  # (S, 1, n, n)
    F = np.stack([sy.F for sy in systems])[:, None]  # (S, 1, n)
    n = M.shape[-1]
    eye = np.eye(n)
    K = np.stack([sy.k for sy in systems])[:, None, :, None] * eye  # diag(k), (S, 1, n, n)
    D = np.stack([sy.c for sy in systems])[:, None, :, None] * eye
    w = omega[None, :, None, None]
    A = -(w**2) * M + 1j * w * D + K  # (S, nf, n, n)
    Arr = A[..., 1:, 1:]
    col = A[..., 1:, 0]  # coupling of x1 into the other rows (= row by symmetry)
    rhs = (omega**2)[None, :, None] * F[..., 1:]
    sol = np.linalg.solve(Arr, np.stack([rhs, col], axis=-1))  # (S, nf, n-1, 2)
    QL, G = sol[..., 0], sol[..., 1]
    Fh = (omega**2)[None, :] * F[..., 0] - np.einsum("sfi,sfi->sf", A[..., 0, 1:], QL)
    A0 = A[..., 0, 0] - np.einsum("sfi,sfi->sf", A[..., 0, 1:], G)
    return Fh, A0, QL, G


def _transmissibilities(sy: _System, Q1: np.ndarray, Qr: np.ndarray):
    """Suspension, seat (the driver-seat interface), m0 and tree-mass
    transmissibilities from the travel Q1 and the other coordinates Qr."""
    T_susp = 1.0 + Q1
    T_seat = T_susp + Qr[:, 0]  # zp = z1 + xc: m0 itself without a contact element
    T_body0 = T_seat + Qr[:, 1] if sy.contact else T_seat
    cols = []
    for i, parent in enumerate(sy.parents):
        cols.append((T_body0 if parent == 0 else cols[parent - 1]) + Qr[:, sy.first_body - 1 + i])
    T_body = np.stack(cols, axis=1) if cols else np.zeros((Q1.size, 0), dtype=complex)
    return T_susp, T_seat, T_body0, T_body


def _holding_force(params: dict, frequencies_hz, amplitude_pp) -> np.ndarray:
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    Z0 = np.broadcast_to(np.asarray(amplitude_pp, dtype=float) / 2.0, f.shape)
    Fh = _reduced(params, 2 * np.pi * f)[0]
    return Z0 * np.abs(Fh)


def holding_force(params: dict, frequencies_hz, amplitude_pp) -> np.ndarray:
    """Amplitude (N) of the force the suspension must carry to stay locked
    (``x1 = 0``) under a floor sine of peak-to-peak ``amplitude_pp`` (m)."""
    return _holding_force(checked_parameters(params), frequencies_hz, amplitude_pp)


@dataclass
class HarmonicResult:
    """Steady-state harmonic response of the linearised model (arrays per frequency).

    ``T_suspension = z1''/z0''``, ``T_seat`` the driver-seat interface's
    ``zp''/z0''`` (m0's ``z2''/z0''`` without a contact element), ``T_body0``
    m0's, ``T_body`` (n_freq, n_body) each tree mass's (``z3'', z4''`` = m1, m2
    for the thesis drivers; empty for the rigid driver), all complex.  ``X`` is
    the travel amplitude (m), ``travel`` the complex ``x1`` per unit ``Z0``;
    ``cushion_deflection`` and ``contact_deflection`` are amplitudes (m, the
    latter 0 without a contact element).
    ``holding_force`` (N) is what the suspension must carry to stay locked and
    ``breakaway_force`` = 4 FCD/pi what the linearised friction can carry.
    """

    frequency_hz: np.ndarray
    omega: np.ndarray
    Z0: np.ndarray
    T_suspension: np.ndarray
    T_seat: np.ndarray
    T_body: np.ndarray
    T_body0: np.ndarray
    T_suspension_abs: np.ndarray
    T_seat_abs: np.ndarray
    X: np.ndarray
    travel: np.ndarray
    cushion_deflection: np.ndarray
    contact_deflection: np.ndarray
    K_eq: np.ndarray
    C_damper: np.ndarray
    C_friction: np.ndarray
    iterations: np.ndarray
    converged: np.ndarray
    locked: np.ndarray
    full_stick: np.ndarray
    multiple_solutions: np.ndarray
    holding_force: np.ndarray
    breakaway_force: float
    spring_method: str
    params: dict = field(repr=False)

    def __getitem__(self, key):
        return getattr(self, key)

    def keys(self):
        return [f.name for f in fields(self)]

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.keys()}


def _solve(params, omega, Z0, spring_method="energy", tol=1e-10, max_iter=200):
    return _solve_sets([params], omega, Z0, spring_method, tol, max_iter)[0]


# the suspension's parameters the fixed point needs, one value per row of a batch
_ROW_PARAMETERS = ("FCD", "K1A", "K1B_ext", "K1B_comp", "beta", "C1A", "C1B", "Vs")


def _structure(params: dict):
    """What must be alike for parameter sets to be solved in one batch: the
    linear system's shape (body tree and contact element)."""
    tree = body_tree(params)
    return tree.parents, tree.contact_k > 0


def _solve_sets(param_sets: list, omega, Z0, spring_method="energy", tol=1e-10, max_iter=200) -> list:
    """:func:`_solve` for several checked parameter sets at the same
    frequencies and amplitudes: every set and frequency one row of one
    vectorised scan and root search (sets of different structure in a batch
    each). Row by row the same arithmetic as one set alone."""
    omega = np.asarray(omega, dtype=float)
    Z0 = np.broadcast_to(np.asarray(Z0, dtype=float), omega.shape).astype(float)
    if np.any(omega <= 0) or np.any(Z0 <= 0):
        raise ValueError("frequencies and amplitudes must be positive")
    if spring_method not in SPRING_METHODS:
        raise ValueError(f"spring_method must be one of {SPRING_METHODS}, not {spring_method!r}")
    for params in param_sets:
        if float(params["FCD"]) < 0:
            raise ValueError("FCD must be >= 0")
    groups: dict = {}
    for i, params in enumerate(param_sets):
        groups.setdefault(_structure(params), []).append(i)
    out = [None] * len(param_sets)
    for members in groups.values():
        for i, res in zip(members, _solve_group([param_sets[i] for i in members], omega, Z0, spring_method, tol,
                                                max_iter)):
            out[i] = res
    return out


def _solve_group(param_sets: list, omega, Z0, spring_method, tol, max_iter) -> list:
    systems = [_system(p) for p in param_sets]
    Fh_s, A0_s, QL_s, G_s = _reduced_systems(systems, omega)
    S, nf = len(param_sets), omega.size
    # one row per set and frequency
    rows_of = lambda a: np.reshape(a, (S * nf,) + np.shape(a)[2:])  # noqa: E731
    Fh, A0 = rows_of(Fh_s), rows_of(A0_s)
    W = np.tile(omega, S)
    Z = np.tile(Z0, S)
    P = {k: np.repeat([float(p[k]) for p in param_sets], nf) for k in _ROW_PARAMETERS}
    sn = np.repeat([math.sin(_theta(p)) for p in param_sets], nf)
    target = Z * np.abs(Fh)
    Ffr = 4.0 * P["FCD"] / math.pi

    def h(X, sel):
        """|X (A0 + K_eq + j w C_sh sin^2) + j 4 FCD / pi| of rows ``sel`` (X broadcast against them)."""
        q = {k: v[sel] for k, v in P.items()}
        w, s_, a0, ffr = W[sel], sn[sel], A0[sel], Ffr[sel]
        if X.ndim == 2:
            q = {k: v[:, None] for k, v in q.items()}
            w, s_, a0, ffr = w[:, None], s_[:, None], a0[:, None], ffr[:, None]
        K = spring_equivalent(q["K1A"], q["K1B_ext"], q["K1B_comp"], q["beta"], X, spring_method)
        Cd = damper_equivalent(q["C1A"], q["C1B"], q["Vs"], w * X * s_) * s_**2
        return np.abs(X * (a0 + K + 1j * w * Cd) + 1j * ffr)

    n = S * nf
    everything = np.arange(n)
    # --- scan for brackets
    grid = np.concatenate([[0.0], np.logspace(*_SCAN_DECADES, _N_SCAN)])
    Xg = Z[:, None] * grid[None, :]
    gg = target[:, None] - h(Xg, everything)
    sg = np.where(gg > 0, 1, -1)  # a zero counts as negative: bracket ends on it
    change = sg[:, :-1] * sg[:, 1:] < 0
    exact = gg == 0
    n_roots = change.sum(axis=1) + exact[:, 1:].sum(axis=1)
    locked = (P["FCD"] > 0) & (gg[:, 0] <= 0)
    bounded = gg[:, -1] < 0
    multiple = np.where(locked, n_roots >= 1, n_roots >= 2)
    # largest root: last sign change
    idx = np.where(change.any(axis=1), change.shape[1] - 1 - np.argmax(change[:, ::-1], axis=1), -1)
    active = (~locked) & bounded & (idx >= 0)
    X = np.zeros(n)
    iters = np.zeros(n, dtype=int)
    converged = locked.copy()
    rows = np.nonzero(active)[0]
    if rows.size:
        a = Xg[rows, idx[rows]]
        b = Xg[rows, idx[rows] + 1]
        ga = gg[rows, idx[rows]]
        gb = gg[rows, idx[rows] + 1]
        side = np.zeros(rows.size, dtype=int)
        x = 0.5 * (a + b)
        done = np.zeros(rows.size, dtype=bool)
        it = np.zeros(rows.size, dtype=int)
        t_r = target[rows]
        for _ in range(max_iter):
            act = np.nonzero(~done)[0]
            if not act.size:
                break
            aa, bb, fa, fb = a[act], b[act], ga[act], gb[act]
            xn = (aa * fb - bb * fa) / (fb - fa)
            bad = ~((xn > aa) & (xn < bb))
            xn = np.where(bad, 0.5 * (aa + bb), xn)
            hx = h(xn, rows[act])
            gx = t_r[act] - hx
            it[act] += 1
            x[act] = xn
            conv = np.abs(gx) <= tol * hx
            conv |= (bb - aa) <= 1e-15 * bb  # bracket at round-off
            # Illinois update: keep a bracket [a, b] with g(a) > 0 > g(b)
            pos = gx > 0
            sd = side[act]
            na, nb, nfa, nfb = aa.copy(), bb.copy(), fa.copy(), fb.copy()
            na[pos], nfa[pos] = xn[pos], gx[pos]
            nfb[pos & (sd == 1)] *= 0.5
            neg = ~pos
            nb[neg], nfb[neg] = xn[neg], gx[neg]
            nfa[neg & (sd == -1)] *= 0.5
            sd = np.where(pos, 1, -1)
            a[act], b[act], ga[act], gb[act], side[act] = na, nb, nfa, nfb, sd
            done[act] = conv
        X[rows] = x
        iters[rows] = it
        converged[rows] = done
    if (~locked & ~active).any():  # no bracket: response unbounded, report
        bad = ~locked & ~active
        X[bad] = np.nan
        converged[bad] = False
    # --- response at the solution
    Xs = np.nan_to_num(X)
    K_eq = spring_equivalent(P["K1A"], P["K1B_ext"], P["K1B_comp"], P["beta"], Xs, spring_method)
    C_damper = damper_equivalent(P["C1A"], P["C1B"], P["Vs"], W * Xs * sn) * sn * sn
    C_friction = friction_equivalent(P["FCD"], Xs, W)
    with np.errstate(invalid="ignore", divide="ignore"):
        s_dyn = K_eq + 1j * W * (C_damper + np.where(locked, 0.0, C_friction))
        Q1 = np.where(locked, 0.0, Fh / (A0 + s_dyn))
    Q1 = np.where(np.isnan(X), np.nan, Q1)
    out = []
    for k, (params, sy) in enumerate(zip(param_sets, systems)):
        r = slice(k * nf, (k + 1) * nf)
        q1 = Q1[r]
        Qr = QL_s[k] - G_s[k] * q1[:, None]
        T_susp, T_seat, T_body0, T_body = _transmissibilities(sy, q1, Qr)
        stiction = float(params.get("stiction_ratio", 1.0))
        FCD = float(params["FCD"])
        out.append(HarmonicResult(
            frequency_hz=omega / (2 * np.pi),
            omega=omega,
            Z0=Z0,
            T_suspension=T_susp,
            T_seat=T_seat,
            T_body=T_body,
            T_body0=T_body0,
            T_suspension_abs=np.abs(T_susp),
            T_seat_abs=np.abs(T_seat),
            X=X[r],
            travel=q1,
            cushion_deflection=np.abs(Qr[:, 0]) * Z0,
            contact_deflection=np.abs(Qr[:, 1]) * Z0 if sy.contact else np.zeros(omega.shape),
            K_eq=K_eq[r],
            C_damper=C_damper[r],
            C_friction=C_friction[r],
            iterations=iters[r],
            converged=converged[r],
            locked=locked[r],
            full_stick=(FCD > 0) & (target[r] <= stiction * FCD),
            multiple_solutions=multiple[r],
            holding_force=target[r],
            breakaway_force=4.0 * FCD / math.pi,
            spring_method=spring_method,
            params=dict(params),
        ))
    return out


def harmonic_response(
    params: dict,
    frequencies_hz,
    amplitude_pp,
    spring_method: str = "energy",
    tol: float = 1e-10,
    max_iter: int = 200,
) -> HarmonicResult:
    """Linearised steady-state response to a floor sine of constant displacement.

    Parameters
    ----------
    params : dict
        Parameter set by FMU name (``presets.parameters``): every driver model,
        the body tree with or without its contact element; coded parameters
        by code or name, a parameter not given at its start value.  Refused,
        with ParameterError (a ValueError), wherever the FMU refuses it.
    frequencies_hz : array_like
        Excitation frequencies (Hz, > 0).
    amplitude_pp : float or array_like
        Peak-to-peak floor displacement (m); ``Z0 = amplitude_pp / 2``.
        An array gives one amplitude per frequency.
    spring_method : {"energy", "harmonic"}
        Equivalent stiffness of the stops (module docstring).
    tol : float
        Convergence criterion: relative change of the fixed-point map
        ``|X_map(X) - X| / X <= tol``.

    Returns
    -------
    HarmonicResult (dict-like): ``frequency_hz``, complex ``T_suspension``
    (z1''/z0'') and ``T_seat`` (z2''/z0''), their magnitudes ``*_abs``, travel
    amplitude ``X`` (m), ``iterations``, ``converged``, ``locked`` and more.
    """
    return harmonic_responses([params], frequencies_hz, amplitude_pp, spring_method, tol, max_iter)[0]


def harmonic_responses(param_sets, frequencies_hz, amplitude_pp, spring_method: str = "energy", tol: float = 1e-10,
                       max_iter: int = 200) -> list[HarmonicResult]:
    """:func:`harmonic_response` of several parameter sets at the same
    frequencies and amplitudes, one result each, in one vectorised solve
    (every set and frequency a row; sets of another body structure in a
    solve of their own): what the fit's stages, the optimiser's screen and
    the studies ask for many sets at once. Each result is that of
    :func:`harmonic_response` on its set alone, to the bit."""
    checked = [checked_parameters(p) for p in param_sets]
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    Z0 = np.broadcast_to(np.asarray(amplitude_pp, dtype=float) / 2.0, f.shape)
    return _solve_sets(checked, 2 * np.pi * f, Z0, spring_method, tol, max_iter)


# --------------------------------------------------------------------------
# Summary and break-away
# --------------------------------------------------------------------------
def breakaway_frequency(params: dict, amplitude_pp: float, f_lo: float, f_hi: float) -> float:
    """Frequency (Hz) in [f_lo, f_hi] where the holding force reaches 4 FCD/pi.

    The caller must bracket the crossing (locked at f_lo, sliding at f_hi).
    """
    from scipy.optimize import brentq

    params = checked_parameters(params)
    Ffr = 4.0 * params["FCD"] / math.pi

    def margin(fr):
        return float(_holding_force(params, [fr], amplitude_pp)[0]) - Ffr

    return brentq(margin, f_lo, f_hi, xtol=1e-10, rtol=1e-12)


def harmonic_summary(result: HarmonicResult, vehicle_frequency_hz: float = DEFAULT_VEHICLE_FREQUENCY_HZ) -> dict:
    """Figures of merit of a sine sweep (MODEL.md section 7).

    Peaks are the largest values on the frequency grid (no interpolation between
    grid points).  Values at the vehicle frequency are linearly interpolated in
    magnitude.  ``breakaway_frequency_hz`` is the lowest frequency above which the
    suspension is no longer locked, refined between the grid points by solving
    holding force = 4 FCD/pi ; None if it never locks, ``inf`` if locked at the
    highest frequency of the grid.
    """
    f = result.frequency_hz
    ts, tu = result.T_seat_abs, result.T_suspension_abs
    ok = np.isfinite(ts)
    i_s = int(np.nanargmax(np.where(ok, ts, -np.inf)))
    i_u = int(np.nanargmax(np.where(ok, tu, -np.inf)))
    out = {
        "peak_seat": float(ts[i_s]),
        "peak_seat_frequency_hz": float(f[i_s]),
        "peak_suspension": float(tu[i_u]),
        "peak_suspension_frequency_hz": float(f[i_u]),
        "vehicle_frequency_hz": vehicle_frequency_hz,
        "seat_at_vehicle_frequency": float(np.interp(vehicle_frequency_hz, f, ts)),
        "suspension_at_vehicle_frequency": float(np.interp(vehicle_frequency_hz, f, tu)),
        "max_abs_travel_m": float(np.nanmax(result.X)),  # the travel amplitude
        "breakaway_frequency_hz": None,
        "all_converged": bool(np.all(result.converged)),
        "any_multiple_solutions": bool(np.any(result.multiple_solutions)),
    }
    locked = result.locked
    if locked.any():
        last = int(np.nonzero(locked)[0][-1])
        if last == f.size - 1:
            out["breakaway_frequency_hz"] = math.inf
        else:
            Z0 = result.Z0
            if Z0[last] == Z0[last + 1]:
                try:
                    out["breakaway_frequency_hz"] = breakaway_frequency(
                        result.params, 2 * Z0[last], f[last], f[last + 1]
                    )
                except ValueError:  # margin not bracketed (should not happen)
                    out["breakaway_frequency_hz"] = float(f[last + 1])
            else:
                out["breakaway_frequency_hz"] = float(f[last + 1])
    return out


# --------------------------------------------------------------------------
# Random excitation: thesis band method and Gaussian (statistical) method
# --------------------------------------------------------------------------
RANDOM_METHODS = ("statistical", "bands")


@dataclass
class LinearRandomResponse:
    """Response to a random floor acceleration PSD.

    PSDs in (m/s^2)^2/Hz (travel: m^2/Hz) at the band centres ``f``; rms values
    are ``sqrt(sum |H|^2 P)`` over the band powers ``P`` (``S df`` for a tabulated
    PSD).  Weighted values are None when no weighting is available
    (``weighting_source`` says why).

    ``method="bands"`` fills ``amplitude``, ``Z0`` (per band) and ``harmonic``
    (the per-band ``HarmonicResult``); the per-band coefficients live there.
    ``method="statistical"`` leaves those None and fills the scalar Gaussian
    coefficients ``K_eq``, ``C_sh``, ``C_damper``, ``C_friction``,
    ``spring_mean_force`` and ``lock_ratio``.  For both methods ``sigma_x``,
    ``sigma_v`` (= ``rms_travel``, ``rms_travel_rate``) and ``sigma_vr`` (=
    ``sigma_v sin theta``) describe the response, and ``converged``,
    ``iterations``, ``locked`` the solution (for "bands": all bands converged,
    the largest per-band iteration count, all bands locked).
    """

    f: np.ndarray
    df: np.ndarray
    band_edges: np.ndarray
    psd_floor: np.ndarray
    amplitude: np.ndarray | None  # bands: harmonic acceleration amplitude per band (m/s^2)
    Z0: np.ndarray | None  # bands: its displacement amplitude (m)
    H_seat: np.ndarray
    H_suspension: np.ndarray
    H_travel: np.ndarray  # x1 / a0 (s^2)
    psd_seat: np.ndarray
    psd_suspension: np.ndarray
    psd_travel: np.ndarray
    rms_floor: float
    rms_seat: float
    rms_suspension: float
    rms_travel: float
    rms_floor_w: float | None
    rms_seat_w: float | None
    seat_value: float | None
    weighting_source: str
    harmonic: HarmonicResult | None = field(default=None, repr=False)
    method: str = "bands"
    rms_travel_rate: float | None = None
    sigma_x: float | None = None
    sigma_v: float | None = None
    sigma_vr: float | None = None
    K_eq: float | None = None
    C_sh: float | None = None
    C_damper: float | None = None
    C_friction: float | None = None
    spring_mean_force: float | None = None
    lock_ratio: float | None = None  # statistical: rms holding force / (sqrt(2/pi) FCD)
    iterations: int = 0
    converged: bool = True
    locked: bool = False
    residual: float | None = None  # statistical: final relative fixed-point residual

    def __getitem__(self, key):
        return getattr(self, key)

    def keys(self):
        return [f.name for f in fields(self)]


def _weighting_function(weighting):
    """Resolve the weighting: a callable f -> complex response, "Wk"/"auto"
    (via ``seatfmu.lab.iso2631.weighting_response``), or None."""
    if weighting is None:
        return None, "none requested"
    if callable(weighting):
        return weighting, getattr(weighting, "__name__", "user callable")
    name = "Wk" if weighting == "auto" else weighting
    return (lambda f: weighting_response(f, weighting=name)), f"seatfmu.lab.iso2631.weighting_response({name!r})"


def _rel_change(new: float, old: float) -> float:
    if new == old:
        return 0.0
    return abs(new - old) / abs(new) if new != 0 else math.inf


def _statistical(params: dict, omega: np.ndarray, P: np.ndarray, tol: float, max_iter: int,
                 relaxation: float) -> dict:
    """Gaussian equivalent linearisation (module docstring, "Random excitation").

    ``P`` are the floor-acceleration band powers ((m/s^2)^2) at ``omega``.
    Returns the converged coefficients, standard deviations and ``Q1`` (travel
    per unit floor displacement amplitude), ``QL``, ``G`` for the responses.
    """
    from scipy.optimize import brentq

    FCD = float(params["FCD"])
    if FCD < 0:
        raise ValueError("FCD must be >= 0")
    if not 0 < relaxation <= 1:
        raise ValueError("relaxation must be in (0, 1]")
    Fh, A0, QL, G, _ = _reduced(params, omega)
    sn = math.sin(_theta(params))
    a = _SQRT_2_OVER_PI * FCD
    w2, w4 = omega**2, omega**4
    W = np.abs(Fh) ** 2 * P / w4  # holding-force variance per band (N^2)
    sigma_F = math.sqrt(float(np.sum(W)))
    lock_ratio = sigma_F / a if a > 0 else math.inf
    locked = a > 0 and lock_ratio <= 1.0

    def sigma_x_of(K, Cd, Cf):
        D = A0 + K + 1j * omega * (Cd + Cf)
        with np.errstate(divide="ignore", invalid="ignore"):
            return math.sqrt(float(np.sum(W / np.abs(D) ** 2)))

    def sigma_v_of(K, Cd):
        """sigma_v consistent with the friction for fixed K, Cd (exact)."""
        Z = A0 + K + 1j * omega * Cd
        Z2 = np.abs(Z) ** 2
        with np.errstate(divide="ignore", invalid="ignore"):
            sv0 = math.sqrt(float(np.sum(W * w2 / Z2)))  # without friction
        if a == 0:
            return sv0
        c2 = Z2 / w2
        c1 = 2.0 * a * np.maximum(Z.imag, 0.0) / omega

        def fun(s):  # r(s)^2 - 1, strictly decreasing, r(0)^2 = lock_ratio^2 > 1
            return float(np.sum(W / (s * s * c2 + a * a + s * c1))) - 1.0

        hi = sv0 if math.isfinite(sv0) else sigma_F / a
        for _ in range(200):
            if fun(hi) < 0:
                break
            hi *= 2.0
        else:
            return math.nan  # no bracket: unbounded
        return brentq(fun, 0.0, hi, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=500)

    if locked:
        sx = sv = 0.0
        it, converged, res = 0, True, 0.0
        co = gaussian_coefficients(params, 0.0, 0.0)
        Q1 = np.zeros(omega.shape, dtype=complex)
        lam = relaxation
    else:
        Cd0 = params["C1A"] * sn * sn
        sv = sigma_v_of(params["K1A"], Cd0)
        sx = sigma_x_of(params["K1A"], Cd0, a / sv if a > 0 else 0.0) if math.isfinite(sv) else math.nan
        lam, prev, converged, res, it = relaxation, math.inf, False, math.inf, 0
        while math.isfinite(sx) and math.isfinite(sv) and it < max_iter:
            it += 1
            co = gaussian_coefficients(params, sx, sv)
            K, Cd = float(co["K_eq"]), float(co["C_damper"])
            sv_n = sigma_v_of(K, Cd)
            sx_n = sigma_x_of(K, Cd, a / sv_n if a > 0 else 0.0) if math.isfinite(sv_n) else math.nan
            if not (math.isfinite(sx_n) and math.isfinite(sv_n)):
                sx, sv = sx_n, sv_n
                break
            res = max(_rel_change(sx_n, sx), _rel_change(sv_n, sv))
            if res <= tol:
                converged = True
                sx, sv = sx_n, sv_n  # the response of the coefficients co
                break
            if res > prev:
                lam = max(0.5 * lam, 1.0 / 64)
            prev = res
            sx += lam * (sx_n - sx)
            sv += lam * (sv_n - sv)
        if not converged:
            if math.isfinite(sx) and math.isfinite(sv):
                co = gaussian_coefficients(params, sx, sv)
                Cf = a / sv if a > 0 else 0.0
                with np.errstate(divide="ignore", invalid="ignore"):
                    Q1 = Fh / (A0 + float(co["K_eq"]) + 1j * omega * (float(co["C_damper"]) + Cf))
            else:
                co = gaussian_coefficients(params, 0.0, 0.0)
                co = {k: (np.nan if k in ("K_eq", "C_sh", "C_damper", "C_friction", "C_eq") else v)
                      for k, v in co.items()}
                Q1 = np.full(omega.shape, np.nan, dtype=complex)
                sx = sv = math.nan
            reason = "response unbounded" if not math.isfinite(sx) else f"residual {res:.3g} > tol {tol:g}"
            warnings.warn(f"statistical linearisation did not converge in {it} iterations ({reason})",
                          RuntimeWarning, stacklevel=3)
        else:
            Cf = a / sv if a > 0 else 0.0  # the friction solved exactly with this sigma_v
            co = dict(co, C_friction=np.asarray(Cf), C_eq=co["C_damper"] + Cf)
            Q1 = Fh / (A0 + float(co["K_eq"]) + 1j * omega * (float(co["C_damper"]) + Cf))
    return {
        "Q1": Q1, "QL": QL, "G": G, "sigma_x": sx, "sigma_v": sv, "coefficients": co,
        "iterations": it, "converged": converged, "locked": locked, "residual": res,
        "lock_ratio": lock_ratio, "relaxation": lam, "sin_theta": sn,
    }


def _bands(f, psd_floor, band_edges):
    """Band centres, edges, widths, PSD at the centres and band powers."""
    f = np.atleast_1d(np.asarray(f, dtype=float))
    if f.ndim != 1 or np.any(f <= 0) or np.any(np.diff(f) <= 0):
        raise ValueError("f must be positive and strictly increasing")
    if band_edges is None:
        if f.size == 1:
            raise ValueError("give band_edges for a single band")
        mid = 0.5 * (f[1:] + f[:-1])
        edges = np.concatenate([[max(f[0] - (mid[0] - f[0]), 0.0)], mid, [f[-1] + (f[-1] - mid[-1])]])
    else:
        edges = np.asarray(band_edges, dtype=float)
        if edges.shape != (f.size + 1,) or np.any(np.diff(edges) <= 0):
            raise ValueError("band_edges must be len(f)+1 increasing values")
        if np.any((f < edges[:-1]) | (f > edges[1:])):
            raise ValueError("each f[k] must lie inside its band")
    df = np.diff(edges)
    if callable(psd_floor):
        from scipy.integrate import quad

        S = np.asarray([psd_floor(x) for x in f], dtype=float)
        P = np.array([quad(psd_floor, lo, hi)[0] for lo, hi in zip(edges[:-1], edges[1:])])
    else:
        S = np.broadcast_to(np.asarray(psd_floor, dtype=float), f.shape).astype(float)
        P = S * df
    if np.any(S < 0) or np.any(P < 0):
        raise ValueError("PSD must be >= 0")
    return f, edges, df, S, P


def random_response(
    params: dict,
    f,
    psd_floor,
    band_edges=None,
    weighting="auto",
    spring_method: str = "energy",
    tol: float = 1e-10,
    *,
    method: str = "statistical",
    max_iter: int = 200,
    relaxation: float = 0.7,
) -> LinearRandomResponse:
    """Response PSDs and rms values to a floor acceleration PSD.

    Two equivalent linearisations (module docstring, "Random excitation"):

    ``method="statistical"`` (default): Gaussian equivalent linearisation.  One
    set of coefficients for the whole broadband response, from the standard
    deviations of the travel and its rate (``c = E[dF/dy]``), iterated with
    damped fixed-point iteration to ``tol`` (relative change of ``sigma_x`` and
    ``sigma_v``), at most ``max_iter`` steps, relaxation ``relaxation``.
    Independent of the band width.  It is the default because it agrees much
    better with the time-domain FMU.  Rigid driver, SEAT value, statistical /
    FMU (``random_test``, 300 s, seed 0) / bands at df = 0.1 Hz: Class II ISRI
    0.659 / 0.671 / 0.946, SIFRA 0.729 / 0.734 / 0.932; Class I ISRI
    0.530 / 0.538 / 0.893, SIFRA 0.575 / 0.578 / 0.847; EM1 ISRI
    0.892 / 0.910 / 1.430, SIFRA 0.958 / 0.965 / 1.250.  Travel rms agrees with
    the FMU within 0.5 % (Class II: 8.80 / 8.85 mm ISRI), the band method's is
    25 % low at df = 0.1 Hz and both it and its SEAT move with df.

    ``method="bands"``: the thesis's band method.  Each band ``k`` (centre
    ``f[k]``, edges ``band_edges[k:k+2]``) is represented by a sine of
    acceleration amplitude ``A_k = Psi sqrt(int_band S df)`` with
    ``Psi = sqrt(2)`` (a sine of the band's rms), i.e. a floor displacement
    amplitude ``A_k / w_k^2``, which fixes the local harmonic coefficients at
    ``w_k`` (``spring_method`` applies; ``tol`` as in ``harmonic_response``).
    Each band is linearised on its own amplitude only (the other bands' motion
    is ignored, as in the thesis), so the answer depends on the band width:
    narrow bands mean small amplitudes and more friction lock-up.

    Parameters
    ----------
    params : dict
        Parameter set, as for ``harmonic_response``.
    f : array_like
        Band-centre frequencies (Hz), increasing, > 0.
    psd_floor : array_like or callable
        Floor acceleration PSD ((m/s^2)^2/Hz) at ``f``, or a function of f (Hz);
        a callable is integrated over each band (scipy quad), an array is taken
        constant over its band.
    band_edges : array_like, optional
        ``len(f) + 1`` edges (Hz); default: midpoints between the centres, the
        outer edges half a spacing outside (clipped at 0).
    weighting : "auto", "Wk", a callable f -> complex, or None
        Frequency weighting for the weighted rms and the SEAT value (spectral
        form, ``SEAT^2 = sum |W|^2 |T|^2 S df / sum |W|^2 S df``).  "auto" uses
        ``seatfmu.lab.iso2631.weighting_response(f, weighting="Wk")``.
    spring_method : {"energy", "harmonic"}
        Bands method only (the Gaussian stiffness has a single definition).
    method : {"statistical", "bands"}
    max_iter, relaxation
        Iteration limit (both methods) and initial relaxation factor lambda
        (statistical; halved whenever the residual grows).

    Returns
    -------
    LinearRandomResponse.  Non-convergence is reported by ``converged`` (statistical:
    also a ``RuntimeWarning``), never silently.
    """
    params = checked_parameters(params)
    if method not in RANDOM_METHODS:
        raise ValueError(f"method must be one of {RANDOM_METHODS}, not {method!r}")
    if spring_method not in SPRING_METHODS:
        raise ValueError(f"spring_method must be one of {SPRING_METHODS}, not {spring_method!r}")
    f, edges, df, S, P = _bands(f, psd_floor, band_edges)
    omega = 2 * np.pi * f
    if method == "bands":
        A, Z0, H, extra = _band_transfer(params, omega, P, spring_method, tol, max_iter)
    else:
        A = Z0 = None
        H, extra = _statistical_transfer(params, omega, P, tol, max_iter, relaxation)
    return _random_result(params, f, edges, df, S, P, H, weighting, method, amplitude=A, Z0=Z0, **extra)


def _band_transfer(params, omega, P, spring_method, tol, max_iter):
    """The band method: each band linearised on the sine of its own rms.
    (A, Z0, (H_seat, H_suspension, H_travel), what the result reports of it)."""
    A = PSI * np.sqrt(P)
    # zero-power bands: any amplitude will do for the coefficients (response is 0)
    Z0 = np.where(A > 0, A, 1e-12) / omega**2
    res = _solve(params, omega, Z0, spring_method, tol, max_iter)
    extra = dict(
        harmonic=res,
        iterations=int(res.iterations.max(initial=0)),
        converged=bool(res.converged.all()),
        locked=bool(res.locked.all()),
    )
    return A, Z0, (res.T_seat, res.T_suspension, -res.travel / omega**2), extra


def _statistical_transfer(params, omega, P, tol, max_iter, relaxation):
    """The Gaussian equivalent linearisation: one set of coefficients for the
    whole response. ((H_seat, H_suspension, H_travel), what the result reports of it)."""
    st = _statistical(params, omega, P, tol, max_iter, relaxation)
    Q1 = st["Q1"]
    co = st["coefficients"]
    T_susp = 1.0 + Q1
    H_seat = T_susp + (st["QL"] - st["G"] * Q1[:, None])[:, 0]
    extra = dict(
        K_eq=float(co["K_eq"]),
        C_sh=float(co["C_sh"]),
        C_damper=float(co["C_damper"]),
        C_friction=float(co["C_friction"]),
        spring_mean_force=float(co["spring_mean_force"]),
        lock_ratio=st["lock_ratio"],
        iterations=st["iterations"],
        converged=st["converged"],
        locked=st["locked"],
        residual=st["residual"],
    )
    return (H_seat, T_susp, -Q1 / omega**2), extra


def _random_result(params, f, edges, df, S, P, H, weighting, method, **extra) -> LinearRandomResponse:
    """The response PSDs, rms values and SEAT value from the transfer functions
    ``H`` = (seat, suspension, travel) over the bands (power ``P``)."""
    H_seat, H_susp, H_trav = H
    omega = 2 * np.pi * f
    psd_seat = np.abs(H_seat) ** 2 * S
    psd_susp = np.abs(H_susp) ** 2 * S
    psd_trav = np.abs(H_trav) ** 2 * S
    rms = lambda H: float(np.sqrt(np.sum(np.abs(H) ** 2 * P)))  # noqa: E731
    wfun, source = _weighting_function(weighting)
    rms_fw = rms_sw = seat = None
    if wfun is not None:
        W2 = np.abs(np.asarray(wfun(f))) ** 2
        rms_fw = float(np.sqrt(np.sum(W2 * P)))
        rms_sw = float(np.sqrt(np.sum(W2 * np.abs(H_seat) ** 2 * P)))
        seat = rms_sw / rms_fw if rms_fw > 0 else math.nan
    rms_trav = rms(H_trav)
    rms_rate = rms(omega * H_trav)
    return LinearRandomResponse(
        f=f,
        df=df,
        band_edges=edges,
        psd_floor=S,
        H_seat=H_seat,
        H_suspension=H_susp,
        H_travel=H_trav,
        psd_seat=psd_seat,
        psd_suspension=psd_susp,
        psd_travel=psd_trav,
        rms_floor=float(np.sqrt(np.sum(P))),
        rms_seat=rms(H_seat),
        rms_suspension=rms(H_susp),
        rms_travel=rms_trav,
        rms_floor_w=rms_fw,
        rms_seat_w=rms_sw,
        seat_value=seat,
        weighting_source=source,
        method=method,
        rms_travel_rate=rms_rate,
        sigma_x=rms_trav,
        sigma_v=rms_rate,
        sigma_vr=rms_rate * math.sin(_theta(params)),
        **extra,
    )
