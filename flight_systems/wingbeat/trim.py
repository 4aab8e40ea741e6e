"""Periodic trim of a free body: the wingbeat after which the body is back where it started.

:func:`trim_wingbeat` (CLI ``flight-systems trim``; ``fs.trim_wingbeat``) solves for chosen kinematic parameters
(wingbeat frequency, a joint schedule's mean, amplitude or phase, the body angle, ...) and
the free body's initial velocities so that, after one wingbeat, the free coordinates
(any of x, y, z, roll, pitch, yaw of the root body) return to their start — hover — or,
with ``speed`` U, have moved on by U T along x and otherwise returned (steady forward
flight). This is single shooting on the reduced free-coordinate dynamics of
:func:`flight_systems.wingbeat.paths.free_batch_series` (the prescribed-motion driver's split
equations M_ff v̇_f = −b_f − M_fp q̈_p, the prescribed joints following their schedules
exactly), integrated by scipy's DOP853, with :func:`scipy.optimize.least_squares`
(Jacobian by forward finite differences). The approach is that of the Brown group's hover
model (github.com/aeml-brown/hovering-simulation, FindLimitCycle.m / cons.m: periodicity of
the sagittal-plane state with frequency, pronation shift and phase free), which searches
with fmincon; here the system is square (as many unknowns as periodicity conditions).

Gauge: the body's initial horizontal and vertical position do not change the motion (the
dynamics do not depend on them), so they are fixed at zero and are not unknowns; their
periodicity becomes the condition that the mean velocity over the cycle is the flight
velocity. The initial attitude is the flight condition's (``body_pitch``: the body angle,
as the peer's φ0); its periodicity is a condition. Periodicity of all velocities and of
the attitude is periodicity of the whole state, so the cycle-mean external force
vanishes — mean aerodynamic force = weight — which :class:`TrimResult` checks
independently by quadrature of the aerodynamic force along the cycle.

Residuals and ``periodicity_error`` are dimensionless: lengths over the wing length R,
angles in rad, velocities times T/R, angular rates times T (T = 1/f).

Work per wingbeat, three ways (as the peer's PowerCalculation_v4_function.m), over all
prescribed joints, as power per body mass [W/kg] = work × f / m:
``no_storage`` Σ_joints ∫ max(τ q̇, 0) dt (negative work lost, per joint and instant);
``perfect_storage`` Σ_joints ∫ τ q̇ dt (the algebraic sum: negative work fully stored);
``per_joint_net`` Σ_joints max(∫ τ q̇ dt, 0) (each joint's net work).

Start: the kinematics file's values (or ``initial_guess``); or, when the model's folder holds
a trimmed solution of the very problem asked (``trims.toml``: the same solved parameters, free
coordinates and speed, each value's source "computed by flight-systems trim"), that solution
(:func:`stored_trim`). From a stored start the first integration is the fine one; if it is
already periodic within ``tolerance`` the solve is that one wingbeat, else chord-Newton
steps (a coarse Jacobian computed only then) or, far from it, the coarse stage take over.
The stored start only saves integrations: the answer is what the fine integration at the
solution gives, held to the same ``tolerance``.

Wagner lag: a model whose aerodynamics lag (named in its ``[aerodynamics]``, or chosen by
the flight regime as the wingbeat pipeline chooses it, :func:`trim_aerodynamics`) carries
the lag's states through the wingbeat with the free coordinates. Periodic means the whole
state returns, the lag's too: over one wingbeat the lag obeys a linear equation along the
orbit (y(T) = e^(−D) y(0) + P, :class:`~flight_systems.aerodynamics.terms.WagnerLag`), so
each integration is repeated from the start that equation makes periodic
(:meth:`~flight_systems.aerodynamics.terms.WagnerLag.periodic_start`) until that start moves
by at most ``tolerance`` of the largest lag state, or what the integration resolves if that
is coarser (:func:`~flight_systems.aerodynamics.terms.lag_settled`; the orbit moves a little
with the start); the
first integration of a solve starts at the held body's periodic lag, the later ones at the
last solution's. ``lag_periodicity`` of the result is that last change.

Layout: this module solves (:func:`trim_wingbeat`, :class:`TrimResult`); the integrator is
:mod:`flight_systems.wingbeat.free_body`, the named parameters
:mod:`flight_systems.kinematics.parameters`; the continuation in speed,
:func:`flight_systems.wingbeat.trim_speeds.trim_speeds`, builds on this module (it imports
this one, never the reverse).
"""

