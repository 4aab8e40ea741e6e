"""Switchable aerodynamic terms of the blade-element model, each behind one small interface.

Rotational force (:class:`RotationalForceModel`; the element force is
F_R = C_rot,e ρ ω_e c² |u| Δr n̂, see :mod:`flight_systems.aerodynamics.bladeelement`):

- :class:`SaneDickinson2002` (the default): C_rot,e = π(3/4 − x̂0,e) with each element's own
  pitch axis.
- :class:`ConstantRotationalCoefficient`: one fitted C_rot for every element, the form of
  Nakata, Liu & Bomphrey 2015.
- :class:`NoRotationalForce`.

Not offered, and why:

- van Veen, van Leeuwen, van Oudheusden & Muijres 2022 (*J. Fluid Mech.* 936, A3) is not a
  rotational-force model: its "rotational" is the stroke's (revolving) acceleration. As a
  public implementation restates it (Eqns 2.7, 3.9–3.15), its force is translational +
  added mass ∝ the stroke's angular acceleration + a Wagner term ∝ ω sign(ω̇) √|ω̇|,
  calibrated on revolving wings in still air and scaled by the stroke rate alone. It has
  no pitch-rate term, so nothing of it belongs behind :class:`RotationalForceModel`, and
  without a free stream in its scaling it does not describe the forward-flight
  cross-check. The same group's pitch-rotation model (van Veen et al. 2019, *J. R. Soc.
  Interface* 16, 20190118: a pitch-axis-offset term beside the Kutta–Joukowski one) could
  be read only as an abstract.
- Built-in coefficients for :class:`ConstantRotationalCoefficient`: Nakata et al.'s fitted
  values were not found in any readable source.

Added mass: two forms, chosen by ``AeroSettings.added_mass_pitch_axis_offset`` and written
out in :mod:`flight_systems.aerodynamics.bladeelement`.

Unsteady lag (:class:`WagnerLag`): Wagner's indicial response on the translational
circulation. A Diagram carries it as continuous state; the batch path convolves whole
time series. Both solve the same linear equations.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from ..util.validation import require_finite, require_nonnegative

#: Names a model file may give in ``[aerodynamics] rotational_model``.
ROTATIONAL_MODELS = ("sane_dickinson_2002", "constant", "none")


def _pitch_axis(pitch_axis) -> np.ndarray:
    x0 = np.asarray(pitch_axis, dtype=float)
    if np.any(~np.isfinite(x0) | (x0 < 0.0) | (x0 > 1.0)):
        raise ValueError(f"pitch_axis = {pitch_axis!r} is not allowed: every x̂0 must be "
                         "finite and lie in [0, 1]")
    return x0


class RotationalForceModel(ABC):
    """Rotational-force coefficient C_rot,e of each element, from its pitch axis x̂0,e.

    The force it sets is F_R = C_rot,e ρ ω_e c² |u| Δr n̂ (ω_e the element's pitching rate
    about its span, |u| its speed), the same for every model below.
    """

    @abstractmethod
    def coefficients(self, pitch_axis) -> np.ndarray:
        """C_rot,e [-], shape of ``pitch_axis`` (x̂0,e in [0, 1], from the leading edge)."""


@dataclass(frozen=True)
class SaneDickinson2002(RotationalForceModel):
    """C_rot = π(3/4 − x̂0): the circulation a flat plate needs to satisfy the Kutta
    condition while it pitches about x̂0 (thin-aerofoil theory; Sane & Dickinson 2002,
    *J. Exp. Biol.* 205:1087, rotational circulation; Ingersoll & Lentink 2018, Eqns
    A4c–d). Zero for a pitch axis at 3/4 chord, negative behind it.

    Valid range: attached flow, pitching rates small beside the translational speed
    (ω c/|u| ≲ 1); x̂0 in [0, 1]. Robofly measurements (Sane & Dickinson 2002) find the
    theory's trend with x̂0 but larger magnitudes at insect Reynolds numbers.
    """

    def coefficients(self, pitch_axis):
        return np.pi * (0.75 - _pitch_axis(pitch_axis))


@dataclass(frozen=True)
class ConstantRotationalCoefficient(RotationalForceModel):
    """One fitted C_rot for every element, whatever its pitch axis: the form of Nakata, Liu
    & Bomphrey 2015 (*J. Fluid Mech.* 783:323, CFD-informed quasi-steady model, Eqn 2.6c:
    F_rot = ρ C_rot |u| α̇ ∫ c² r dr), whose C_rot is fitted by least squares to
    Navier–Stokes forces of one insect's wingbeat.

    The fitted value is *required*: the paper's own coefficient (fitted there to a
    hovering hawkmoth) could not be read in any available source, so no default is
    offered; give a value with its source. Valid range: that of the fit (the kinematics and Reynolds
    number it was fitted on).

    coefficient: C_rot [-], finite
    """

    coefficient: float

    def __post_init__(self):
        require_finite("rotational_coefficient", self.coefficient)

    def coefficients(self, pitch_axis):
        return np.full(np.shape(_pitch_axis(pitch_axis)), float(self.coefficient))


@dataclass(frozen=True)
class NoRotationalForce(RotationalForceModel):
    """No rotational force (C_rot = 0), e.g. Fan, Swartz & Breuer 2022, Eqns 2.1–2.2."""

    def coefficients(self, pitch_axis):
        return np.zeros(np.shape(_pitch_axis(pitch_axis)))


def rotational_model(name: str, coefficient=None) -> RotationalForceModel:
    """The :class:`RotationalForceModel` a model file names (:data:`ROTATIONAL_MODELS`)."""
    if name not in ROTATIONAL_MODELS:
        raise ValueError(f"rotational_model = {name!r} is not allowed: choose one of "
                         f"{', '.join(ROTATIONAL_MODELS)}")
    if name == "constant":
        if coefficient is None:
            raise ValueError("rotational_model = 'constant' needs rotational_coefficient "
                             "(a fitted C_rot with its source)")
        return ConstantRotationalCoefficient(coefficient)
    if coefficient is not None:
        raise ValueError(f"rotational_coefficient is not allowed with rotational_model = "
                         f"{name!r}: only 'constant' takes one")
    return SaneDickinson2002() if name == "sane_dickinson_2002" else NoRotationalForce()


# ----------------------------------------------------------------- Wagner lag
#: Where the batch path's Wagner states start (:class:`WagnerLag` ``start``).
WAGNER_STARTS = ("rest", "periodic")

@dataclass(frozen=True)
class WagnerLag:
    """Wagner's lag of the translational circulation behind its quasi-steady value.

    After a sudden start, a thin aerofoil's circulation reaches only half its steady value
    at once and approaches it as the wake vortex moves away. Wagner's function gives that
    growth against the distance travelled in semichords, s = (2/c) ∫ |u| dt. Here it is R. T.
    Jones's two-exponential fit (Jones 1938, NACA Report 681; Leishman, *Principles of
    Helicopter Aerodynamics*, 2006, Eqn 8.156):

        Φ(s) = 1 − A1 e^(−b1 s/λ) − A2 e^(−b2 s/λ),   A = (0.165, 0.335),  b = (0.0455, 0.3),

    with a time-scale factor λ (``scale``; 1: Wagner, λ → 0: the quasi-steady limit).
    By Duhamel's superposition for any history of the quasi-steady circulation
    Γ_qs = ½ c |u| C_L(α), the effective circulation is

        Γ = (1 − A1 − A2) Γ_qs + A1 y1 + A2 y2,   dy_i/dt = (b_i/λ) ṡ (Γ_qs − y_i),

    with ṡ = 2|u|/c and y_i = 0 at rest. The lift is ρ |u| Γ Δr (Kutta–Joukowski) along
    the lift direction; drag, rotational and added-mass forces are not lagged. No reset at
    stroke reversal is needed: Γ_qs passes through zero there, and the states keep the
    decaying memory of the half-stroke before, as superposition demands.

    Valid range: attached flow on a thin aerofoil in two dimensions (no leading-edge
    vortex, no wake capture); the lag acts on the lift only.

    scale: λ [-], >= 0 (0: Γ = Γ_qs exactly)
    start: the states at the first sample of a time series (the batch path, :meth:`convolve`):
        "rest" (y_i = 0, a start from rest, with its start-up transient) or "periodic" (the
        periodic solution of a series sampled uniformly over whole periods, t_k = t_0 + k Δt,
        closing one step after its last sample: no transient, :meth:`periodic_states`). A
        Diagram built by :func:`flight_systems.wingbeat.paths.build_diagram` starts its
        states the same way (with "periodic", the held batch path's periodic states); the
        free-body paths and the trim, whose motion the lag moves, settle "periodic" by
        restarts (:func:`settle_lag`).
    """

    scale: float = 1.0
    amplitudes: tuple = (0.165, 0.335)
    rates: tuple = (0.0455, 0.3)
    start: str = "rest"

    def __post_init__(self):
        require_nonnegative("wagner_scale", self.scale)
        for a in self.amplitudes:
            require_nonnegative("wagner amplitude", a)
        for b in self.rates:
            if require_finite("wagner rate", b) <= 0.0:
                raise ValueError(f"wagner rate = {b!r} is not allowed: it must be > 0")
        if len(self.amplitudes) != len(self.rates) or sum(self.amplitudes) >= 1.0:
            raise ValueError("Wagner amplitudes and rates must pair up, amplitudes summing "
                             "below 1")
        if self.start not in WAGNER_STARTS:
            raise ValueError(f"wagner_start = {self.start!r} is not allowed: choose one of "
                             f"{', '.join(WAGNER_STARTS)}")

    @property
    def states_per_element(self) -> int:
        return len(self.rates)

    def function(self, s) -> np.ndarray:
        """Φ(s), the circulation after a sudden start over its final value [-]; s in
        semichords."""
        s = np.asarray(s, dtype=float)
        if self.scale == 0.0:
            return np.ones_like(s)
        return 1.0 - sum(a * np.exp(-b * s / self.scale)
                         for a, b in zip(self.amplitudes, self.rates))

    def circulation(self, gamma_qs, states) -> np.ndarray:
        """Γ from Γ_qs (..., N) and the states (..., N, k) [m²/s]."""
        if self.scale == 0.0:
            return np.asarray(gamma_qs, dtype=float)
        A = np.asarray(self.amplitudes)
        return (1.0 - A.sum()) * gamma_qs + np.sum(A * states, axis=-1)

    def derivatives(self, gamma_qs, semichord_rate, states) -> np.ndarray:
        """dy_i/dt = (b_i/λ) ṡ (Γ_qs − y_i), shape (..., N, k) [m²/s²]."""
        if self.scale == 0.0:
            return np.zeros_like(states)
        b = np.asarray(self.rates) / self.scale
        return b * np.asarray(semichord_rate)[..., None] * (np.asarray(gamma_qs)[..., None]
                                                             - states)

    def convolve(self, times, gamma_qs, semichord_rate, initial=None) -> np.ndarray:
        """The states over whole time series (the batch path), shape (T, ..., N, k).

        Exact for Γ_qs and ṡ piecewise linear in time: over each step the distance
        Δs_i = (b_i/λ) ∫ ṡ dt (trapezoid) and y_i(t_{k+1}) = Γ_qs,k+1 − (Γ_qs,k+1 − Γ_qs,k)
        (1 − e^(−Δs_i))/Δs_i − (Γ_qs,k − y_i,k) e^(−Δs_i), the solution of the linear
        equation with Γ_qs linear in s. Samples must be dense enough that Γ_qs is nearly
        linear between them.

        times: increasing sample times (T,) [s]; gamma_qs, semichord_rate: (T, ..., N)
        initial: states at times[0], (..., N, k); None: zero (a start from rest), or with
            ``start = "periodic"`` the periodic states (:meth:`periodic_states`)
        """
        t = np.asarray(times, dtype=float)
        g = np.asarray(gamma_qs, dtype=float)
        sd = np.asarray(semichord_rate, dtype=float)
        if t.ndim != 1 or t.size != g.shape[0] or np.any(np.diff(t) <= 0.0):
            raise ValueError("times must be increasing, one per leading row of the series [s]")
        if initial is None and self.start == "periodic" and self.scale != 0.0:
            initial = self.periodic_states(t, g, sd)
        k = self.states_per_element
        y = np.zeros(g.shape + (k,))
        if initial is not None:
            y[0] = initial
        if self.scale == 0.0:
            return y
        b = np.asarray(self.rates) / self.scale
        for i in range(t.size - 1):
            ds = b * (0.5 * (sd[i] + sd[i + 1]) * (t[i + 1] - t[i]))[..., None]
            e = np.exp(-ds)
            small = ds < 1e-8
            ramp = np.where(small, 1.0 - 0.5 * ds, -np.expm1(-ds) / np.where(small, 1.0, ds))
            g0, g1 = g[i][..., None], g[i + 1][..., None]
            y[i + 1] = g1 - (g1 - g0) * ramp - (g0 - y[i]) * e
        return y

    def decay(self, distance) -> np.ndarray:
        """e^(−(b_i/λ) S) (..., N, k) over a stretch in which each element travels
        ``distance`` S = ∫ṡ dt (..., N) semichords: how much of its start a state keeps
        (zero at λ = 0)."""
        S = np.asarray(distance, dtype=float)[..., None]
        if self.scale == 0.0:
            return np.zeros(S.shape[:-1] + (self.states_per_element,))
        return np.exp(-(np.asarray(self.rates) / self.scale) * S)

    def periodic_start(self, start, end, distance) -> np.ndarray:
        """The start (..., N, k) [m²/s] that a stretch of motion brings back to itself,
        from one integration of it: the states obey a linear equation along the motion, so
        y(end) = e^(−D) y(start) + P with e^(−D) = :meth:`decay` (``distance`` S (..., N)
        semichords travelled) and P what the stretch adds from rest; the periodic start is
        y* = (y(end) − e^(−D) y(start)) / (1 − e^(−D)) (zero where D = 0). Exact when the
        motion does not depend on the states; where it does (a free body moved by the lagged
        forces, a wake driven by them) a caller restarts from y* until it settles
        (:func:`lag_settled`)."""
        e = self.decay(distance)
        keep = e < 1.0
        y0, y1 = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
        return np.where(keep, (y1 - e * y0) / np.where(keep, 1.0 - e, 1.0), 0.0)

    def periodic_states(self, times, gamma_qs, semichord_rate) -> np.ndarray:
        """The states at times[0] of the periodic solution, (..., N, k) [m²/s].

        The series is taken as periodic: sampled uniformly, t_k = t_0 + k Δt, over whole
        periods, so that one more step Δt after the last sample returns to the first
        sample's Γ_qs and ṡ. Each step of :meth:`convolve` is affine in the states,
        y_{k+1} = e^(−Δs_k) y_k + (terms of Γ_qs), so over the closed series
        y(t_0 + T) = e^(−D) y(t_0) + P with D = Σ Δs_k and P the states reached from rest;
        the periodic states are y(t_0) = P/(1 − e^(−D)) (zero where D = 0: no motion).
        """
        t = np.asarray(times, dtype=float)
        g = np.asarray(gamma_qs, dtype=float)
        sd = np.asarray(semichord_rate, dtype=float)
        if t.ndim != 1 or t.size < 2 or t.size != g.shape[0]:
            raise ValueError("times must hold at least two samples, one per leading row of "
                             "the series [s]")
        dt = np.diff(t)
        if np.any(dt <= 0.0) or np.max(np.abs(dt - dt[0])) > 1e-9 * dt[0]:
            raise ValueError("wagner_start = 'periodic' needs uniform sample times t_k = t_0 + "
                             "k dt over whole periods; these are not uniform (give "
                             "wagner_start = 'rest')")
        tt = np.append(t, t[-1] + dt[0])
        gg = np.concatenate([g, g[:1]])
        ss = np.concatenate([sd, sd[:1]])
        reached = WagnerLag(self.scale, self.amplitudes, self.rates).convolve(tt, gg, ss)[-1]
        b = np.asarray(self.rates) / self.scale
        D = b * np.sum(0.5 * (ss[1:] + ss[:-1]) * dt[0], axis=0)[..., None]
        keep = D > 0.0
        return np.where(keep, reached / np.where(keep, -np.expm1(-D), 1.0), 0.0)


#: At most this many integrations of a stretch of motion while its Wagner start settles
#: (:meth:`WagnerLag.periodic_start`, each restarted from the last one's periodic start).
LAG_PASSES = 6


def lag_settled(tolerance: float, accuracy: float, decay: float) -> float:
    """How far (over the largest lag state) a Wagner start may still move between restarts
    and count as periodic: ``tolerance``, or what the integration can resolve if that is
    coarser. :meth:`WagnerLag.periodic_start` divides by 1 − e^(−D), so it carries the
    integration's relative error ``accuracy`` amplified by 1/(1 − e^(−D)) of the slowest
    state (``decay``: the largest e^(−D), 0.91 over a hummingbird's wingbeat); ten times that
    is the floor (measured there: the start settles at 1.6e-9 for rtol 1e-10)."""
    return max(tolerance, 10.0 * accuracy / max(1.0 - decay, 1e-12))


def settle_lag(lag: WagnerLag, integrate, start, *, tolerance: float, accuracy: float,
               what: str, final=None):
    """Integrate a stretch of motion from the Wagner start that brings its lag back to
    itself: ``integrate(start)`` (start (..., N, k) [m²/s]) returns (end states, distance
    S (..., N) [semichords], result); restarted from :meth:`WagnerLag.periodic_start` until
    that start moves by at most :func:`lag_settled` of the largest state (``accuracy``: the
    integration's relative error), at most :data:`LAG_PASSES` integrations (else ValueError
    naming ``what``). ``final``: an integrate to run once more from the settled start (e.g.
    one that also samples). Returns (result, start, change): the last integration's, its
    start, and how far its periodic start moved from it (over the largest state)."""
    start = np.asarray(start, dtype=float)
    run = integrate
    for _ in range(LAG_PASSES + (final is not None)):
        end, distance, out = run(start)
        new = lag.periodic_start(start, end, distance)
        scale = float(np.max(np.abs(new))) or 1.0
        change = float(np.max(np.abs(new - start))) / scale
        limit = lag_settled(tolerance, accuracy, float(np.max(lag.decay(distance))))
        if run is final or (final is None and change <= limit):
            return out, start, change
        if change <= limit:
            run = final
        start = new
    raise ValueError(f"{what}: the Wagner lag's periodic start did not settle in {LAG_PASSES} "
                     f"integrations (last change {change:.3g} of its largest state > "
                     f"{limit:.3g})")
