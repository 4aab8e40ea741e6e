"""Holding a free hover: a discrete LQR per wingbeat on the wingbeat-to-wingbeat map.

The plant is the free hover of :func:`flight_systems.wingbeat.trim.trim_wingbeat`: the root
free in x, z and pitch (the sagittal plane), the wings prescribed by
:class:`~flight_systems.control.modulated.ModulatedKinematics` about the trimmed wingbeat.
Its input is three symmetric modulation channels (both wings alike), held over a wingbeat:

    u = [Δa, Δφ, Δη]: stroke amplitude scale, stroke bias [rad], pitch bias [rad]

(the frequency channel is left at zero so that every wingbeat lasts T = 1/f). A change of
u is blended over ``blend_fraction`` of the wingbeat from the previous wingbeat's value
(:class:`ModulatedKinematics`' septic smoothstep), so the next state depends on u_(k-1) as
well as u_k. The wingbeat-to-wingbeat (Poincaré) map therefore acts on the augmented state

    z_k = [x, z, θ, ẋ, ż, θ̇ at t = kT;  u_(k-1)],   z_(k+1) = F(z_k, u_k),

linearised about the trimmed limit cycle (z* = [0, 0, χ, v*; 0], u* = 0; χ the body
angle, v* the trim's initial rates) by central finite differences of one-wingbeat flights,
all 2 (9 + 3) + 1 of them in one stacked integration of
:class:`~flight_systems.wingbeat.free_body.FreeCycle` (scipy's DOP853 on the free-coordinate
equations M_ff v̇_f = −b_f − M_fp q̈_p; the prescribed joints follow the modulated wingbeat
exactly): δz_(k+1) = A δz_k + B δu_k. A discrete LQR (Drake's
``DiscreteTimeLinearQuadraticRegulator``, cost Σ δzᵀ Q δz + δuᵀ R δu) gives
δu_k = −K δz_k, applied once per wingbeat through the modulation port and clipped to the
modulation limits; the closed loop is flown on the nonlinear free-body equations, one
wingbeat at a time.

Errors are measured against the trimmed cycle at the same phase of the wingbeat: the
position error |p(t) − p*(t mod T)| [m] of the root's x, z and the pitch error [rad]
sampled ``samples`` times per wingbeat. Work per wingbeat as in
:mod:`flight_systems.wingbeat.trim` (no_storage: Σ_joints ∫ max(τ q̇, 0) dt;
perfect_storage: Σ_joints ∫ τ q̇ dt), per body mass, over the closed-loop flight.
SI units; angles in rad (the summary's in degrees).
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import numpy as np

from ..kinematics import KinematicsSource
from ..util.validation import (require_finite, require_int_at_least, require_positive,
                               require_range)
from .modulated import DEFAULT_LIMITS, ModulatedKinematics

#: The controller's input channels (applied to both wings alike).
INPUTS = ("stroke_amplitude_scale", "stroke_bias", "pitch_bias")
#: The map's body state at the start of a wingbeat (then u_(k-1), :data:`INPUTS`).
STATE = ("x", "z", "pitch", "x_rate", "z_rate", "pitch_rate")
FREE = ("x", "z", "pitch")


def wing_modulation(u, wings: int) -> np.ndarray:
    """The ModulatedKinematics command of the symmetric inputs ``u`` (:data:`INPUTS`): the
    same three channels on each of ``wings`` wings and no frequency change, (4 wings,)."""
    return np.tile(np.concatenate([np.asarray(u, float), [0.0]]), wings)


class HeldModulation(KinematicsSource):
    """One wingbeat (t in [0, T], phase 0 at t = 0) of a :class:`ModulatedKinematics` whose
    modulation moves from ``start`` to ``target`` (4 per wing, clipped to the system's
    limits) at t = 0: the system's own :meth:`ModulatedKinematics.motion`, so the batch
    path flies exactly the wingbeat the Diagram's kinematics system produces."""

    def __init__(self, system: ModulatedKinematics, start, target):
        self._system = system
        self._ctx = system.CreateDefaultContext()
        lim = system.limits
        start = np.clip(np.asarray(start, float), -lim, lim)
        target = np.clip(np.asarray(target, float), -lim, lim)
        nw = lim.size // 4
        self._ctx.SetDiscreteState(np.concatenate([start, target, np.zeros(nw), [0.0]]))

    @property
    def joint_names(self):
        return self._system.source.joint_names

    @property
    def period(self):
        return self._system.source.period

    @property
    def twist_count(self) -> int:
        return self._system.source.twist_count

    def twist(self, t):
        return self._system.source.twist(t)   # no frequency modulation: phase = t

    def evaluate(self, t):
        t = np.atleast_1d(np.asarray(t, float))
        n = len(self.joint_names)
        out = np.empty((3, t.size, n))
        for i, tk in enumerate(t):
            self._ctx.SetTime(float(tk))
            out[:, i] = self._system.motion(self._ctx)
        return out[0], out[1], out[2]