from __future__ import annotations

import logging
import time as _time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..aerodynamics.terms import settle_lag
from .free_body import TRANSLATIONS, FreeCycle
from ..kinematics.fileformat import kinematics_from_document, load_experiment, read_toml
from ..models.model import Model, load_model
from ..kinematics.parameters import KinematicParameters, canonical, is_angle
from ..util.limits import (PROGRESS_SECONDS, SPEED_LIMIT, BudgetExhausted, Deadline,
                           check_range)
from ..util.validation import require_finite, require_int_at_least, require_positive

log = logging.getLogger("flight_systems")

#: The coarse stage (rtol 1e-8) stops at this max |residual|; chord-Newton steps at the
#: requested accuracy take it from there.
COARSE_TOLERANCE = 1e-6
COARSE_ACCURACY = 1e-7
#: a model folder's file of trimmed solutions, the default start of a trim (:func:`stored_trim`)
TRIMS_FILE = "trims.toml"
#: from a stored start whose fine residual is above this, the coarse stage starts from it
#: (the model's aerodynamics or kinematics changed since it was stored); below it, chord-Newton
STORED_NEAR = 1e-5


@dataclass
class TrimResult:
    """A solved periodic wingbeat (SI units; angles in rad; :meth:`summary` gives the CLI's
    JSON with angles in degrees).

    solved: {parameter: value} of the solved kinematic parameters [Hz, rad or the joint's
        SI unit]; initial_velocity: {free coordinate: its rate at t = 0} [m/s, rad/s]
    periodicity_error: max |residual| (dimensionless, module docstring)
    mean_force_per_weight: cycle-mean aerodynamic force over the weight, {x, y, z} [-]
    power_w_per_kg: {no_storage, perfect_storage, per_joint_net} (module docstring)
    body_excursion: peak-to-peak range of the root's x, y, z [m] and pitch [rad] over the cycle
    time, positions: samples of one wingbeat, the free coordinates (n, k)
    """

    model: str
    free: tuple
    speed: float
    wingbeat_frequency_hz: float
    solved: dict
    initial_velocity: dict
    periodicity_error: float
    mean_force_per_weight: dict
    power_w_per_kg: dict
    body_excursion: dict
    solve_time_s: float
    iterations: int
    minimized: str | None = None
    #: where the solve started: 'kinematics file', 'initial guess' or 'stored trim (trims.toml)'
    start: str = "kinematics file"
    residual_history: list = field(repr=False, default_factory=list)
    time: np.ndarray = field(repr=False, default=None)
    positions: np.ndarray = field(repr=False, default=None)
    velocities: np.ndarray = field(repr=False, default=None)
    joint_power: np.ndarray = field(repr=False, default=None)
    aerodynamic_force: np.ndarray = field(repr=False, default=None)
    kinematics_document: dict = field(repr=False, default=None)
    #: with :func:`~flight_systems.wingbeat.trim_speeds.trim_speeds`, the speeds of the
    #: continuation path up to this trim [m/s]
    continuation: tuple = ()
    #: with a Wagner lag, the last change of its periodic start over the largest lag state
    #: (module docstring, "Wagner lag"); None without a lag
    lag_periodicity: float | None = None

    def summary(self) -> dict:
        """The CLI's JSON object (angles in degrees, lengths of the excursion in mm)."""
        solved = {k: (float(np.degrees(v)) if is_angle(k) else float(v))
                  for k, v in self.solved.items()}
        ex = self.body_excursion
        return {
            "model": self.model, "free": list(self.free), "speed_m_per_s": self.speed,
            "wingbeat_frequency_hz": self.wingbeat_frequency_hz, "solved": solved,
            "initial_velocity": {k: float(v) for k, v in self.initial_velocity.items()},
            "periodicity_error": self.periodicity_error,
            "mean_force_per_weight": dict(self.mean_force_per_weight),
            "power_w_per_kg": dict(self.power_w_per_kg),
            "body_excursion": {"x_mm": 1e3 * ex["x"], "y_mm": 1e3 * ex["y"],
                               "z_mm": 1e3 * ex["z"], "pitch_deg": float(np.degrees(ex["pitch"]))},
            "solve_time_s": self.solve_time_s, "iterations": self.iterations,
            "minimized": self.minimized, "start": self.start,
            "continuation_speeds_m_per_s": [float(u) for u in self.continuation],
            "lag_periodicity": self.lag_periodicity,
        }

