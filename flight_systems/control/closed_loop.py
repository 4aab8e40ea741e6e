"""The hover controller as Drake systems: a discrete LQR per wingbeat inside the free-flight
Diagram.

:class:`WingbeatLqrController` is the gain of :mod:`flight_systems.control.hover` as a
LeafSystem: input port ``body_state`` (the free coordinates [x, z, θ, ẋ, ż, θ̇] of the
root [m, rad, m/s, rad/s]), output port ``modulation`` (4 channels per wing, the input of
:class:`~flight_systems.control.modulated.ModulatedKinematics`). Once per wingbeat, at
t_k = k T (a periodic discrete update), it forms the design's augmented state
δz_k = [x(t_k) − x*; u_(k-1)] and applies u_k = clip(−K δz_k, ±limits) to every wing
alike (frequency channel zero); its discrete state [u, t_(k+1)] holds the command between
updates (a zero-order hold: ModulatedKinematics samples it and blends each change with its
septic smoothstep, so the wing accelerations stay the exact second derivatives of the
positions). The command is visible at its own instant t_k, so that ModulatedKinematics,
which samples its input at t_k too, applies u_k from t_k (Drake evaluates the discrete
updates of one instant on the state before that instant's updates; without this, the
kinematics would see u_(k-1) and the loop would act a wingbeat late, not as designed).

:func:`hover_design` returns what a Diagram needs (the trimmed limit cycle, the
wingbeat-to-wingbeat map, the gain, the plant's construction) as a :class:`HoverDesign`;
:func:`build_hover_control_diagram` wires plant state → body-state selector → controller
→ ModulatedKinematics → prescribed-motion driver → continuous plant (x, z and pitch free,
through :func:`flight_systems.dynamics.free_flight.build_free_flight_diagram`'s
``path = "plant"``) with the model's blade-element aerodynamics; :func:`fly_diagram` flies
it with Drake's Simulator and returns the body state at each wingbeat start.
SI units; angles in rad.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from ..dynamics.wiring import plant_context
from ..util.validation import require_int_at_least, require_positive
from .hover import FREE, INPUTS, STATE, wing_modulation
from .modulated import DEFAULT_LIMITS, ModulatedKinematics

#: Relative tolerance on the period for "this instant is a wingbeat start" (floating-point
#: sums of the period against Drake's event times k T).
_START_TOLERANCE = 1e-9


class WingbeatLqrController(LeafSystem):
    """A discrete LQR acting once per wingbeat (module docstring).

    gain: K of shape (3, 9) on δz = [body state − ``body_state_trim`` (6, :data:`STATE`);
        the previous command (3, :data:`INPUTS`)]
    body_state_trim: x* at the wingbeat start [m, rad, m/s, rad/s]
    period: T, the wingbeat period [s] (the update period)
    wings: how many wings the ``modulation`` output drives (4 channels each)
    limits: the largest |u| per input channel (:data:`INPUTS`) [-, rad, rad]

    Input port ``body_state`` (6). Output port ``modulation`` (4 per wing:
    [Δa, Δφ, Δη, 0], the same on every wing). Discrete state: [u (3), t of the next update].
    """

    def __init__(self, gain, body_state_trim, period: float, *, wings: int = 2,
                 limits=DEFAULT_LIMITS[:3]):
        super().__init__()
        K = np.asarray(gain, float)
        if K.shape != (3, 9) or not np.all(np.isfinite(K)):
            raise ValueError(f"gain of shape {K.shape} is not allowed: give a finite (3, 9) "
                             "K on [body state (6); previous command (3)]")
        x_star = np.asarray(body_state_trim, float)
        if x_star.shape != (6,) or not np.all(np.isfinite(x_star)):
            raise ValueError(f"body_state_trim = {body_state_trim!r} is not allowed: give 6 "
                             f"finite numbers ({', '.join(STATE)})")
        lim = np.asarray(limits, float)
        if lim.shape != (3,) or not np.all(np.isfinite(lim)) or np.any(lim <= 0):
            raise ValueError(f"limits = {limits!r} is not allowed: give three positive numbers "
                             f"(the largest |u| of {', '.join(INPUTS)})")
        self._K, self._x_star, self._limits = K, x_star, lim
        self._T = require_positive("period", period, "s")
        self._wings = require_int_at_least("wings", wings, 1)
        self._xd = self.DeclareDiscreteState(4)          # [u, t_next]; t_next = 0: due at t = 0
        self._body_in = self.DeclareVectorInputPort("body_state", 6)
        self.DeclarePeriodicDiscreteUpdateEvent(self._T, 0.0, self._update)
        self._out = self.DeclareVectorOutputPort(
            "modulation", BasicVector(4 * self._wings), self._calc_modulation,
            {self.time_ticket(), self.xd_ticket(), self._body_in.ticket()})

    @property
    def gain(self) -> np.ndarray:
        return self._K.copy()

    @property
    def period(self) -> float:
        return self._T

    @property
    def limits(self) -> np.ndarray:
        return self._limits.copy()

    def command(self, context) -> np.ndarray:
        """u = clip(−K [x − x*; u_held], ±limits) from the body state now and the held
        command (the previous wingbeat's at a wingbeat start)."""
        x = np.asarray(self._body_in.Eval(context), float)
        if not np.all(np.isfinite(x)):
            raise ValueError(f"body_state = {x.tolist()!r} at t = {context.get_time():g} s is "
                             "not allowed: it must be finite")
        held = context.get_discrete_state_vector().CopyToVector()[:3]
        dz = np.concatenate([x - self._x_star, held])
        return np.clip(-self._K @ dz, -self._limits, self._limits)

    def applied(self, context) -> np.ndarray:
        """The command applied at the context's time: new at a wingbeat start, else held."""
        xd = context.get_discrete_state_vector().CopyToVector()
        if context.get_time() >= xd[3] - _START_TOLERANCE * self._T:
            return self.command(context)
        return xd[:3]

    def _update(self, context, discrete_state):
        u = self.command(context)
        discrete_state.get_mutable_vector().SetFromVector(
            np.concatenate([u, [context.get_time() + self._T]]))

    def _calc_modulation(self, context, output):
        u = self.applied(context)
        output.SetFromVector(wing_modulation(u, self._wings))

    def get_body_state_input_port(self):
        return self._body_in

    def get_modulation_output_port(self):
        return self._out


@dataclass
class HoverDesign:
    """The trimmed hover and its LQR, and how to build the plant (:func:`hover_design`).

    model, trim: the :class:`~flight_systems.models.model.Model` and its
    :class:`~flight_systems.wingbeat.trim.TrimResult`; plant: the
    :class:`~flight_systems.control.hover.HoverPlant` (nominal wingbeat, wing joints, the
    Python-loop flights); wmap: the :class:`~flight_systems.control.hover.WingbeatMap`;
    gain: K (3, 9); body_state_trim: x* (6) [m, rad, m/s, rad/s]; period T [s];
    blend_fraction, limits: of the ModulatedKinematics (4 channels)
    """

    model: object
    trim: object
    plant: object
    wmap: object
    gain: np.ndarray
    body_state_trim: np.ndarray
    period: float
    blend_fraction: float
    limits: tuple
    #: ε of :meth:`~flight_systems.models.model.Model.add_to_plant` in :meth:`add_model`
    massless_regularization: float = 1e-7

    def modulated_kinematics(self) -> ModulatedKinematics:
        """A new ModulatedKinematics about the trimmed wingbeat (one per Diagram)."""
        return ModulatedKinematics(self.plant.nominal, self.plant.wing_joints,
                                   blend_fraction=self.blend_fraction, limits=self.limits)

    def controller(self) -> WingbeatLqrController:
        """A new WingbeatLqrController with the design's gain, trim, period and limits."""
        return WingbeatLqrController(self.gain, self.body_state_trim, self.period,
                                     wings=self.plant.wings, limits=self.limits[:3])

    def add_model(self, plant) -> None:
        """Add the model to ``plant`` (not finalized) with its root on the x, z, pitch chain
        of the trim's :class:`~flight_systems.wingbeat.free_body.FreeCycle`; massless links
        regularised as in the pipeline's free-body Diagram
        (:data:`~flight_systems.wingbeat.paths.MASSLESS_REGULARIZATION`: Drake's forward
        dynamics needs positive joint inertias)."""
        from ..wingbeat.free_body import add_root_chain

        instance = self.model.add_to_plant(
            plant, massless_regularization=self.massless_regularization)
        add_root_chain(plant, self.model, instance, FREE, self.plant.body_pitch)

    def aerodynamics(self, builder, plant):
        """The model's :class:`~flight_systems.aerodynamics.system.BladeElementAerodynamics`
        (still air) added to ``builder``."""
        from ..aerodynamics.system import BladeElementAerodynamics

        m = self.model
        aero = builder.AddSystem(BladeElementAerodynamics(
            plant, m.lifting_surfaces(), m.aero_settings(np.zeros(3)),
            twist_channels=m.twist_channels, body_segments=m.body_segments(),
            root=m.description.root))
        aero.set_name("aerodynamics")
        return aero

    def body_state_selector(self, plant) -> np.ndarray:
        """S (6, nq + nv) with S [q; v] = [x, z, θ, ẋ, ż, θ̇] of the chain's joints."""
        nq = plant.num_positions()
        S = np.zeros((6, nq + plant.num_velocities()))
        for i, c in enumerate(FREE):
            j = plant.GetJointByName(f"trim_{c}")
            S[i, j.position_start()] = 1.0
            S[3 + i, nq + j.velocity_start()] = 1.0
        return S

    def set_body_state(self, plant, context, body_state) -> None:
        """Put the chain's joints of ``plant`` at ``body_state`` (6, :data:`STATE`) in
        ``context`` (a root context or the plant's)."""
        x = np.asarray(body_state, float)
        if x.shape != (6,) or not np.all(np.isfinite(x)):
            raise ValueError(f"body_state = {body_state!r} is not allowed: give 6 finite "
                             f"numbers ({', '.join(STATE)})")
        pctx = plant_context(plant, context)
        for i, c in enumerate(FREE):
            j = plant.GetJointByName(f"trim_{c}")
            if c == "pitch":
                j.set_angle(pctx, x[i])
                j.set_angular_rate(pctx, x[3 + i])
            else:
                j.set_translation(pctx, x[i])
                j.set_translation_rate(pctx, x[3 + i])


def hover_design(*, model="calypte_anna_free_hover", trim=None, wmap=None,
                 blend_fraction: float = 0.5, limits=DEFAULT_LIMITS, position_scale: float = 1e-3,
                 pitch_scale: float = np.radians(1.0), input_scale: float = 0.05,
                 accuracy: float = 1e-8, samples: int = 8) -> HoverDesign:
    """The trimmed hover, its wingbeat-to-wingbeat map and the LQR gain, as
    :func:`flight_systems.control.hover.simulate` computes them (the same trim, weights,
    limits and blend; fewer samples per wingbeat by default, 8 against 40: they set only
    the Python-loop flights' error and power samples, not the map or the gain).

    trim: a :class:`~flight_systems.wingbeat.trim.TrimResult` of the model (free x, z,
        pitch); None: solved by :func:`~flight_systems.wingbeat.trim.trim_wingbeat` from
        the trimmed solution stored in the model folder's ``trims.toml``
        (:func:`~flight_systems.wingbeat.trim.stored_trim`)
    wmap: a :class:`~flight_systems.control.hover.WingbeatMap` of that trim; None:
        linearised here (central differences, 25 one-wingbeat flights in one integration)
    samples: per wingbeat of the Python-loop flights (errors, powers) of ``plant``
    """
    from ..wingbeat.trim import trim_wingbeat
    from .hover import HoverPlant, hover_gain, hover_model

    m = hover_model(model)
    if trim is None:
        trim = trim_wingbeat(model=m, free=FREE, solve=("frequency", "pitch_shift", "pitch_phase"),
                             samples=16)
    plant = HoverPlant(m, trim, blend_fraction=blend_fraction, limits=limits,
                       accuracy=accuracy, samples=samples)
    wmap, K = hover_gain(plant, wmap, position_scale=position_scale, pitch_scale=pitch_scale,
                         input_scale=input_scale)
    return HoverDesign(model=m, trim=trim, plant=plant, wmap=wmap, gain=K,
                       body_state_trim=plant.z_trim.copy(), period=plant.period,
                       blend_fraction=float(blend_fraction), limits=tuple(limits))


@dataclass
class HoverControlDiagram:
    """What :func:`build_hover_control_diagram` built: the Diagram (None when built into
    your builder), the free-flight parts (``free_flight``: plant, driver, loggers, ...), the
    ModulatedKinematics, the controller (None for the open loop) and the body-state
    selector (a MatrixGain on the plant state)."""

    diagram: object
    plant: object
    kinematics: object
    controller: object | None
    selector: object
    free_flight: object
    design: HoverDesign


def build_hover_control_diagram(design: HoverDesign, *, closed_loop: bool = True, builder=None,
                                log_period: float | None = None) -> HoverControlDiagram:
    """plant state → selector → controller → ModulatedKinematics → driver → plant, with
    the model's aerodynamics on plant and driver (module docstring). ``closed_loop =
    False``: the modulation held at zero by a ConstantVectorSource (the open loop).
    log_period: of the free-flight loggers [s] (default T / 40)."""
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource, MatrixGain

    from ..dynamics.free_flight import build_free_flight_diagram
    from ..dynamics.wiring import build_checked

    own = builder is None
    builder = builder or DiagramBuilder()
    kin = design.modulated_kinematics()
    fd = build_free_flight_diagram(design.add_model, None, kinematics=kin,
                                   aerodynamics=design.aerodynamics, path="plant",
                                   builder=builder,
                                   log_period=log_period or design.period / 40)
    plant = fd.plant
    select = builder.AddSystem(MatrixGain(design.body_state_selector(plant)))
    select.set_name("body_state_selector")
    builder.Connect(plant.get_state_output_port(), select.get_input_port())
    controller = None
    if closed_loop:
        controller = builder.AddSystem(design.controller())
        controller.set_name("wingbeat_lqr_controller")
        builder.Connect(select.get_output_port(), controller.get_body_state_input_port())
        builder.Connect(controller.get_modulation_output_port(),
                        kin.get_modulation_input_port())
    else:
        zero = builder.AddSystem(ConstantVectorSource(np.zeros(4 * design.plant.wings)))
        zero.set_name("zero_modulation")
        builder.Connect(zero.get_output_port(), kin.get_modulation_input_port())
    diagram = build_checked(builder) if own else None
    return HoverControlDiagram(diagram=diagram, plant=plant, kinematics=kin,
                               controller=controller, selector=select, free_flight=fd,
                               design=design)


def fly_diagram(hd: HoverControlDiagram, perturbation, wingbeats: int, *,
                accuracy: float = 1e-8, integrator: str = "runge_kutta5") -> dict:
    """Fly ``hd`` (built by :func:`build_hover_control_diagram`) with Drake's Simulator for
    ``wingbeats`` from the trimmed start plus ``perturbation`` ([δx, δz, δθ], m and rad).
    Returns ``start`` (wingbeats + 1, 6): the body state at each wingbeat start, and
    ``modulation`` (wingbeats, 3): the command of each wingbeat (zero for the open loop)."""
    from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator

    from ..dynamics.wiring import set_prescribed_state
    from ..util.limits import watch_simulator

    wingbeats = require_int_at_least("wingbeats", wingbeats, 1)
    d = np.asarray(perturbation, float)
    if d.shape != (3,) or not np.all(np.isfinite(d)):
        raise ValueError(f"perturbation = {perturbation!r} is not allowed: give [dx, dz, "
                         "dpitch] (m, m, rad)")
    design, plant = hd.design, hd.plant
    sim = Simulator(hd.diagram)
    ctx = sim.get_mutable_context()
    x0 = design.body_state_trim.copy()
    x0[:3] += d
    design.set_body_state(plant, ctx, x0)
    set_prescribed_state(plant, ctx, hd.kinematics, 0.0)
    T = design.period
    ResetIntegratorFromFlags(sim, integrator, T / 20)
    sim.get_mutable_integrator().set_target_accuracy(require_positive("accuracy", accuracy))
    sim.Initialize()
    watch_simulator(sim, f"the hover-control Diagram of {design.model.name!r}")
    pctx = plant.GetMyContextFromRoot(ctx)
    S = design.body_state_selector(plant)
    starts, mods = [S @ plant.GetPositionsAndVelocities(pctx)], []
    for k in range(1, wingbeats + 1):
        sim.AdvanceTo(k * T)
        starts.append(S @ plant.GetPositionsAndVelocities(pctx))
        # the events at t = k T run at the start of the next step: the held command is u_(k-1)
        mods.append(np.zeros(3) if hd.controller is None else
                    hd.controller.GetMyContextFromRoot(ctx).get_discrete_state_vector()
                    .CopyToVector()[:3])
    return {"start": np.array(starts), "modulation": np.array(mods),
            "steps": sim.get_integrator().get_num_steps_taken()}