@dataclass
class WingbeatMap:
    """The linearised wingbeat-to-wingbeat map δz_(k+1) = A δz_k + B δu_k (module
    docstring): z = [:data:`STATE`; u_(k-1)], u = :data:`INPUTS`.

    z_trim: the fixed point [m, rad, m/s, rad/s; -]; frequency [Hz]; body_pitch χ [rad];
    fixed_point_error: |F(z*, 0) − z*| per state (the trim's periodicity, SI)
    """

    A: np.ndarray
    B: np.ndarray
    z_trim: np.ndarray
    frequency: float
    body_pitch: float
    fixed_point_error: np.ndarray
    steps: np.ndarray
    solve_time_s: float

    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of the body-state block A[:6, :6] (the open loop's Floquet
        multipliers), sorted by decreasing modulus."""
        w = np.linalg.eigvals(self.A[:6, :6])
        return w[np.argsort(-np.abs(w))]


class HoverPlant:
    """One-wingbeat flights of the free hover about its trim (module docstring).

    model: a :class:`~flight_systems.models.model.Model`; trim: its
    :class:`~flight_systems.wingbeat.trim.TrimResult` (free x, z, pitch);
    blend_fraction: of the wingbeat over which a new modulation is blended in (0, 1];
    limits: |m| limits of the modulation channels (:data:`~flight_systems.control.modulated.DEFAULT_LIMITS`);
    accuracy: DOP853's rtol; samples: per wingbeat, for errors and powers
    """

    def __init__(self, model, trim, *, blend_fraction: float = 0.5, limits=DEFAULT_LIMITS,
                 accuracy: float = 1e-8, samples: int = 40):
        from ..kinematics.fileformat import kinematics_from_document
        from ..kinematics.sources import WingJointNames
        from ..wingbeat.free_body import FreeCycle

        if tuple(trim.free) != FREE:
            raise ValueError(f"trim.free = {','.join(trim.free)!r} is not allowed: the hover "
                             f"controller needs a trim with free = {','.join(FREE)}")
        if trim.speed != 0.0:
            raise ValueError(f"trim.speed = {trim.speed!r} m/s is not allowed: give a hover trim")
        self.model, self.trim = model, trim
        self.samples = require_int_at_least("samples", samples, 4)
        source = kinematics_from_document(trim.kinematics_document, "kinematics.toml",
                                          model.description.directory, model.joint_names)
        wings = []
        for w in model.wings.values():
            joints = tuple(w.joints)
            if len(joints) == 2:
                wings.append(WingJointNames(joints[0], None, joints[1]))
            elif len(joints) == 3:
                wings.append(WingJointNames(*joints))
            else:
                raise ValueError(f"model {model.name!r}: wing joints {joints!r} are not "
                                 "allowed: give (stroke, pitch) or (stroke, deviation, pitch)")
        self.nominal = source
        self.wing_joints = tuple(wings)
        self.system = ModulatedKinematics(source, wings, blend_fraction=require_range(
            "blend_fraction", blend_fraction, 0.0, 1.0, low_open=True), limits=limits)
        self.wings = len(wings)
        self.limits = np.asarray(limits, float)[:3]
        self.frequency = float(trim.wingbeat_frequency_hz)
        self.period = 1.0 / self.frequency
        self.body_pitch = float(trim.positions[0, 2])
        v = trim.initial_velocity
        self.z_trim = np.array([0.0, 0.0, self.body_pitch, v["x"], v["z"], v["pitch"]])
        self.cycle = FreeCycle(model, FREE, accuracy=require_positive("accuracy", accuracy))
        # the trimmed cycle at the sample phases (the reference of the errors)
        ref = self.fly(self.z_trim[None], np.zeros((1, 3)), np.zeros((1, 3)), samples=True)
        self.reference = ref["states"][0]


    def fly(self, states, u_prev, u, *, samples: bool = False) -> dict:
        """One wingbeat of each of K runs in one stacked integration: run j starts at
        ``states[j]`` (:data:`STATE`, absolute) with the modulation moving from
        ``u_prev[j]`` to ``u[j]``. Returns ``next`` (K, 6) and with ``samples`` the free
        states (K, n, 6) and joint powers (K, n, joints) at t = i T / n."""
        states = np.atleast_2d(np.asarray(states, float))
        K = states.shape[0]
        sources = [HeldModulation(self.system, wing_modulation(a, self.wings),
                                  wing_modulation(b, self.wings))
                   for a, b in zip(np.atleast_2d(u_prev), np.atleast_2d(u))]
        q0 = states[:, :3] - np.array([0.0, 0.0, self.body_pitch])
        runs = self.cycle.integrate(sources, [self.frequency] * K, self.body_pitch,
                                    states[:, 3:], q0s=q0,
                                    samples=self.samples if samples else None)
        out = {"next": np.array([r["yT"][:6] for r in runs])}
        if samples:
            out["states"] = np.array([r["states"] for r in runs])
            out["joint_power"] = np.array([r["joint_power"] for r in runs])
        return out

    def linearise(self, *, steps=None) -> WingbeatMap:
        """A, B of the map by central differences (module docstring). steps: of z (9) and u
        (3); default 1e-4 m and 1e-3 rad, rates those over T/4, 1e-3 of each input."""
        t0 = _time.perf_counter()
        T = self.period
        h = (np.array([1e-4, 1e-4, 1e-3, 4e-4 / T, 4e-4 / T, 4e-3 / T] + [1e-3] * 6)
             if steps is None else np.asarray(steps, float))
        if h.shape != (12,) or not np.all(np.isfinite(h)) or np.any(h <= 0):
            raise ValueError(f"steps = {steps!r} is not allowed: give 12 positive numbers")
        base = np.concatenate([self.z_trim, np.zeros(6)])   # [state, u_prev, u]
        rows = [base]
        for i in range(12):
            for s in (1.0, -1.0):
                p = base.copy()
                p[i] += s * h[i]
                rows.append(p)
        rows = np.array(rows)
        nxt = self.fly(rows[:, :6], rows[:, 6:9], rows[:, 9:12])["next"]
        znext = np.concatenate([nxt, rows[:, 9:12]], axis=1)   # z_(k+1) = [x, u_k]
        D = (znext[1::2] - znext[2::2]) / (2 * h[:, None])     # (12, 9): d z_(k+1) / d [z, u]
        return WingbeatMap(A=D[:9].T, B=D[9:].T, z_trim=self.z_trim, frequency=self.frequency,
                           body_pitch=self.body_pitch,
                           fixed_point_error=np.abs(nxt[0] - self.z_trim), steps=h,
                           solve_time_s=_time.perf_counter() - t0)


def lqr_weights(period: float, *, position_scale: float = 1e-3,
                pitch_scale: float = np.radians(1.0), input_scale: float = 0.05):
    """Bryson's rule Q, R of the augmented state (module docstring): positions over
    ``position_scale`` [m], pitch over ``pitch_scale`` [rad], rates over the scale per
    wingbeat (scale / T), the previous inputs and the inputs over ``input_scale``."""
    T = period
    scales = np.array([position_scale, position_scale, pitch_scale, position_scale / T,
                       position_scale / T, pitch_scale / T] + [input_scale] * 3)
    return np.diag(1.0 / scales ** 2), np.eye(3) / input_scale ** 2


def hover_gain(plant, wmap: WingbeatMap | None = None, *, position_scale: float,
               pitch_scale: float, input_scale: float) -> tuple:
    """(map, gain K) of a :class:`HoverPlant`: ``wmap`` (linearised here when None) and the
    LQR gain of :func:`design_lqr` with :func:`lqr_weights` (scales in [m], [rad], [-, rad])."""
    if wmap is None:
        wmap = plant.linearise()
    Q, R = lqr_weights(plant.period, position_scale=position_scale, pitch_scale=pitch_scale,
                       input_scale=input_scale)
    return wmap, design_lqr(wmap, Q, R)[0]


def design_lqr(wmap: WingbeatMap, Q, R):
    """Drake's ``DiscreteTimeLinearQuadraticRegulator`` on (A, B, Q, R): (K, S)."""
    from pydrake.systems.controllers import DiscreteTimeLinearQuadraticRegulator

    K, S = DiscreteTimeLinearQuadraticRegulator(wmap.A, wmap.B, Q, R)
    return np.asarray(K), np.asarray(S)