# ----------------------------------------------------------------------------- solve
def _residuals(cycle: FreeCycle, run: dict, speed: float) -> np.ndarray:
    """Dimensionless periodicity residuals of one run (module docstring): each free
    coordinate's change over the wingbeat (x less U T) and each rate's change."""
    k = len(cycle.free)
    T, L = run["period"], cycle.length
    d = run["yT"][:2 * k] - run["y0"][:2 * k]
    out = np.empty(2 * k)
    for i, c in enumerate(cycle.free):
        if c in TRANSLATIONS:
            out[i] = (d[i] - (speed * T if c == "x" else 0.0)) / L
            out[k + i] = d[k + i] * T / L
        else:
            out[i] = d[i]
            out[k + i] = d[k + i] * T
    return out


def stored_trim(model: Model, solve, free, speed: float) -> dict | None:
    """The trimmed solution stored in ``model``'s folder (:data:`TRIMS_FILE`) for this problem,
    or None: {parameter (canonical): value in SI [Hz, rad, ...], 'v_<coordinate>': initial
    rate [m/s, rad/s]}.

    The file holds ``[[trim]]`` tables, each with ``solve`` and ``free`` (lists of names, as
    :func:`trim_wingbeat` takes them), ``speed`` and ``[trim.values]``; every number is
    ``{ value, unit, source }``. A table matches when its solved parameters and free
    coordinates are the problem's (in any order) and its speed is ``speed`` [m/s]. A
    malformed file is a ValueError naming it and the key.
    """
    import tomllib

    from ..util.units import quantity, si_factor

    folder = model.description.directory
    path = Path(folder) / TRIMS_FILE if folder is not None else None
    if path is None or not path.is_file():
        return None
    try:
        with open(path, "rb") as fh:
            doc = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML ({exc})") from None
    entries = doc.get("trim", [])
    if set(doc) - {"trim"}:
        raise ValueError(f"{path}: [{sorted(set(doc) - {'trim'})[0]}] is not allowed: give "
                         "[[trim]] tables only")
    if not isinstance(entries, list):
        raise ValueError(f"{path}: trim = {entries!r} is not allowed: give [[trim]] tables")
    want_solve = {canonical(p) for p in solve}
    for n, entry in enumerate(entries):
        where = f"{path.name}: [[trim]] {n + 1} "
        if not isinstance(entry, dict) or set(entry) != {"solve", "free", "speed", "values"}:
            raise ValueError(f"{where}is not allowed: give exactly solve, free, speed and "
                             f"[trim.values] (found {', '.join(entry) if isinstance(entry, dict) else entry!r})")
        names = entry["solve"], entry["free"]
        if not all(isinstance(x, list) and all(isinstance(c, str) for c in x) for x in names):
            raise ValueError(f"{where}solve and free must be lists of names")
        u = quantity("speed", entry["speed"], "speed", where=where)
        if ({canonical(p) for p in entry["solve"]} != want_solve or set(entry["free"]) != set(free)
                or abs(u - speed) > 1e-12 * max(1.0, abs(speed))):
            continue
        values = entry["values"]
        keys = list(entry["solve"]) + [f"v_{c}" for c in entry["free"]]
        if not isinstance(values, dict) or set(values) != set(keys):
            raise ValueError(f"{where}values is not allowed: give exactly {', '.join(keys)}")
        out = {}
        for key in keys:
            v = values[key]
            if not isinstance(v, dict) or not isinstance(v.get("source"), str) \
                    or not v["source"].strip():
                raise ValueError(f"{where}values.{key} must be {{ value, unit, source }}")
            name = key if key.startswith("v_") else canonical(key)
            kind = ("speed" if key[2:] in TRANSLATIONS else "angular_velocity") \
                if key.startswith("v_") \
                else ("frequency" if name == "frequency" else "angle" if is_angle(name) else None)
            if kind is not None:
                out[name] = quantity(f"values.{key}", v, kind, where=where)
                continue
            value = v.get("value")
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not np.isfinite(value):
                raise ValueError(f"{where}values.{key} = {value!r} is not allowed: give a "
                                 "finite number")
            out[name] = float(value) * si_factor(f"{where}values.{key}", v)
        return out
    return None


