"""One wingbeat pipeline: any model, any kinematics, body held or free, batch or Diagram.

:func:`simulate` analyses a :class:`~flight_systems.models.model.Model` driven by a
:class:`~flight_systems.kinematics.KinematicsSource` in a :class:`FlightCondition` and
returns a :class:`WingbeatResult`. Two methods give the same numbers (a test checks it):

- ``method="batch"``: body held, the plant's kinematics and inverse dynamics on all samples
  at once (the vectorised recursive Newton–Euler of
  :class:`~flight_systems.dynamics.held_tree.HeldTree`, Drake's calls sample by sample for a
  joint type it does not carry) and the blade-element loads on whole time series at once
  (:func:`~flight_systems.aerodynamics.evaluation.evaluate_surfaces`, or in blocks of samples
  by :func:`~flight_systems.aerodynamics.blocked.evaluate_surfaces_blocked` when the samples
  are independent and it carries every term asked for: the same numbers, less memory); body free, scipy's DOP853 on the free coordinates alone
  (the driver's split mass-matrix equations, no Diagram; a Wagner lag's states with them);
- ``method="diagram"``: the Drake Diagram — :class:`KinematicsSourceSystem` →
  :class:`PrescribedMotionDriver` → MultibodyPlant, with :class:`BladeElementAerodynamics`
  on the plant's applied-force port — evaluated at the sample times (body held: the state
  is the prescription, nothing to integrate) or evaluated along the integrated state (body
  free: the free coordinates alone integrated on the Diagram's plant, the prescribed joints
  on their prescription, a Wagner lag's states with them,
  :func:`~flight_systems.dynamics.free_flight.integrate_free_aerodynamic_states`; body held
  with a lag, Drake's Simulator on the lag's states; ``diagram_series(...,
  free_integrator="simulator")`` is the Simulator route throughout, which a test checks the
  first against).

Joint torques split as the driver's (Eqn 2.3 of Fan, Swartz & Breuer 2022; Drake's
inverse dynamics M v̇ + C v − τ_g = τ + τ_aero): inertial (M v̇ + C v), gravity (−τ_g),
aerodynamic (−τ_aero) and applied (none here). Per-joint power is τ_i q̇_i. The
aerodynamic hinge power of a wing is the power its joints put into the air,
P_hinge = −Σ_s (ω_s·M_s + v_s·F_s) over the wing's surfaces s, with ω_s, v_s the surface
link's angular velocity and origin velocity relative to the root body and F_s, M_s the
aerodynamic force and moment about the link origin; for one rigid wing on a fixed hinge it
is −M_hinge·ω (e.g. Ingersoll & Lentink 2018, Eqn A5e). With the body held it equals the
wing joints' Σ τ_aero,i q̇_i (a test), not −u·F (the power the air takes from each element,
which in forward flight also counts the work the freestream does).

Induced power (``induced_power``, :data:`INDUCED_POWER_FORCES`): the actuator-disk induced
power P_ind = κ_σ F^1.5 / sqrt(2 ρ A) (Ingersoll & Lentink 2018, Eqn A5b), applied as
induced drag, takes its vertical force F(t) from

- ``"own_lift"``: the wings' own quasi-steady vertical force at each sample;
- ``"weight_trace"``: the paper's in-vivo trace F(t) = 4 W sin²(2πft) · {1−χ downstroke,
  χ upstroke} (Eqn A9b), W and χ from the model's ``[aerodynamics]``
  ``weight_trace_weight`` (default m g) and ``weight_trace_upstroke_fraction``.

The model's ``[aerodynamics] induced_power_force`` sets the default (``"own_lift"`` when it
is absent), so Python and the CLI agree unless told otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..dynamics import power as analysis
from ..kinematics import KinematicsSource
from ..models.model import Model
from ..util.validation import require_finite, require_int_at_least, require_positive
from .paths import batch_series, diagram_series, free_batch_series

BODY_MODES = ("held", "free")
METHODS = ("batch", "diagram")
#: Where the induced power's vertical force comes from (module docstring).
INDUCED_POWER_FORCES = ("own_lift", "weight_trace")
__all__ = ["BODY_MODES", "INDUCED_POWER_FORCES", "METHODS", "FlightCondition", "WingbeatResult",
           "assemble_result", "default_kinematics", "induced_power_force",
           "kinematics_and_experiment", "simulate", "simulate_free_flight"]


@dataclass(frozen=True)
class FlightCondition:
    """The experiment: flight velocity and body attitude, all in the world frame W (z up).

    speed: U, flight speed through still air [m/s] (held body: the air moves at −U past
        it, as in a wind tunnel); climb_angle: flight-path angle γ above the horizontal [rad];
        the flight direction is (cos γ, 0, sin γ)
    body_pitch: nose-up attitude χ [rad]; body_roll: right wing down [rad]; body_yaw [rad]:
        X_WB rotation Rz(yaw) Ry(−pitch) Rx(roll) (Drake's Rz, Ry, Rx)
    stroke_plane_angle: β of the stroke plane to the horizontal [rad], positive when its
        front edge is lower (the downstroke moves forward and down; Ellington 1984,
        Dudley & Ellington 1990). Each wing's joint chain is tilted relative to the model
        as described by β + χ about the body's y axis through the hinge (:meth:`Model.sdf_text`);
        None keeps the model's own stroke plane (it then pitches with the body)
    roll_rate: the free body's initial angular velocity about its own x axis [rad/s]
    """

    speed: float = 0.0
    climb_angle: float = 0.0
    body_pitch: float = 0.0
    body_roll: float = 0.0
    body_yaw: float = 0.0
    stroke_plane_angle: float | None = None
    roll_rate: float = 0.0

    def __post_init__(self):
        for k in ("speed", "climb_angle", "body_pitch", "body_roll", "body_yaw", "roll_rate"):
            require_finite(k, getattr(self, k))
        if self.speed < 0:
            raise ValueError(f"speed = {self.speed!r} m/s is not allowed: it must be >= 0")
        if self.stroke_plane_angle is not None:
            require_finite("stroke_plane_angle", self.stroke_plane_angle)

    @property
    def flight_velocity(self) -> np.ndarray:
        """u_W, the body's velocity through still air [m/s]."""
        g = self.climb_angle
        return self.speed * np.array([np.cos(g), 0.0, np.sin(g)])

    @property
    def chain_tilt(self) -> float | None:
        """Tilt of the wing chains relative to the model as described [rad]."""
        if self.stroke_plane_angle is None:
            return None
        return self.stroke_plane_angle + self.body_pitch

    @property
    def angular_velocity_W(self) -> np.ndarray:
        """The free body's initial angular velocity w_WB in W [rad/s]."""
        return self.X_WB().rotation().matrix()[:, 0] * self.roll_rate

    def X_WB(self):
        from pydrake.math import RigidTransform, RollPitchYaw
        return RigidTransform(RollPitchYaw(self.body_roll, -self.body_pitch, self.body_yaw),
                              np.zeros(3))


@dataclass
class WingbeatResult(analysis.JointPowerSeries):
    """One analysis, sampled at ``time`` (SI units; n samples, J prescribed joints).

    q, v, a: joint angles, rates, accelerations (n, J), order ``joint_names``
    torque: τ per joint (n, J) [N m]; torque_parts: {inertial, gravity, aerodynamic,
        applied} → (n, J) (module docstring)
    surface_force, surface_moment: aerodynamic force and moment about each surface link's
        origin, in W, (S, n, 3) [N, N m], order ``surface_names``
    segment_force: body segments' force in W (B, n, 3) [N]
    hinge_power: {wing: (n,)} aerodynamic hinge power [W]; wing_joints: {wing: joints}
    body_position: p_WB of the root (n, 3) [m] (moves in free flight)

    With the body free (:func:`simulate` with body "free", or free flight of any plant,
    :func:`simulate_free_flight`) also:
    positions, velocities: the whole plant's q (n, nq) and v (n, nv), order
        ``position_names`` (the free coordinates among them: :attr:`free_position_names`)
    body_rpy: roll, pitch, yaw of the root body, RollPitchYaw of R_WB (n, 3) [rad]
    body_angular_velocity: the root's w_WB expressed in its own frame B, (p, q, r) body
        rates (n, 3) [rad/s]
    momentum: [angular momentum about ``momentum_point`` (None: the centre of mass);
        linear momentum] in W (n, 6) [kg m²/s, kg m/s]
    center_of_mass: p_WScm (n, 3) [m]
    """

    model: str
    condition: FlightCondition
    body: str
    method: str
    total_mass: float
    weight: float
    frequency: float
    time: np.ndarray
    joint_names: tuple
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    torque: np.ndarray
    torque_parts: dict
    surface_names: tuple
    surface_force: np.ndarray
    surface_moment: np.ndarray
    segment_force: np.ndarray
    hinge_power: dict
    wing_joints: dict
    body_position: np.ndarray
    extra: dict = field(default_factory=dict)
    position_names: tuple = ()
    positions: np.ndarray | None = None
    velocities: np.ndarray | None = None
    body_rpy: np.ndarray | None = None
    body_angular_velocity: np.ndarray | None = None
    momentum: np.ndarray | None = None
    center_of_mass: np.ndarray | None = None
    momentum_point: tuple | None = None
    induced_power: str = "own_lift"
    aero_power: dict = field(default_factory=dict)
    aero_force: dict = field(default_factory=dict)
    own_vertical_force: np.ndarray | None = None
    induced_vertical_force: np.ndarray | None = None
    surface_vertical_force: np.ndarray | None = None

    @property
    def free_position_names(self) -> tuple:
        """The plant positions not prescribed (free flight; () when not logged)."""
        return tuple(n for n in self.position_names if n not in self.joint_names)

    def position(self, name: str) -> np.ndarray:
        """One plant position over time, by its Drake name (e.g. ``"roll"``) [rad or m]."""
        if name not in self.position_names:
            raise ValueError(f"position = {name!r} is not allowed: the logged positions are "
                             f"{', '.join(self.position_names) or 'none'}")
        return self.positions[:, self.position_names.index(name)]

    @property
    def max_tracking_error(self) -> float:
        """Largest |q − q_prescribed| of the prescribed joints [rad or m] (0 when they are
        on their prescription by construction)."""
        return float(self.extra.get("tracking_error_rad", 0.0))


    @property
    def joint_power(self) -> np.ndarray:
        """τ_i q̇_i (n, J) [W]."""
        return self.torque * self.v

    @property
    def aerodynamic_force(self) -> np.ndarray:
        """Total aerodynamic force on the animal in W (n, 3) [N]."""
        return self.surface_force.sum(0) + (self.segment_force.sum(0) if len(self.segment_force)
                                            else 0.0)

    def summary(self) -> dict:
        """The ``flight-systems wingbeat --json`` object (README, "One wingbeat")."""
        m = self.total_mass
        F = np.mean(self.aerodynamic_force, axis=0)
        aero = sum(self.hinge_power.values(), np.zeros(self.time.size))
        return {
            "model": self.model,
            "body": self.body,
            "method": self.method,
            "induced_power": self.induced_power,
            "speed_m_per_s": self.condition.speed,
            "wingbeat_frequency_hz": self.frequency,
            "samples": int(self.time.size),
            "mean_force_n": dict(zip("xyz", map(float, F))),
            "weight_support": float(F[2] / self.weight) if self.weight > 0 else None,
            "power_w_per_kg": {
                "aerodynamic": analysis.cycle_average(aero) / m,
                "inertial_positive": analysis.positive_only_average(
                    self.part_power("inertial")) / m if self.torque_parts else None,
                "total_positive": analysis.positive_only_average(self.total_power) / m,
            },
            "hinge_power_w": {w: analysis.cycle_average(p) for w, p in self.hinge_power.items()},
            "peak_joint_torque_n_m": {n: float(np.max(np.abs(self.torque[:, i])))
                                      for i, n in enumerate(self.joint_names)},
        }

    def table(self) -> dict:
        """Tidy columns, one row per sample (``pandas.DataFrame(result.table())``): time,
        then per joint angle, rate, torque and its parts, power; per wing hinge power;
        total force components. SI units in the column names."""
        cols = self.joint_columns()
        for w, p in self.hinge_power.items():
            cols[f"{w}_hinge_power_w"] = p
        force = self.aerodynamic_force      # a sum over surfaces: once, not per column
        for k, c in enumerate("xyz"):
            cols[f"force_{c}_n"] = force[:, k]
        return cols


#: scipy's methods the batch free path takes (:func:`simulate`'s ``integrator``)
FREE_INTEGRATORS = ("DOP853", "RK45")


def _check(model: Model, source: KinematicsSource, body: str, method: str):
    if body not in BODY_MODES:
        raise ValueError(f"body = {body!r} is not allowed: choose one of {', '.join(BODY_MODES)}")
    if method not in METHODS:
        raise ValueError(f"method = {method!r} is not allowed: choose one of {', '.join(METHODS)}")
    missing = [j for j in model.joint_names if j not in source.joint_names]
    if missing:
        raise ValueError(f"the kinematics do not drive joint {missing[0]!r} of model "
                         f"{model.name!r} (it drives {', '.join(source.joint_names)})")


def _frequency(source: KinematicsSource, frequency: float | None) -> float:
    if frequency is not None:
        f = require_positive("frequency", frequency, "Hz")
        if source.period is not None and abs(f * source.period - 1.0) > 1e-9:
            # a periodic table's own wingbeat is 1/period: another f was reported, not used
            raise ValueError(f"frequency = {frequency!r} Hz is not allowed: the kinematics are "
                             f"periodic at {1.0 / source.period:.6g} Hz (period "
                             f"{source.period * 1e3:.6g} ms); leave frequency out or give "
                             f"{1.0 / source.period:.6g}")
        return f
    if source.period is None and getattr(source, "wingbeat_frequency", None):
        return source.wingbeat_frequency
    if source.period is None:
        raise ValueError("the kinematics are not periodic: give frequency (the wingbeat "
                         "frequency [Hz]) to set the sample times")
    return 1.0 / source.period


def assemble_result(model, condition, body, method, frequency, t, series,
                    induced_power: str) -> WingbeatResult:
    """A :class:`WingbeatResult` from a computing path's series
    (:mod:`flight_systems.wingbeat.paths`)."""
    names = tuple(s.name for s in model.lifting_surfaces())
    return WingbeatResult(
        model=model.name, condition=condition, body=body, method=method,
        total_mass=model.total_mass, weight=model.weight, frequency=frequency, time=t,
        joint_names=model.joint_names, q=series["q"], v=series["v"], a=series["a"],
        torque=series["torque"], torque_parts=series["parts"], surface_names=names,
        surface_force=series["surface_force"], surface_moment=series["surface_moment"],
        segment_force=series["segment_force"],
        hinge_power={w: series["hinge"][:, k] for k, w in enumerate(model.wings)},
        wing_joints={w: wing.joints for w, wing in model.wings.items()},
        body_position=series["body_position"], extra=series.get("extra", {}),
        induced_power=induced_power, aero_power=series.get("aero_power", {}),
        aero_force=series.get("aero_force", {}),
        own_vertical_force=series.get("own_vertical_force"),
        induced_vertical_force=series.get("induced_vertical_force"),
        surface_vertical_force=series.get("surface_vertical_force"))


def induced_power_force(model: Model, frequency: float, induced_power: str | None = None):
    """(name, F) of the induced power's vertical force (module docstring): ``induced_power``
    or, when None, the model's ``[aerodynamics] induced_power_force`` (default
    ``"own_lift"``); F is None for "own_lift", else the A9b trace F(t) [N] at wingbeat
    frequency ``frequency`` [Hz] (Ingersoll & Lentink 2018, Eqn A9b)."""
    from ..util.units import quantity

    a = model.description.aerodynamics
    where = f"{model.name} [aerodynamics] "
    if induced_power is None:
        name = a.get("induced_power_force", "own_lift")
        if name not in INDUCED_POWER_FORCES:
            raise ValueError(f"{where}induced_power_force = {name!r} is not allowed: choose "
                             f"one of {', '.join(INDUCED_POWER_FORCES)}")
    else:
        name = induced_power
        if name not in INDUCED_POWER_FORCES:
            raise ValueError(f"induced_power = {name!r} is not allowed: choose one of "
                             f"{', '.join(INDUCED_POWER_FORCES)}")
    if name == "own_lift":
        return name, None
    if "weight_trace_upstroke_fraction" not in a:
        raise ValueError(f"induced_power = 'weight_trace' needs {where}"
                         "weight_trace_upstroke_fraction (the trace's upstroke share χ, "
                         "Ingersoll & Lentink 2018, Eqn A9b); model "
                         f"{model.name!r} does not give it")
    chi = quantity("weight_trace_upstroke_fraction", a["weight_trace_upstroke_fraction"],
                   "dimensionless", where=where)
    weight = (quantity("weight_trace_weight", a["weight_trace_weight"], "force", where=where)
              if "weight_trace_weight" in a else model.weight)
    # validated once here, not per call
    analysis.piecewise_harmonic_force(0.0, weight=weight, upstroke_fraction=chi,
                                      frequency=frequency)

    def trace(t):
        return analysis.piecewise_harmonic_force(t, weight=weight, upstroke_fraction=chi,
                                                 frequency=frequency)
    return name, trace


# ----------------------------------------------------------------------------- entry point
def simulate(*, model: Model | str, kinematics: KinematicsSource | str | Path | None = None,
             condition: FlightCondition | None = None, body: str = "held",
             method: str = "batch", samples: int = 200, wingbeats: int = 1,
             frequency: float | None = None, accuracy: float = 1e-9,
             force: bool = False, induced_power: str | None = None,
             integrator: str = "DOP853") -> WingbeatResult:
    """Analyse ``wingbeats`` wingbeats of ``model`` (a :class:`Model` or a bundled name or
    path, :func:`~flight_systems.models.model.load_model`) under ``kinematics`` (a
    KinematicsSource, a kinematics file, or None: the model folder's ``kinematics.toml``).

    condition: flight speed and attitude (:class:`FlightCondition`); None: the kinematics
        file's ``[experiment]`` (:func:`kinematics_and_experiment`, as ``flight-systems
        wingbeat`` reads it), hover without one or for a KinematicsSource
    force: run a model or motion outside the plausibility limits that are judgements
        (:mod:`flight_systems.util.limits`; ``--force`` on the command line)
    body: "held" (on its mean path: a force balance or wind tunnel) or "free" (prescribed
        joints, the body's six coordinates free, starting at the condition's attitude and
        flight velocity)
    method: "batch" or "diagram" (module docstring)
    samples: samples per wingbeat, at t_k = k T / samples; frequency: wingbeat frequency f
        [Hz] when the kinematics are not periodic
    accuracy: the integrator's target accuracy (body free)
    integrator: scipy's method on the batch free path, one of :data:`FREE_INTEGRATORS`
        (rtol = ``accuracy`` either way); "RK45" takes fewer steps where the loads have
        many kinks (a coefficient clamped at the edge of its fitted range, each element
        reaching it at its own instant), where an 8th-order step is rejected again and again
    induced_power: "own_lift" or "weight_trace", the vertical force of the induced power
        (module docstring); None: the model's ``[aerodynamics] induced_power_force``

    The ``[aerodynamics]`` keys the model leaves out are chosen by the wingbeat's flight
    regime (:meth:`~flight_systems.models.model.Model.with_regime_defaults`: the induced
    model by the advance ratio, Wagner's lag by the reduced frequency, from its periodic
    state; the same on every path, the body held or free, batch or Diagram).
    """
    from ..models.model import load_model

    model = load_model(model, force=force) if not isinstance(model, Model) else model
    kinematics, experiment = kinematics_and_experiment(model, kinematics)
    condition = condition if condition is not None else FlightCondition(**experiment)
    _check(model, kinematics, body, method)
    if integrator not in FREE_INTEGRATORS:
        raise ValueError(f"integrator = {integrator!r} is not allowed: choose one of "
                         f"{', '.join(FREE_INTEGRATORS)}")
    samples = require_int_at_least("samples", samples, 4)
    wingbeats = require_int_at_least("wingbeats", wingbeats, 1)
    f = _frequency(kinematics, frequency)
    induced, trace = induced_power_force(model, f, induced_power)
    t = _start(kinematics, wingbeats, f) + np.arange(samples * wingbeats) / (samples * f)
    model.check_motion(kinematics, f, t, speed=condition.speed, force=force)
    # the [aerodynamics] keys the model leaves out, by the flight regime (every path
    # carries the Wagner lag, from its periodic state when the kinematics are periodic)
    model = model.with_regime_defaults(kinematics, f, t, condition.speed,
                                       periodic=kinematics.period is not None)
    if method == "batch":
        series = (batch_series(model, kinematics, condition, t, trace) if body == "held"
                  else free_batch_series(model, kinematics, condition, t, accuracy, trace,
                                         integrator=integrator))
    else:
        series = diagram_series(model, kinematics, condition, body, t, f, accuracy, trace)
    result = assemble_result(model, condition, body, method, f, t, series, induced)
    if body == "free":
        _add_free_series(result, model, condition)
    for k, v in result.summary()["power_w_per_kg"].items():
        if v is None or not np.isfinite(v):
            raise ValueError(f"the analysis of {model.name!r} gave a non-finite {k} power: "
                             "check the model's masses and the kinematics")
    return result


def _start(kinematics, wingbeats: int, f: float) -> float:
    """First sample time [s]: a table's own first time; an aperiodic table must cover the
    wingbeats asked for."""
    from ..kinematics import table_span
    span = table_span(kinematics)
    if span is None:
        return 0.0
    t0, t1 = span
    if kinematics.period is None and (t1 - t0) * f < wingbeats * (1 - 1e-9):
        raise ValueError(f"wingbeats = {wingbeats} is not allowed: the kinematics table spans "
                         f"{t1 - t0:.6g} s (t = {t0:g} to {t1:g} s), {(t1 - t0) * f:.3g} "
                         f"wingbeats of 1/f = {1 / f:.6g} s")
    return t0


def kinematics_and_experiment(model: Model, kinematics=None) -> tuple:
    """(source, experiment) of a wingbeat of ``model``: the kinematics (None: the model
    folder's ``kinematics.toml``; a ``.toml`` or ``.csv`` path; or a KinematicsSource, as
    is) and the flight condition of its file's ``[experiment]`` table in SI units
    ({} without one, for a CSV file or a KinematicsSource). The one reading both
    :func:`simulate` and ``flight-systems wingbeat`` use."""
    from ..kinematics.fileformat import load_experiment, load_kinematics

    if kinematics is None:
        source = default_kinematics(model)
        return source, load_experiment(model.description.directory / "kinematics.toml")
    if isinstance(kinematics, (str, Path)):
        path = Path(kinematics)
        source = load_kinematics(path, model.joint_names)
        return source, (load_experiment(path) if path.suffix.lower() == ".toml" else {})
    return kinematics, {}


def default_kinematics(model: Model) -> KinematicsSource:
    """The ``kinematics.toml`` beside the model's ``model.toml``."""
    from ..kinematics.fileformat import load_kinematics

    d = model.description.directory
    path = None if d is None else d / "kinematics.toml"
    if path is None or not path.is_file():
        raise FileNotFoundError(f"model {model.name!r} has no kinematics.toml beside its "
                                "model.toml: give kinematics (a file or a KinematicsSource)")
    return load_kinematics(path, model.joint_names)


# ----------------------------------------------------------------------------- free flight
def simulate_free_flight(fd, *, frequency: float, model: str, wingbeats: int | None = None,
                         duration: float | None = None, accuracy: float = 1e-9,
                         integrator: str = "runge_kutta5", initialize=None,
                         body: str | None = None, momentum_point=None) -> WingbeatResult:
    """Free flight of the Diagram ``fd`` for ``wingbeats`` wingbeats (or ``duration`` [s],
    e.g. a table's span; exactly one of them)
    (:func:`~flight_systems.dynamics.free_flight.build_free_flight_diagram`: any plant,
    prescribed joints, the rest free) integrated by Drake's Simulator from t = 0, as a
    :class:`WingbeatResult` (body "free", method "diagram").

    frequency: wingbeat frequency f [Hz] (wingbeats last wingbeats / f [s]); model: the
        name the result carries; accuracy, integrator, initialize: as
        :func:`~flight_systems.dynamics.free_flight.integrate_free_flight`
    body: the root body whose pose is logged (default: the plant's floating body, else the
        first body jointed to the world); momentum_point: the point the Diagram's momentum
        is taken about (None: the centre of mass), as built
    """
    from ..dynamics.free_flight import integrate_free_flight

    f = require_positive("frequency", frequency, "Hz")
    if (wingbeats is None) == (duration is None):
        raise ValueError(f"wingbeats = {wingbeats!r}, duration = {duration!r} is not allowed: "
                         "give exactly one of them")
    if duration is None:
        duration = require_int_at_least("wingbeats", wingbeats, 1) / f
    record = integrate_free_flight(fd, duration, accuracy=accuracy,
                                   integrator=integrator, initialize=initialize)
    source = fd.kinematics.source if fd.dynamics is None else fd.dynamics.source
    return free_flight_result(record, fd.plant, source, model=model, frequency=f,
                              method="diagram", body=body, momentum_point=momentum_point)


def free_flight_result(record, plant, source, *, model: str, frequency: float,
                       method: str, body: str | None = None,
                       momentum_point=None) -> WingbeatResult:
    """The :class:`WingbeatResult` of a free-flight record
    (:class:`~flight_systems.dynamics.free_flight.FreeFlightRecord`, from the Simulator or
    from :func:`~flight_systems.dynamics.free_flight.integrate_free_coordinates`) of
    ``plant`` with ``source`` prescribing its joints: joint q, v from the logged state, q̈
    the prescription's (the joints follow it: the tracking error is kept in ``extra``),
    the root body's pose, the momentum and centre of mass as logged. No aerodynamic
    surfaces: their series are empty; the torque is not split into parts
    (``torque_parts`` is empty and the summary's inertial power None)."""
    from ..dynamics.driver import joint_indices

    if method not in METHODS:
        raise ValueError(f"method = {method!r} is not allowed: choose one of {', '.join(METHODS)}")
    t = record.time
    n = t.size
    ctx = plant.CreateDefaultContext()
    root = plant.GetBodyByName(body) if body is not None else _root_body(plant)
    _, vi = joint_indices(plant, source.joint_names)
    _, _, a = source.evaluate(t)
    pose = _body_series(plant, root, record.q, record.v)
    mass = plant.CalcTotalMass(ctx)
    weight = mass * float(np.linalg.norm(plant.gravity_field().gravity_vector()))
    empty = np.zeros((0, n, 3))
    extra = {**record.extra, "tracking_error_rad": record.max_tracking_error}
    return WingbeatResult(
        model=model, condition=FlightCondition(), body="free", method=method,
        total_mass=mass, weight=weight, frequency=frequency, time=t,
        joint_names=tuple(source.joint_names), q=record.q_joints, v=record.v[:, vi], a=a,
        torque=record.torque, torque_parts={}, surface_names=(), surface_force=empty,
        surface_moment=empty, segment_force=empty, hinge_power={}, wing_joints={},
        body_position=pose["body_position"], extra=extra,
        position_names=record.position_names, positions=record.q, velocities=record.v,
        body_rpy=pose["body_rpy"], body_angular_velocity=pose["body_angular_velocity"],
        momentum=record.momentum,
        center_of_mass=record.center_of_mass,
        momentum_point=None if momentum_point is None else tuple(map(float, momentum_point)))


def _root_body(plant):
    """The plant's floating body, else the first body jointed to the world."""
    from pydrake.multibody.tree import BodyIndex

    bodies = [plant.get_body(BodyIndex(i)) for i in range(1, plant.num_bodies())]
    for b in bodies:
        if b.is_floating_base_body():
            return b
    world = plant.world_body().index()
    for j in plant.GetJointIndices():
        joint = plant.get_joint(j)
        if joint.parent_body().index() == world:
            return joint.child_body()
    return bodies[0]


def _body_series(plant, root, positions, velocities) -> dict:
    """Along plant states: the root's position p_WB [m], RollPitchYaw of R_WB [rad] and
    w_WB expressed in B [rad/s]; the centre of mass [m] and the spatial momentum about it,
    [h_cm; L] in W [kg m²/s, kg m/s] (each (n, 3) or (n, 6))."""
    from pydrake.math import RollPitchYaw

    ctx = plant.CreateDefaultContext()
    n = positions.shape[0]
    out = {k: np.empty((n, 3)) for k in ("body_position", "body_rpy",
                                         "body_angular_velocity", "center_of_mass")}
    out["momentum"] = np.empty((n, 6))
    for k in range(n):
        plant.SetPositionsAndVelocities(ctx, np.concatenate([positions[k], velocities[k]]))
        X = plant.EvalBodyPoseInWorld(ctx, root)
        R = X.rotation()
        w = plant.EvalBodySpatialVelocityInWorld(ctx, root).rotational()
        out["body_position"][k] = X.translation()
        out["body_rpy"][k] = RollPitchYaw(R).vector()
        out["body_angular_velocity"][k] = R.inverse().multiply(w)
        com = plant.CalcCenterOfMassPositionInWorld(ctx)
        h = plant.CalcSpatialMomentumInWorldAboutPoint(ctx, com)
        out["center_of_mass"][k] = com
        out["momentum"][k] = np.concatenate([h.rotational(), h.translational()])
    return out


def _add_free_series(result: WingbeatResult, model: Model, condition) -> None:
    """Fill the free-flight fields of a :func:`simulate` result with the body free from its
    integrated plant states (``extra["state"]``, the plant of
    :func:`~flight_systems.wingbeat.paths.free_plant`)."""
    from .paths import free_plant

    plant = free_plant(model, condition)
    nq = plant.num_positions()
    states = result.extra["state"]
    q, v = states[:, :nq], states[:, nq:]
    series = _body_series(plant, plant.GetBodyByName(model.description.root), q, v)
    result.position_names = tuple(plant.GetPositionNames(False, False))
    result.positions, result.velocities = q, v
    result.body_rpy = series["body_rpy"]
    result.body_angular_velocity = series["body_angular_velocity"]
    result.momentum, result.center_of_mass = series["momentum"], series["center_of_mass"]