@dataclass
class HoverControlResult:
    """Open and closed loop from one perturbed start (SI; :meth:`summary` in the CLI's units).

    start: per wingbeat start k = 0..n, the body states (n + 1, 6) of each flight;
    modulation: the closed loop's inputs u_k (n, 3); position_error / pitch_error: per
    sample of each flight (n samples per wingbeat) [m, rad]
    """

    model: str
    wingbeats: int
    frequency_hz: float
    perturbation: dict
    gain: np.ndarray
    eigenvalues_open: np.ndarray
    eigenvalues_closed: np.ndarray
    modulation_limits: np.ndarray
    open_start: np.ndarray
    closed_start: np.ndarray
    modulation: np.ndarray
    time: np.ndarray
    open_position_error: np.ndarray
    closed_position_error: np.ndarray
    open_pitch_error: np.ndarray
    closed_pitch_error: np.ndarray
    power_w_per_kg: dict
    trim_time_s: float
    linearise_time_s: float
    solve_time_s: float
    wmap: WingbeatMap = field(repr=False, default=None)

    def summary(self) -> dict:
        """The CLI's JSON object: ``*_max_*`` over the whole flight, ``closed_loop_final_*``
        the largest over the last wingbeat, ``open_loop_final_*`` at the end of the flight,
        ``open_loop_growth`` the open loop's largest position error over its start value;
        errors in m and degrees (module docstring); multipliers |λ| of A and of A − B K."""
        n = self.time.size
        per = n // self.wingbeats
        last = slice(n - per, n)
        lim = self.modulation_limits
        return {
            "model": self.model, "wingbeats": self.wingbeats,
            "wingbeat_frequency_hz": self.frequency_hz,
            "perturbation": dict(self.perturbation),
            "open_loop_final_error_m": float(self.open_position_error[-1]),
            "open_loop_final_pitch_error_deg": float(np.degrees(self.open_pitch_error[-1])),
            "open_loop_growth": float(np.max(self.open_position_error)
                                      / max(self.open_position_error[0], 1e-300)),
            "closed_loop_max_error_m": float(np.max(self.closed_position_error)),
            "closed_loop_final_error_m": float(np.max(self.closed_position_error[last])),
            "closed_loop_max_pitch_error_deg": float(np.degrees(np.max(self.closed_pitch_error))),
            "closed_loop_final_pitch_error_deg": float(np.degrees(np.max(
                self.closed_pitch_error[last]))),
            "max_modulation": dict(zip(INPUTS, map(float, np.max(np.abs(self.modulation), 0)))),
            "modulation_limits": dict(zip(INPUTS, map(float, lim))),
            "open_loop_multipliers_abs": [float(v) for v in np.abs(self.eigenvalues_open)],
            "closed_loop_multipliers_abs": [float(v) for v in np.abs(self.eigenvalues_closed)],
            "power_w_per_kg": dict(self.power_w_per_kg),
            "trim_time_s": self.trim_time_s, "linearise_time_s": self.linearise_time_s,
            "solve_time_s": self.solve_time_s,
        }