def trim_aerodynamics(model: Model, kinematics: Path, speed: float) -> Model:
    """The model a trim integrates: the ``[aerodynamics]`` keys it leaves out chosen by the
    flight regime of the kinematics file's wingbeat at ``speed`` [m/s], as the wingbeat
    pipeline chooses them (:meth:`~flight_systems.models.model.Model.with_regime_defaults`:
    the induced model by the advance ratio, Wagner's lag by the reduced frequency). A lag
    is integrated with the free coordinates and started at its periodic state (module
    docstring, "Wagner lag")."""
    if not model.description.surfaces:
        return model
    doc = read_toml(kinematics)
    f = KinematicParameters(doc, kinematics.name, load_experiment(kinematics)).frequency()
    source = kinematics_from_document(doc, kinematics.name, kinematics.parent,
                                      model.joint_names)
    return model.with_regime_defaults(source, f, np.arange(100) / (100.0 * f), speed)


def trim_wingbeat(*, model="calypte_anna_free_hover", kinematics=None,
             solve=("frequency", "pitch_shift", "pitch_phase"), free=("x", "z", "pitch"),
             speed: float = 0.0, initial_guess: dict | None = None, tolerance: float = 1e-9,
             accuracy: float = 1e-10, samples: int = 400, max_iterations: int = 30,
             fd_step: float = 1e-6, minimize: str | None = None,
             time_budget: float = 300.0, stored_start: bool = True) -> TrimResult:
    """Solve for the periodic wingbeat of a free body (module docstring).

    model: a bundled name, a folder or a model.toml (:func:`~flight_systems.models.model.load_model`)
    kinematics: a kinematics TOML file; None: the model's ``kinematics.toml``. Its
        [experiment] body_pitch is the initial body angle.
    solve: the parameters to solve for: frequency, body_pitch, pitch_shift, pitch_phase,
        pitch_amplitude, stroke_amplitude or '<joint key>.<field>' of the kinematics file
        (e.g. 'stroke.a[1]'); besides them the free rates at t = 0 are unknowns. The system
        must be square: len(solve) + len(free) = 2 len(free).
    free: free coordinates of the root
        (:data:`~flight_systems.wingbeat.free_body.FREE_COORDINATES`); the others are held
    speed: U, forward flight speed along x [m/s] (x must then be free)
    initial_guess: {parameter: value in SI [Hz, rad]} replacing the file's values, and
        optionally {'v_<coordinate>': initial rate}
    tolerance: stop when max |residual| <= tolerance; accuracy: DOP853's rtol (atol
        1e-3 of it); samples: per wingbeat for powers, forces and excursion
    fd_step: relative finite-difference step of the Jacobian (absolute for zero values)
    minimize: one of ``solve`` to make as small as periodicity allows (e.g. the lowest
        hovering frequency); ``solve`` then holds one parameter more than the square
        system (the extra freedom); scipy's SLSQP with the periodicity residuals as
        equality constraints, from a periodic start found by least squares
    time_budget: wall-clock seconds for the whole solve (every integration checks it: a
        guess far from any periodic wingbeat, e.g. frequency = 1 Hz for a hummingbird, can
        keep DOP853 busy for hours); spent, a
        :class:`~flight_systems.util.limits.BudgetExhausted` (a ValueError) names it with
        the iterations done and the periodicity error reached. Progress (integrations,
        error) is logged every :data:`~flight_systems.util.limits.PROGRESS_SECONDS` s on
        the ``flight_systems`` logger.
    stored_start: with no ``initial_guess``, ``kinematics`` or ``minimize`` given, start from
        the model folder's stored trim of this problem (:func:`stored_trim`) when there is one;
        False: from the kinematics file's values (e.g. the peer's guesses)
    The iteration budget is ``max_iterations`` function evaluations of each stage.
    """
    t_start = _time.perf_counter()
    from scipy.optimize import least_squares

    require_positive("tolerance", tolerance)
    require_positive("accuracy", accuracy)
    require_int_at_least("samples", samples, 16)
    require_int_at_least("max_iterations", max_iterations, 1)
    require_positive("fd_step", fd_step)
    deadline = Deadline(time_budget, "time_budget")

    m = model if isinstance(model, Model) else load_model(model)
    kin_path = Path(kinematics) if kinematics is not None else (
        m.description.directory / "kinematics.toml" if m.description.directory else None)
    if kin_path is None or not kin_path.is_file():
        raise FileNotFoundError(f"kinematics = {str(kin_path)!r} does not exist")
    if kin_path.suffix.lower() != ".toml":
        raise ValueError(f"kinematics = {str(kin_path)!r} is not allowed: trim needs a TOML "
                         "schedule (its parameters are solved for)")
    speed = require_finite("speed", speed)
    if speed < 0:
        raise ValueError(f"speed = {speed!r} m/s is not allowed: it must be >= 0")
    check_range("speed", speed, (0.0, SPEED_LIMIT), "m/s",
                "incompressible (Mach < 0.3) flight speeds", force=None)
    m = trim_aerodynamics(m, kin_path, speed)
    cycle = FreeCycle(m, free, accuracy=accuracy)
    if speed > 0 and "x" not in cycle.free:
        raise ValueError(f"speed = {speed!r} m/s is not allowed without x among the free "
                         "coordinates")
    labels = tuple(solve)
    solve = tuple(canonical(p) for p in solve)
    if len(set(solve)) != len(solve):
        raise ValueError(f"solve = {','.join(solve)!r} is not allowed: a parameter repeats")
    k = len(cycle.free)
    extra = 0 if minimize is None else 1
    if minimize is not None and canonical(minimize) not in solve:
        raise ValueError(f"minimize = {minimize!r} is not allowed: it must be one of solve "
                         f"({', '.join(labels)})")
    if len(solve) != k + extra:
        raise ValueError(f"solve = {','.join(labels)!r} is not allowed: with {k} free "
                         f"coordinates ({','.join(cycle.free)}) give {k + extra} parameters, so "
                         f"that the {2 * k} periodicity conditions meet {2 * k + extra} unknowns"
                         + (" (one more than the square system, to minimize)" if extra else ""))
    if "body_pitch" in solve and "pitch" not in cycle.free:
        raise ValueError("solve = body_pitch is not allowed unless pitch is free")
    params = KinematicParameters(read_toml(kin_path), kin_path.name, load_experiment(kin_path))
    for p in solve:
        params.get(p)          # a clear error for an unknown parameter
    guess = dict(initial_guess or {})
    start = "initial guess" if initial_guess else "kinematics file"
    if stored_start and initial_guess is None and kinematics is None and minimize is None:
        stored = stored_trim(m, solve, cycle.free, speed)
        if stored is not None:
            guess, start = stored, f"stored trim ({TRIMS_FILE})"
    v0 = np.zeros(k)
    if "x" in cycle.free:
        v0[cycle.free.index("x")] = speed
    for key, value in guess.items():
        if key.startswith("v_") and key[2:] in cycle.free:
            v0[cycle.free.index(key[2:])] = require_finite(key, value)
        else:
            params.set(key, require_finite(key, value))

    def unpack(z):
        vals = dict(zip(solve, z[k:]))
        kp = KinematicParameters(params.doc, params.name, params.experiment)
        for p, val in vals.items():
            kp.set(p, val)
        freq = kp.frequency()
        if not np.isfinite(freq) or freq <= 0:
            raise ValueError(f"frequency = {freq!r} Hz reached during the solve: not allowed")
        src = kinematics_from_document(kp.doc, kin_path.name, kin_path.parent, m.joint_names)
        return src, freq, kp.get("body_pitch"), z[:k], kp

    history = []
    last_report = [deadline.elapsed()]
    lag_start = {}   # the last nominal run's periodic Wagner start (a warm start)

    def integrate(sources, freqs, bp, v0s, samples=None):
        """cycle.integrate within the time budget; with a Wagner lag, from the start that
        brings each run's lag back to itself (:func:`~flight_systems.aerodynamics.terms.settle_lag`;
        the samples, if asked for, from the settled start)."""
        lag = cycle.lag
        if lag is None:
            return budgeted(sources, freqs, bp, v0s, samples=samples)

        def run(start, with_samples=False):
            out = budgeted(sources, freqs, bp, v0s, lag0s=start,
                           samples=samples if with_samples else None)
            return (np.array([r["lagT"] for r in out]), np.array([r["distance"] for r in out]),
                    out)

        start = (np.array([lag_start["nominal"]] * len(sources)) if lag_start
                 else cycle.held_lag_starts(sources, freqs, bp, v0s))
        out, start, change = settle_lag(
            lag, run, start, tolerance=tolerance, accuracy=cycle.accuracy,
            what=f"trim of {m.name!r}",
            final=None if samples is None else (lambda y: run(y, True)))
        lag_start["nominal"] = start[0]
        for r in out:
            r["lag_periodicity"] = change
        return out

    def budgeted(*args, **kw):
        """cycle.integrate within the time budget; its exhaustion said with the progress."""
        try:
            out = cycle.integrate(*args, deadline=deadline, **kw)
        except BudgetExhausted:
            done = (f"after {len(history)} integrations, periodicity error "
                    f"{history[-1]:.3g} > tolerance {tolerance:g}" if history else
                    "before the first integration ended")
            raise BudgetExhausted(
                f"trim of {m.name!r}: time_budget = {time_budget:g} s used up {done}; raise "
                f"time_budget (--time-budget) or start nearer a periodic wingbeat (--guess, "
                f"e.g. the frequency of the kinematics file)") from None
        if deadline.elapsed() - last_report[0] >= PROGRESS_SECONDS and history:
            last_report[0] = deadline.elapsed()
            log.info("trim of %s: %d integrations, periodicity error %.3g (%.0f s of "
                     "time_budget = %g s)", m.name, len(history), history[-1],
                     deadline.elapsed(), time_budget)
        return out

    z0 = np.concatenate([v0, [params.get(p) for p in solve]])
    steps = np.where(z0 != 0.0, fd_step * np.abs(z0), fd_step)
    cache = {}

    def evaluate(z):
        """Residuals at z and, in the same stacked integration, at z + h e_i (Jacobian)."""
        key = z.tobytes()
        if key in cache:
            return cache[key]
        Z = [z] + [z + h * e for h, e in zip(steps, np.eye(z.size))]
        runs = [unpack(x) for x in Z]
        if len({r[2] for r in runs}) == 1:
            res = integrate([r[0] for r in runs], [r[1] for r in runs], runs[0][2],
                            [r[3] for r in runs])
        else:   # body_pitch among the unknowns: one integration per body angle
            res = [integrate([r[0]], [r[1]], r[2], [r[3]])[0] for r in runs]
        R = np.array([_residuals(cycle, run, speed) for run in res])
        jac = ((R[1:] - R[0]) / steps[:, None]).T
        cache.clear()
        cache[key] = (R[0], jac)
        return cache[key]

    fine_accuracy = cycle.accuracy

    class Close(Exception):
        """Coarse stage done: the residual is at the coarse integration's level."""

    def fun(z):
        r = evaluate(z)[0]
        history.append(float(np.max(np.abs(r))))
        if history[-1] <= COARSE_TOLERANCE:
            raise Close(z.copy())
        return r

    # with minimize: first the square system, the minimized parameter held at its start
    keep = np.ones(z0.size, bool)
    if minimize is not None:
        keep[k + solve.index(canonical(minimize))] = False

    def full(x):
        z = z0.copy()
        z[keep] = x
        return z

    def coarse(z_start):
        """1. coarse integration (rtol COARSE_ACCURACY): least squares from z_start (and,
        with minimize, SLSQP along the periodic solutions), the Jacobian by forward
        differences in the same stacked integration as the residuals. Returns z and the
        Jacobian there."""
        cycle.accuracy = max(fine_accuracy, COARSE_ACCURACY)
        try:
            sol = least_squares(lambda x: fun(full(x)), z_start[keep],
                                jac=lambda x: evaluate(full(x))[1][:, keep], method="trf",
                                x_scale="jac", xtol=1e-12, ftol=1e-12, gtol=1e-12,
                                max_nfev=max_iterations)
            z = full(sol.x)
        except Close as done:
            z = done.args[0]
        if minimize is not None:   # along the periodic solutions, the smallest parameter
            from scipy.optimize import minimize as slsqp

            i_obj = k + solve.index(canonical(minimize))
            scale = np.maximum(np.abs(z), 1e-2)
            grad = np.zeros(z.size)
            grad[i_obj] = 1.0
            bounds = [(None, None)] * z.size
            if "frequency" in solve:   # keep the frequency within a factor 2 of the start
                i_f = k + solve.index("frequency")
                bounds[i_f] = (0.5 * z[i_f] / scale[i_f], 2.0 * z[i_f] / scale[i_f])
            opt = slsqp(lambda x: x[i_obj], z / scale, jac=lambda x: grad,
                        method="SLSQP", bounds=bounds,
                        constraints=[{"type": "eq", "fun": lambda x: evaluate(x * scale)[0],
                                      "jac": lambda x: evaluate(x * scale)[1] * scale}],
                        options={"maxiter": max_iterations, "ftol": 1e-10})
            z = opt.x * scale
            history.append(float(np.max(np.abs(evaluate(z)[0]))))
        jac = evaluate(z)[1]
        cycle.accuracy = fine_accuracy
        return z, jac

    def fine_run(z, with_samples):
        """One wingbeat at the requested accuracy (with the samples the result reports when
        with_samples: they come from the very integration whose residual is reported)."""
        src, freq, bp, vstart, kp = unpack(z)
        run = integrate([src], [freq], bp, [vstart], samples=samples if with_samples else None)[0]
        r = _residuals(cycle, run, speed)
        history.append(float(np.max(np.abs(r))))
        return r, run, (src, freq, bp, vstart, kp)

    jac, z, after_coarse = None, z0, False
    if start.startswith("stored"):
        # from a stored solution: the fine wingbeat first; the coarse Jacobian only if needed
        log.info("trim of %s: from the stored trim in %s, one wingbeat at rtol %g", m.name,
                 TRIMS_FILE, fine_accuracy)
        r, run, state = fine_run(z, True)
        if history[-1] > STORED_NEAR:   # the model changed since: solve from the stored start
            (z, jac), after_coarse = coarse(z), True
        elif history[-1] > tolerance:
            cycle.accuracy = max(fine_accuracy, COARSE_ACCURACY)
            jac = evaluate(z)[1]
            cycle.accuracy = fine_accuracy
            z = z - np.linalg.lstsq(jac, r, rcond=None)[0]
    else:
        (z, jac), after_coarse = coarse(z), True
    iterations = len(history)
    # 2. fine integration: chord-Newton steps with the coarse Jacobian, one wingbeat each.
    #    The first after the coarse stage starts from a residual at the coarse integration's
    #    error (~1e-8 at rtol 1e-7), above a fine tolerance: it is integrated without the
    #    samples unless the coarse residual is already within the tolerance.
    if jac is not None:
        for n_fine in range(max_iterations):
            with_samples = not (after_coarse and n_fine == 0 and history[-1] > tolerance)
            r, run, state = fine_run(z, with_samples)
            iterations += 1
            if history[-1] <= tolerance:
                if not with_samples:
                    r, run, state = fine_run(z, True)   # the same wingbeat, sampled
                    iterations += 1
                break
            z = z - np.linalg.lstsq(jac, r, rcond=None)[0]
    src, freq, bp, vstart, kp = state
    err = history[-1]
    if not err <= tolerance:
        raise ValueError(f"trim of {m.name!r}: not periodic after {iterations} integrations "
                         f"(periodicity error {err:.3g} > tolerance {tolerance:g}); try another "
                         "initial guess")
    T = run["period"]
    weight = m.weight
    mean_force = run["yT"][2 * k:2 * k + 3] / T / weight   # quadrature state: ∫F dt over T
    P = run["joint_power"]                          # (n, joints) [W]
    mass = m.total_mass
    power = {"no_storage": float(np.sum(np.mean(np.maximum(P, 0.0), axis=0)) / mass),
             "perfect_storage": float(np.sum(np.mean(P, axis=0)) / mass),
             "per_joint_net": float(np.sum(np.maximum(np.mean(P, axis=0), 0.0)) / mass)}
    rp = run["root_position"] - speed * run["time"][:, None] * np.array([1.0, 0.0, 0.0])
    states = run["states"]
    pitch = (states[:, cycle.free.index("pitch")] if "pitch" in cycle.free
             else np.full(states.shape[0], bp))
    excursion = {c: float(np.ptp(rp[:, i])) for i, c in enumerate(TRANSLATIONS)}
    excursion["pitch"] = float(np.ptp(pitch))
    return TrimResult(
        model=m.name, free=cycle.free, speed=speed, wingbeat_frequency_hz=float(freq),
        solved={p: float(val) for p, val in zip(labels, z[k:])},
        initial_velocity=dict(zip(cycle.free, map(float, vstart))),
        periodicity_error=err,
        mean_force_per_weight=dict(zip(("x", "y", "z"), map(float, mean_force))),
        power_w_per_kg=power, body_excursion=excursion,
        solve_time_s=_time.perf_counter() - t_start, iterations=int(iterations),
        minimized=minimize, start=start,
        residual_history=history,
        time=run["time"], positions=states[:, :k], velocities=states[:, k:],
        joint_power=P, aerodynamic_force=run["force"], kinematics_document=kp.doc,
        lag_periodicity=run.get("lag_periodicity"))