def hover_model(model, kinematics=None):
    """The model the hover controller flies: ``model`` (a name, folder or
    :class:`~flight_systems.models.model.Model`) with the ``[aerodynamics]`` keys it leaves
    out chosen as its hover trim chooses them
    (:func:`~flight_systems.wingbeat.trim.trim_aerodynamics`, from ``kinematics`` or the
    model folder's ``kinematics.toml``). The wingbeat-to-wingbeat map's state is the body's
    alone, so a Wagner lag (whose states would carry over from one wingbeat to the next) is
    refused, named or chosen, with an error naming ``circulation_lag``."""
    from pathlib import Path

    from ..models.model import Model, load_model
    from ..wingbeat.trim import trim_aerodynamics

    m = model if isinstance(model, Model) else load_model(model)
    named = "circulation_lag" in m.description.aerodynamics
    d = m.description.directory
    path = Path(kinematics) if kinematics is not None else (
        None if d is None else d / "kinematics.toml")
    if path is not None and path.is_file() and path.suffix.lower() == ".toml":
        m = trim_aerodynamics(m, path, 0.0)
    if m.description.surfaces and m.aero_settings().circulation_lag is not None:
        raise ValueError(f"{m.name} [aerodynamics] circulation_lag = \"wagner\" "
                         f"({'named in the model' if named else 'chosen by the flight regime'}) "
                         "is not allowed in hover control: the wingbeat map carries the body's "
                         "state only, not the lag's; give circulation_lag = \"none\" "
                         "(--aero circulation_lag=none)")
    return m


def simulate(*, model="calypte_anna_free_hover", kinematics=None, wingbeats: int = 50,
             perturb_x: float = 0.005, perturb_z: float = 0.0, perturb_pitch: float = np.radians(5.0),
             initial_guess: dict | None = None, blend_fraction: float = 0.5,
             limits=DEFAULT_LIMITS, position_scale: float = 1e-3,
             pitch_scale: float = np.radians(1.0), input_scale: float = 0.05,
             accuracy: float = 1e-8, samples: int = 40, trim=None, wmap: WingbeatMap | None = None) -> HoverControlResult:
    """Trim, linearise, design the LQR and fly both loops (module docstring).

    model, kinematics, initial_guess: as :func:`~flight_systems.wingbeat.trim.trim_wingbeat`
        (free x, z, pitch; frequency, pitch shift and phase solved; without kinematics and
        initial_guess, the solve starts at the trim stored in the model folder's
        ``trims.toml`` for this problem, :func:`~flight_systems.wingbeat.trim.stored_trim`,
        when there is one); or ``trim`` (a
        :class:`~flight_systems.wingbeat.trim.TrimResult` of that model) to reuse one
    wingbeats: flown by each loop; perturb_x, perturb_z [m], perturb_pitch [rad]: added to
        the trimmed state at t = 0
    blend_fraction, limits: of the :class:`ModulatedKinematics` (limits of its four
        channels; the first three are the inputs')
    position_scale [m], pitch_scale [rad], input_scale [-, rad]: :func:`lqr_weights`
    accuracy: DOP853's rtol; samples: per wingbeat (errors, power)
    wmap: a :class:`WingbeatMap` of the same trim to reuse (else linearised here)
    """
    t_start = _time.perf_counter()
    from ..wingbeat.trim import trim_wingbeat

    wingbeats = require_int_at_least("wingbeats", wingbeats, 1)
    perturb = np.array([require_finite("perturb_x", perturb_x),
                        require_finite("perturb_z", perturb_z),
                        require_finite("perturb_pitch", perturb_pitch)])
    for name, v, cap in (("perturb_x", perturb[0], 0.05), ("perturb_z", perturb[1], 0.05),
                         ("perturb_pitch", perturb[2], np.radians(30.0))):
        if abs(v) > cap:
            raise ValueError(f"{name} = {v!r} is not allowed: |{name}| must be <= {cap:g} "
                             "(a small perturbation of the trimmed hover)")
    if not np.any(perturb):
        raise ValueError("perturb_x = perturb_z = perturb_pitch = 0 is not allowed: give a "
                         "perturbation")
    require_positive("accuracy", accuracy)
    require_int_at_least("samples", samples, 4)
    require_range("blend_fraction", blend_fraction, 0.0, 1.0, low_open=True)
    for name, v in (("position_scale", position_scale), ("pitch_scale", pitch_scale),
                    ("input_scale", input_scale)):
        require_positive(name, v)
    m = hover_model(model, kinematics)
    t0 = _time.perf_counter()
    if trim is None:
        # without kinematics and initial_guess the solve starts at the model folder's stored
        # trim (trims.toml) when it has this problem's: one or two integrations
        trim = trim_wingbeat(model=m, kinematics=kinematics, free=FREE,
                             solve=("frequency", "pitch_shift", "pitch_phase"),
                             initial_guess=initial_guess, samples=samples)
    trim_time = _time.perf_counter() - t0
    plant = HoverPlant(m, trim, blend_fraction=blend_fraction, limits=limits,
                       accuracy=accuracy, samples=samples)
    wmap, K = hover_gain(plant, wmap, position_scale=position_scale, pitch_scale=pitch_scale,
                         input_scale=input_scale)
    lim = plant.limits
    z_star = np.concatenate([plant.z_trim, np.zeros(3)])
    ref = plant.reference                           # (samples, 6)
    runs = 2                                        # closed loop, open loop (u = 0)
    state = np.tile(plant.z_trim, (runs, 1))
    state[:, :3] += perturb
    u_prev = np.zeros((runs, 3))
    starts = [state.copy()]
    mods, pos_err, pitch_err, power = [], [], [], []
    for _ in range(wingbeats):
        dz = np.concatenate([state[0], u_prev[0]]) - z_star
        u = np.zeros((runs, 3))
        u[0] = np.clip(-K @ dz, -lim, lim)
        out = plant.fly(state, u_prev, u, samples=True)
        S = out["states"]                            # (runs, samples, 6)
        pos_err.append(np.hypot(S[:, :, 0] - ref[:, 0], S[:, :, 1] - ref[:, 1]))
        pitch_err.append(np.abs(S[:, :, 2] - ref[:, 2]))
        power.append(out["joint_power"][0])
        mods.append(u[0])
        state, u_prev = out["next"], u
        starts.append(state.copy())
    starts = np.array(starts)                        # (n + 1, runs, 6)
    pos_err = np.concatenate(pos_err, axis=1)
    pitch_err = np.concatenate(pitch_err, axis=1)
    # last sample: the end of the flight (the next wingbeat's start)
    end_pos = np.hypot(starts[-1, :, 0] - plant.z_trim[0], starts[-1, :, 1] - plant.z_trim[1])
    end_pitch = np.abs(starts[-1, :, 2] - plant.z_trim[2])
    pos_err = np.concatenate([pos_err, end_pos[:, None]], axis=1)
    pitch_err = np.concatenate([pitch_err, end_pitch[:, None]], axis=1)
    P = np.concatenate(power)                        # (n samples, joints) [W]
    mass = m.total_mass
    pw = {"no_storage": float(np.sum(np.mean(np.maximum(P, 0.0), axis=0)) / mass),
          "perfect_storage": float(np.sum(np.mean(P, axis=0)) / mass)}
    n = plant.samples
    time = np.concatenate([np.arange(wingbeats * n) / (n * plant.frequency),
                           [wingbeats / plant.frequency]])
    closed = np.linalg.eigvals(wmap.A - wmap.B @ K)
    return HoverControlResult(
        model=m.name, wingbeats=wingbeats, frequency_hz=plant.frequency,
        perturbation={"x_m": float(perturb[0]), "z_m": float(perturb[1]),
                      "pitch_deg": float(np.degrees(perturb[2]))},
        gain=K, eigenvalues_open=wmap.eigenvalues(),
        eigenvalues_closed=closed[np.argsort(-np.abs(closed))], modulation_limits=lim,
        open_start=starts[:, 1], closed_start=starts[:, 0],
        modulation=np.array(mods), time=time,
        open_position_error=pos_err[1],
        closed_position_error=pos_err[0],
        open_pitch_error=pitch_err[1],
        closed_pitch_error=pitch_err[0], power_w_per_kg=pw, trim_time_s=trim_time,
        linearise_time_s=wmap.solve_time_s, solve_time_s=_time.perf_counter() - t_start,
        wmap=wmap)
