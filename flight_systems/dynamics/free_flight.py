"""Free flight with prescribed joints: any MultibodyPlant, chosen joints driven, the rest free.

:func:`build_free_flight_diagram` builds one of two Diagrams (``path``):

- ``"free_coordinates"`` (default, the fast one): a single
  :class:`~flight_systems.dynamics.free_coordinates.FreeCoordinateDynamics` whose state is only the free
  coordinates, the prescribed joints evaluated from the source inside it;
- ``"plant"``: a :class:`~flight_systems.kinematics.KinematicsSourceSystem` and a
  :class:`~flight_systems.dynamics.driver.PrescribedMotionDriver` on a continuous MultibodyPlant
  that integrates the whole plant state.

Either takes an aerodynamics system whose spatial forces reach the dynamics (through one
ExternallyAppliedSpatialForceMultiplexer) and logs the plant state, joint torques,
momentum and centre of mass. :func:`integrate_free_flight` integrates it with an
error-controlled Runge–Kutta scheme and returns a :class:`FreeFlightRecord`, the internal
record of the logs; the result a user sees is the pipeline's
:class:`~flight_systems.wingbeat.pipeline.WingbeatResult`
(:func:`flight_systems.wingbeat.pipeline.simulate_free_flight` converts the record).

:func:`integrate_free_aerodynamic_states` is the free body under blade-element
aerodynamics without a Diagram (the free coordinates alone, scipy on a tight right-hand
side): the plant states of ``flight-systems wingbeat --body free``, whose outputs the
wingbeat Diagram then evaluates along them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .driver import SplitEquations, complement, joint_indices
from ..kinematics import KinematicsSource
from .wiring import (add_continuous_plant, build_checked, connect_prescribed_motion,
                     set_prescribed_state)
from ..util.validation import require_positive


@dataclass
class FreeFlightRecord:
    """Logged time series of a free-flight integration (SI units): the internal record
    :func:`flight_systems.wingbeat.pipeline.free_flight_result` turns into a
    :class:`~flight_systems.wingbeat.pipeline.WingbeatResult` (not a public result type).

    time (n,); q, v: plant positions and velocities (n, nq), (n, nv)
    joint_names: prescribed joints; q_desired: their prescription (n, joints)
    q_joints: their plant values (n, joints); torque: joint torques (n, joints) [N m]
    momentum: [H about the centre of mass; linear momentum] in W (n, 6)
    center_of_mass: (n, 3) [m]
    """

    time: np.ndarray
    q: np.ndarray
    v: np.ndarray
    joint_names: tuple
    q_desired: np.ndarray
    q_joints: np.ndarray
    torque: np.ndarray
    momentum: np.ndarray
    center_of_mass: np.ndarray
    position_names: tuple = ()
    extra: dict = field(default_factory=dict)

    @property
    def max_tracking_error(self) -> float:
        """Largest |q − q_d| over the prescribed joints [rad or m]."""
        return float(np.max(np.abs(self.q_joints - self.q_desired)))

    def position(self, name: str) -> np.ndarray:
        return self.q[:, self.position_names.index(name)]


#: The Diagrams :func:`build_free_flight_diagram` builds (see the module docstring).
FREE_FLIGHT_PATHS = ("free_coordinates", "plant")


@dataclass
class FreeFlightDiagram:
    """What :func:`build_free_flight_diagram` built. With ``path = "free_coordinates"``,
    ``dynamics`` is the FreeCoordinateDynamics and ``kinematics``/``driver`` are None (the
    plant is not a system of the Diagram); with ``"plant"``, the reverse."""

    diagram: object
    plant: object
    kinematics: object
    driver: object
    aerodynamics: object | None
    loggers: dict
    scene_graph: object | None = None
    #: the multiplexer feeding the plant's and the driver's spatial-force inputs, and its
    #: inputs left open for the caller (see :func:`flight_systems.dynamics.wiring.connect_prescribed_motion`)
    spatial_force_multiplexer: object | None = None
    spatial_force_inputs: list = field(default_factory=list)
    dynamics: object | None = None
    path: str = "plant"


def _log(builder, log_period: float, **ports) -> dict:
    """A VectorLogSink named ``log_<key>`` on each output port, sampled every
    ``log_period`` [s]."""
    from pydrake.systems.primitives import LogVectorOutput

    loggers = {k: LogVectorOutput(port, builder, log_period) for k, port in ports.items()}
    for k, lg in loggers.items():
        lg.set_name(f"log_{k}")
    return loggers


def require_free_flight_path(path) -> str:
    """``path`` if it is one of :data:`FREE_FLIGHT_PATHS`, else ValueError."""
    if path not in FREE_FLIGHT_PATHS:
        raise ValueError(f"path = {path!r} is not allowed: choose one of "
                         f"{', '.join(FREE_FLIGHT_PATHS)}")
    return path


def build_free_flight_diagram(add_model, source: KinematicsSource | None, *, aerodynamics=None,
                              gravity: bool = True, log_period: float = 1e-3,
                              tracking_frequency: float = 0.0, scene_graph: bool = False,
                              momentum_point=None, builder=None,
                              spatial_force_inputs: int = 0,
                              path: str = "free_coordinates",
                              kinematics=None) -> FreeFlightDiagram:
    """Diagram of free flight: the free coordinates alone (``path = "free_coordinates"``,
    default) or kinematics source → driver → continuous plant (``"plant"``), optional
    aerodynamics.

    add_model: callable(plant) adding the model before Finalize; with ``path =
        "free_coordinates"`` also a finalized continuous MultibodyPlant, used as it is
        (shared, not copied: the Diagram only reads it; e.g. one parse for many Diagrams)
    aerodynamics: callable(builder, plant) returning a system with
        ``get_body_poses_input_port``, ``get_body_spatial_velocities_input_port`` and
        ``get_spatial_forces_output_port`` (e.g. RollDragTorque), or None
    scene_graph: register geometry with a SceneGraph (for visualisation)
    tracking_frequency, momentum_point: see PrescribedMotionDriver (default: no PD
        correction — the error-controlled integrator tracks the prescription)
    spatial_force_inputs: inputs of the spatial-force multiplexer (feeding plant and
        driver, or the free-coordinate dynamics) left open for your own forces; connect
        each before building
    path: "free_coordinates" (tracking_frequency must be 0 and scene_graph False: the
        prescribed joints are on their prescription by construction, and the plant is
        not in the Diagram — visualise from the logged state) or "plant"
    kinematics: with ``path = "plant"``, a kinematics system with input ports (e.g. a
        :class:`~flight_systems.control.modulated.ModulatedKinematics`) in place of the
        fixed ``source`` (then None): see
        :func:`~flight_systems.dynamics.wiring.connect_prescribed_motion`
    """
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.systems.framework import DiagramBuilder

    require_positive("log_period", log_period, "s")
    require_free_flight_path(path)
    if path == "free_coordinates":
        if kinematics is not None:
            raise ValueError(f"kinematics = {kinematics!r} is not allowed with path = "
                             "'free_coordinates' (it evaluates a fixed source); use path = "
                             "'plant'")
        if scene_graph or tracking_frequency:
            name, value = (("scene_graph", scene_graph) if scene_graph
                           else ("tracking_frequency", tracking_frequency))
            raise ValueError(f"{name} = {value!r} is not allowed with path = "
                             "'free_coordinates' (no plant in the Diagram, no tracking "
                             "error); use path = 'plant'")
        return _build_free_coordinate_diagram(add_model, source, aerodynamics, gravity,
                                              log_period, momentum_point, builder,
                                              spatial_force_inputs)
    if isinstance(add_model, MultibodyPlant):
        raise ValueError("add_model = a MultibodyPlant is not allowed with path = 'plant' "
                         "(the Diagram owns its plant): pass a callable(plant)")
    own = builder is None
    builder = builder or DiagramBuilder()
    plant, sg = add_continuous_plant(builder, scene_graph)
    add_model(plant)
    if not gravity:
        plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    plant.Finalize()
    aero = aerodynamics(builder, plant) if aerodynamics is not None else None
    wired = connect_prescribed_motion(builder, plant, source,
                                      tracking_frequency=tracking_frequency,
                                      momentum_point=momentum_point, aerodynamics=aero,
                                      spatial_force_inputs=spatial_force_inputs,
                                      kinematics=kinematics)
    kin, driver = wired.kinematics, wired.driver
    loggers = _log(builder, log_period, state=plant.get_state_output_port(),
                   q_desired=kin.get_desired_positions_output_port(),
                   torque=driver.get_joint_torques_output_port(),
                   momentum=driver.get_momentum_output_port(),
                   com=driver.get_center_of_mass_output_port())
    diagram = build_checked(builder) if own else None
    return FreeFlightDiagram(diagram=diagram, plant=plant, kinematics=kin, driver=driver,
                             aerodynamics=aero, loggers=loggers, scene_graph=sg,
                             spatial_force_multiplexer=wired.spatial_force_multiplexer,
                             spatial_force_inputs=wired.spatial_force_inputs)


def _build_free_coordinate_diagram(add_model, source, aerodynamics, gravity, log_period,
                                   momentum_point, builder, spatial_force_inputs):
    """``path = "free_coordinates"`` of :func:`build_free_flight_diagram`."""
    from pydrake.multibody.plant import (ExternallyAppliedSpatialForceMultiplexer,
                                         MultibodyPlant)
    from pydrake.systems.framework import DiagramBuilder

    from .free_coordinates import FreeCoordinateDynamics

    if (isinstance(spatial_force_inputs, bool) or int(spatial_force_inputs)
            != spatial_force_inputs or spatial_force_inputs < 0):
        raise ValueError(f"spatial_force_inputs = {spatial_force_inputs!r} is not allowed: "
                         "it must be a non-negative integer")
    own = builder is None
    builder = builder or DiagramBuilder()
    if isinstance(add_model, MultibodyPlant):     # finalized already, shared
        plant = add_model
        if not gravity and np.any(plant.gravity_field().gravity_vector()):
            raise ValueError("gravity = False is not allowed with a given plant whose gravity "
                             f"is {plant.gravity_field().gravity_vector().tolist()} m/s²: "
                             "set it to zero before Finalize, or pass a callable(plant)")
    else:
        plant = MultibodyPlant(0.0)
        plant.set_name("plant")
        add_model(plant)
        if not gravity:
            plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
        plant.Finalize()
    dyn = builder.AddSystem(FreeCoordinateDynamics(plant, source,
                                                   momentum_point=momentum_point))
    dyn.set_name("free_coordinate_dynamics")
    c = builder.Connect
    aero = aerodynamics(builder, plant) if aerodynamics is not None else None
    outputs = []
    if aero is not None:
        c(dyn.get_body_poses_output_port(), aero.get_body_poses_input_port())
        c(dyn.get_body_spatial_velocities_output_port(),
          aero.get_body_spatial_velocities_input_port())
        if hasattr(aero, "get_body_spatial_accelerations_input_port"):
            c(dyn.get_body_spatial_accelerations_output_port(),
              aero.get_body_spatial_accelerations_input_port())
        outputs.append(aero.get_spatial_forces_output_port())
    n = len(outputs) + int(spatial_force_inputs)
    mux = None
    if n:   # with no forces the input stays unconnected (nothing to evaluate per step)
        mux = builder.AddSystem(ExternallyAppliedSpatialForceMultiplexer(n))
        mux.set_name("spatial_force_multiplexer")
        for i, port in enumerate(outputs):
            c(port, mux.get_input_port(i))
        c(mux.get_output_port(), dyn.get_applied_spatial_forces_input_port())
    loggers = _log(builder, log_period, state=dyn.get_plant_state_output_port(),
                   torque=dyn.get_joint_torques_output_port(),
                   momentum=dyn.get_momentum_output_port(),
                   com=dyn.get_center_of_mass_output_port())
    return FreeFlightDiagram(
        diagram=builder.Build() if own else None, plant=plant, kinematics=None, driver=None,
        aerodynamics=aero, loggers=loggers, spatial_force_multiplexer=mux,
        spatial_force_inputs=[mux.get_input_port(i) for i in range(len(outputs), n)] if n else [],
        dynamics=dyn, path="free_coordinates")


def set_prescribed_initial_state(fd: FreeFlightDiagram, root_context, t0: float = 0.0):
    """Put the prescribed joints at their prescription at t0 (free coordinates untouched;
    :func:`flight_systems.dynamics.wiring.set_prescribed_state`). Nothing to do on the
    ``"free_coordinates"`` path: there the prescribed joints follow the source exactly."""
    if fd.dynamics is None:
        set_prescribed_state(fd.plant, root_context, fd.kinematics, t0)


def integrate_free_flight(fd: FreeFlightDiagram, duration: float, *, accuracy: float = 1e-9,
                         integrator: str = "runge_kutta5", initialize=None) -> FreeFlightRecord:
    """Integrate ``fd`` from t = 0 for ``duration`` [s] and collect its logs.

    initialize: optional callable(plant, plant_context) to set free coordinates first.
    accuracy, integrator: the Simulator's target accuracy and integrator (Drake's names,
        e.g. "runge_kutta5", "runge_kutta3"); the same on both paths.
    The run has the wall-clock budget of :func:`flight_systems.util.limits.time_budget`
    (:class:`~flight_systems.util.limits.BudgetExhausted` when spent).
    """
    from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator

    from ..util.limits import watch_simulator

    require_positive("duration", duration, "s")
    sim = Simulator(fd.diagram)
    ctx = sim.get_mutable_context()
    if fd.dynamics is not None:
        if initialize is not None:
            pc = fd.plant.CreateDefaultContext()
            initialize(fd.plant, pc)
            fd.dynamics.set_free_state(ctx, fd.plant.GetPositionsAndVelocities(pc))
    elif initialize is not None:
        initialize(fd.plant, fd.plant.GetMyMutableContextFromRoot(ctx))
    set_prescribed_initial_state(fd, ctx)
    ResetIntegratorFromFlags(sim, integrator, 0.01 * duration)
    sim.get_mutable_integrator().set_target_accuracy(accuracy)
    sim.Initialize()
    watch_simulator(sim, f"free flight of {duration:g} s")   # a wall-clock budget
    sim.AdvanceTo(duration)
    # copy out of the logs: their storage belongs to the simulator's context
    logs = {k: lg.FindLog(ctx) for k, lg in fd.loggers.items()}
    data = {k: np.array(log.data().T) for k, log in logs.items()}
    plant = fd.plant
    nq = plant.num_positions()
    state = data["state"]
    source = fd.kinematics.source if fd.dynamics is None else fd.dynamics.source
    q_idx, _ = joint_indices(plant, source.joint_names)
    q_desired = data["q_desired"] if "q_desired" in data else state[:, q_idx]
    return FreeFlightRecord(
        time=np.array(logs["state"].sample_times()), q=state[:, :nq], v=state[:, nq:],
        joint_names=source.joint_names, q_desired=q_desired,
        q_joints=state[:, q_idx], torque=data["torque"],
        momentum=data["momentum"], center_of_mass=data["com"],
        position_names=tuple(plant.GetPositionNames(False, False)),
        extra={"derivative_evaluations": sim.get_integrator().get_num_derivative_evaluations(),
               "path": fd.path})


def momentum_series(plant, positions, velocities, bodies, point) -> np.ndarray:
    """[angular momentum about ``point``; linear momentum] of some ``bodies``, in W, at
    every sample of the plant's ``positions`` (n, nq) and ``velocities`` (n, nv), shape
    (n, 6) [kg m²/s, kg m/s]. When ``bodies`` are most of the plant's, it is the
    plant's whole momentum about ``point`` less the other bodies' (the same sum, fewer
    Python calls per sample). The per-body sums are taken
    over all samples at once from each body's pose and spatial velocity:
    h_Bo = [I_W w + m c_W × v; m (v + w × c_W)] with c_W = R_WB p_BoBcm_B, I_W = R_WB
    I_BBo_B R_WBᵀ, then shifted to P (angular part + p_PBo × linear part)."""
    from pydrake.multibody.tree import BodyIndex

    ctx = plant.CreateDefaultContext()
    positions, velocities = np.asarray(positions, float), np.asarray(velocities, float)
    n = positions.shape[0]
    chosen = {int(b.index()) for b in bodies}
    others = [plant.get_body(BodyIndex(i)) for i in range(1, plant.num_bodies())
              if i not in chosen]      # index 0 is the world
    by_rest = len(others) < len(chosen)
    summed = others if by_rest else list(bodies)
    p = np.asarray(point, float)
    whole = np.zeros((n, 6))
    X = np.empty((len(summed), n, 3, 4))              # [R_WB | p_WBo] per body and sample
    V = np.empty((len(summed), n, 6))                 # [w_WB; v_WBo]
    for k in range(n):
        plant.SetPositionsAndVelocities(ctx, np.concatenate([positions[k], velocities[k]]))
        if by_rest:
            h = plant.CalcSpatialMomentumInWorldAboutPoint(ctx, p)
            whole[k, :3], whole[k, 3:] = h.rotational(), h.translational()
        for j, body in enumerate(summed):
            X[j, k] = plant.EvalBodyPoseInWorld(ctx, body).GetAsMatrix34()
            V[j, k] = plant.EvalBodySpatialVelocityInWorld(ctx, body).get_coeffs()
    part = np.zeros((n, 6))
    for j, body in enumerate(summed):
        M = body.CalcSpatialInertiaInBodyFrame(ctx)   # constant in B (a rigid body)
        m, R, pB = M.get_mass(), X[j, :, :, :3], X[j, :, :, 3]
        w, v = V[j, :, :3], V[j, :, 3:]
        c = R @ M.get_com()
        I_W = R @ M.CalcRotationalInertia().CopyToFullMatrix3() @ np.swapaxes(R, 1, 2)
        linear = m * (v + np.cross(w, c))
        part[:, :3] += (np.einsum("nij,nj->ni", I_W, w) + m * np.cross(c, v)
                        + np.cross(pB - p, linear))
        part[:, 3:] += linear
    return whole - part if by_rest else part


def integrate_free_coordinates(add_model, source: KinematicsSource, duration: float, *,
                               t_eval, gravity: bool = True, rtol: float = 1e-9,
                               atol: float = 1e-12, momentum_point=None) -> FreeFlightRecord:
    """Second method for free flight (no aerodynamics): integrate only the free coordinates.

    With the prescribed joints' q, q̇, q̈ known at every t, the free coordinates obey the
    driver's split equations M_ff v̇_f = −b_f − M_fp q̈_p, an ODE in (q_f, v_f) alone. It is
    integrated by scipy (DOP853) with the plant's mass matrix and inverse dynamics,
    outside any Diagram: no tracking error and far less Python per step. The joint
    torques, momentum (about ``momentum_point`` or the centre of mass) and centre of mass
    are then evaluated at ``t_eval``. Agrees with the Diagram path (a test).
    """
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.multibody.tree import MultibodyForces
    from scipy.integrate import solve_ivp

    plant = MultibodyPlant(0.0)
    add_model(plant)
    if not gravity:
        plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    nq, nv = plant.num_positions(), plant.num_velocities()
    qp, vp = joint_indices(plant, source.joint_names)
    qf = complement(nq, qp)
    split = SplitEquations.of_plant(plant, vp)
    vf = split.free
    q = plant.GetPositions(ctx).copy()
    v = np.zeros(nv)
    forces = MultibodyForces(plant)
    zero = np.zeros(nv)
    # gravity is the plant's only force element here: its generalized forces directly
    only_gravity = plant.num_force_elements() == 1

    def set_state(t, y):
        qd, vd, ad = source.evaluate(np.array([t]))
        q[qp], q[qf] = qd[0], y[:qf.size]
        v[vp], v[vf] = vd[0], y[qf.size:]
        plant.SetPositions(ctx, q)
        plant.SetVelocities(ctx, v)
        if only_gravity:
            forces.mutable_generalized_forces()[:] = plant.CalcGravityGeneralizedForces(ctx)
        else:
            forces.SetZero()
            plant.CalcForceElementsContribution(ctx, forces)
        return ad[0]

    vdot = np.zeros(nv)

    def free_accelerations(ad):
        vdot[vp] = ad
        return split.free_accelerations(plant.CalcMassMatrix(ctx),
                                        plant.CalcInverseDynamics(ctx, zero, forces), vdot)

    def rhs(t, y):
        vdot_f = free_accelerations(set_state(t, y))
        return np.concatenate([plant.MapVelocityToQDot(ctx, v)[qf], vdot_f])

    q0, _, _ = source.evaluate(np.array([0.0]))
    q[qp] = q0[0]
    y0 = np.concatenate([q[qf], np.zeros(vf.size)])
    t_eval = np.asarray(t_eval, float)
    sol = solve_ivp(rhs, (0.0, duration), y0, method="DOP853", t_eval=t_eval, rtol=rtol,
                    atol=atol)
    if not sol.success:
        raise RuntimeError(f"free-coordinate integration failed: {sol.message}")
    n = sol.t.size
    Q, V = np.empty((n, nq)), np.empty((n, nv))
    torque, momentum, com = np.empty((n, qp.size)), np.empty((n, 6)), np.empty((n, 3))
    for k, (t, y) in enumerate(zip(sol.t, sol.y.T)):
        ad = set_state(t, y)
        free_accelerations(ad)         # fills vdot
        torque[k] = plant.CalcInverseDynamics(ctx, vdot, forces)[vp]
        Q[k], V[k] = q, v
        com[k] = plant.CalcCenterOfMassPositionInWorld(ctx)
        point = com[k] if momentum_point is None else np.asarray(momentum_point, float)
        h = plant.CalcSpatialMomentumInWorldAboutPoint(ctx, point)
        momentum[k] = np.concatenate([h.rotational(), h.translational()])
    return FreeFlightRecord(time=sol.t, q=Q, v=V, joint_names=source.joint_names,
                            q_desired=Q[:, qp], q_joints=Q[:, qp], torque=torque,
                            momentum=momentum, center_of_mass=com,
                            position_names=tuple(plant.GetPositionNames(False, False)),
                            extra={"plant": plant, "rhs_evaluations": sol.nfev})


#: solve_ivp's method for :func:`integrate_free_aerodynamic_states`: Dormand–Prince 5(4),
#: six derivatives a step (first same as last). The blade-element loads jump where an
#: element's angle of attack crosses 0 or 90° (the sign of the Dickinson lift), and every
#: jump costs a run of rejected and regrown steps; on the bumblebee's free wingbeat at
#: rtol 1e-9 DOP853 (twelve derivatives a step) spent 2.5–3× as many derivatives
#: (benchmarks/bench_free_body.py).
FREE_BODY_METHOD = "RK45"


class FreeCoordinateEquations:
    """The free-coordinate equations of a finalized plant whose prescribed joints follow a
    kinematics source, shared by the free-body integrators
    (:func:`integrate_free_aerodynamic_states`,
    :func:`~flight_systems.wingbeat.paths.free_batch_series`): the state is
    y = [q_f; v_f; Wagner states], the prescribed joints read from ``sample`` at each
    instant, and the free accelerations solve the driver's split equations
    M_ff v̇_f = −b_f − M_fp q̈_p (b: Drake's inverse dynamics at v̇ = 0 under the force
    elements and the generalized forces the caller adds), q̇_f = N(q) v_f.

    plant: finalized; joint_names: the prescribed joints; sample: t [s] -> (q, q̇, q̈) of
    those joints (1-D, in ``joint_names`` order); lag: a
    :class:`~flight_systems.aerodynamics.terms.WagnerLag` whose states (``lag_elements``,
    k) ride along, followed by the distance S = ∫ṡ dt each element has travelled
    [semichords] (what :meth:`~flight_systems.aerodynamics.terms.WagnerLag.periodic_start`
    needs); None: neither. The context :attr:`ctx` holds the state last set; its
    :attr:`q`, :attr:`v` mirror it."""

    def __init__(self, plant, joint_names, sample, *, lag=None, lag_elements: int = 0):
        from pydrake.multibody.tree import MultibodyForces

        self.plant, self.sample = plant, sample
        self.ctx = plant.CreateDefaultContext()
        self.nq, self.nv = plant.num_positions(), plant.num_velocities()
        self.qp, self.vp = joint_indices(plant, joint_names)
        self.qf = complement(self.nq, self.qp)
        self.split = SplitEquations.of_plant(plant, self.vp)
        self.vf = self.split.free
        self.applied = MultibodyForces(plant)
        self.q = plant.GetPositions(self.ctx).copy()
        self.v = plant.GetVelocities(self.ctx).copy()
        self.lag = lag
        self.lag_shape = (int(lag_elements), lag.states_per_element) if lag else (0, 0)
        self.nf = self.qf.size + self.vf.size
        self._zero = np.zeros(self.nv)

    def start(self, lag_state=None) -> np.ndarray:
        """y at the context's state (set the plant's initial state on :attr:`ctx` first),
        with the lag's states ``lag_state`` (N, k) (None: zero)."""
        self.q[:] = self.plant.GetPositions(self.ctx)
        self.v[:] = self.plant.GetVelocities(self.ctx)
        y = [self.q[self.qf], self.v[self.vf]]
        if self.lag is not None:
            y.append(np.zeros(self.lag_shape[0] * self.lag_shape[1]) if lag_state is None
                     else np.asarray(lag_state, float).ravel())
            y.append(np.zeros(self.lag_shape[0]))          # the distance travelled
        return np.concatenate(y)

    def restart(self, y, lag_state) -> np.ndarray:
        """A copy of y with the lag's states ``lag_state`` (N, k) and the distances zero."""
        y = np.array(y, dtype=float)
        y[self.nf:] = 0.0
        y[self.nf:self.nf + self.lag_shape[0] * self.lag_shape[1]] = np.ravel(lag_state)
        return y

    def set_state(self, t: float, y) -> np.ndarray:
        """Set the context to the prescribed joints' state at t and the free part of y;
        returns v̇ with the prescribed accelerations and v̇_f = 0 (what the added-mass term
        sees: the free body's own acceleration would close an algebraic loop)."""
        qd, vd, ad = self.sample(t)
        self.q[self.qp], self.q[self.qf] = qd, y[:self.qf.size]
        self.v[self.vp], self.v[self.vf] = vd, y[self.qf.size:self.nf]
        self.plant.SetPositions(self.ctx, self.q)
        self.plant.SetVelocities(self.ctx, self.v)
        vdot = np.zeros(self.nv)
        vdot[self.vp] = ad
        return vdot

    def lag_state(self, y):
        """The Wagner states (N, k) in y (..., last axis the state), or None without a lag."""
        if self.lag is None:
            return None
        y = np.asarray(y)
        n = self.lag_shape[0] * self.lag_shape[1]
        return y[..., self.nf:self.nf + n].reshape(y.shape[:-1] + self.lag_shape)

    def distance(self, y):
        """The distance S (N,) [semichords] each element has travelled in y, or None."""
        if self.lag is None:
            return None
        return np.asarray(y)[..., self.nf + self.lag_shape[0] * self.lag_shape[1]:]

    def solve(self, vdot, generalized_force) -> np.ndarray:
        """v̇ with its free part solved under the force elements and ``generalized_force``
        (nv,) [N, N m] (written into ``vdot``, which is returned)."""
        plant, applied = self.plant, self.applied
        applied.SetZero()
        plant.CalcForceElementsContribution(self.ctx, applied)
        applied.mutable_generalized_forces()[:] += generalized_force
        bias = plant.CalcInverseDynamics(self.ctx, self._zero, applied)
        self.split.free_accelerations(plant.CalcMassMatrix(self.ctx), bias, vdot)
        return vdot

    def rates(self, vdot, y, aero=None) -> np.ndarray:
        """dy/dt at the context's state y: [N(q) v_f; v̇_f; with a lag, its dy/dt from
        ``aero``'s circulation_qs and semichord_rate (an evaluate_surfaces result)]."""
        out = [self.plant.MapVelocityToQDot(self.ctx, self.v)[self.qf], vdot[self.vf]]
        if self.lag is not None:
            out.append(self.lag.derivatives(aero.circulation_qs, aero.semichord_rate,
                                            self.lag_state(y)).ravel())
            out.append(np.asarray(aero.semichord_rate, float).ravel())
        return np.concatenate(out)


def integrate_free_aerodynamic_states(plant, source: KinematicsSource, joint_names, t, *,
                                      surfaces, segments, settings, root, accuracy: float,
                                      x0, twist=None, vertical_force=None,
                                      deadline=None, what: str = "the free body",
                                      lag_state=None) -> dict:
    """The body free under blade-element aerodynamics, integrating only the free
    coordinates (second route to the Diagram's: the same equations as
    :class:`~flight_systems.dynamics.driver.PrescribedMotionDriver` on the plant, the
    prescribed joints following ``source`` exactly instead of being integrated).

    With q_p, q̇_p, q̈_p the source's at t, the free coordinates obey the driver's split
    equations M_ff v̇_f = −b_f − M_fp q̈_p (b: Drake's inverse dynamics at v̇ = 0 under the
    force elements and the aerodynamic generalized forces Σ_b J_bᵀ [M_b; F_b]), q̇_f = N(q) v_f.
    The aerodynamics see the bodies' accelerations with v̇_f = 0 (the added mass, as the
    Diagram's, which would otherwise close an algebraic loop), the momentum wake started from
    the previous evaluation's downwash and, where its fixed point sits on a jump of the
    loads, the blend of both sides (``wake_jump="blend"`` of
    :func:`~flight_systems.aerodynamics.evaluation.evaluate_surfaces`: the force does not
    chatter between the two sides from one evaluation to the next). scipy's solve_ivp
    (:data:`FREE_BODY_METHOD`) integrates [q_f; v_f] with rtol = atol = ``accuracy``: each
    step's error within accuracy × max(1, |x|) in SI units, the error Drake's Simulator
    controls with its default unit weights at target accuracy ``accuracy`` (the route
    this one replaces; atol 1e-3 of it took twice the derivatives on the bumblebee).

    plant: the finalized plant (its own context is made here); joint_names: the prescribed
    joints (columns of ``source``); t: the sample times (n,) [s], the integration from t[0]
    to t[-1]; surfaces, segments, settings: the lifting surfaces, body segments and
    :class:`~flight_systems.aerodynamics.surfaces.AeroSettings` (bodies by name); root: the
    root body (for the downwash axis); x0: the plant state [q; v] at t[0] (its prescribed
    part is replaced by the source's); twist: None or a callable t -> (θ, θ̇) (n, channels);
    vertical_force: None or a callable t -> F [N] (induced power); deadline: a
    :class:`~flight_systems.util.limits.Deadline` checked (and logging progress) at every
    derivative; lag_state: with a Wagner lag in ``settings``, its states (N, k) at t[0]
    [m²/s] (None: zero), integrated with the free coordinates (:class:`FreeCoordinateEquations`).
    Returns {"states": (n, nq + nv) plant states at t, "lag_states" (n, N, k) and
    "distances" (n, N) [semichords from t[0]] or None, "rhs_evaluations",
    "unconverged_wake": None or (first t [s], largest last change [m/s], count)}. SI units.
    """
    from pydrake.multibody.tree import JacobianWrtVariable
    from scipy.integrate import solve_ivp

    from ..aerodynamics.evaluation import evaluate_surfaces
    from ..aerodynamics.surfaces import SurfaceMotion

    t = np.asarray(t, float)
    cols = [source.joint_names.index(j) for j in joint_names]
    lag = settings.circulation_lag if settings is not None and surfaces else None

    def sample(tk):
        qd, vd, ad = source.evaluate(np.array([tk]))
        return qd[0, cols], vd[0, cols], ad[0, cols]

    eq = FreeCoordinateEquations(plant, joint_names, sample, lag=lag,
                                 lag_elements=sum(s.count for s in surfaces))
    ctx, nq, nv = eq.ctx, eq.nq, eq.nv
    bodies = [plant.GetBodyByName(x.body) for x in list(surfaces) + list(segments)]
    body_index = [int(b.index()) for b in bodies]
    frames = [b.body_frame() for b in bodies]
    channels = [s.twist_channel for s in surfaces] + [None] * len(segments)
    nb, ns = len(bodies), len(surfaces)
    world = plant.world_frame()
    zero3 = np.zeros(3)
    wrench = np.empty((nb, 6))
    J = np.empty((nb, 6, nv))
    state = {"wake": None, "unconverged": None, "count": 0}

    def rhs(tk, y):
        state["count"] += 1
        if deadline is not None:
            deadline.check(f"{what}: t = {tk:.4g} s of {t[-1]:.4g} s reached in "
                           f"{state['count']} derivative evaluations")
        vdot = eq.set_state(tk, y)
        f, res = np.zeros(nv), None
        if nb:
            tt = np.array([tk])
            A = plant.CalcSpatialAccelerationsFromVdot(ctx, vdot)
            tw, twr = twist(tt) if twist is not None else (None, None)
            motions = []
            for i, (body, ch) in enumerate(zip(bodies, channels)):
                X = plant.EvalBodyPoseInWorld(ctx, body)
                V = plant.EvalBodySpatialVelocityInWorld(ctx, body)
                Ab = A[body_index[i]]
                motions.append(SurfaceMotion(
                    R_WB=X.rotation().matrix(), p_WBo=X.translation(), w_WB=V.rotational(),
                    v_WBo=V.translational(), alpha_WB=np.asarray(Ab.rotational()),
                    a_WBo=np.asarray(Ab.translational()),
                    twist=np.asarray(tw[0, ch] if ch is not None and tw is not None else 0.0),
                    twist_rate=np.asarray(twr[0, ch] if ch is not None and tw is not None
                                          else 0.0)))
                J[i] = plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, frames[i],
                                                         zero3, world, world)
            supplied = None if vertical_force is None else float(vertical_force(tt)[0])
            res = evaluate_surfaces(
                list(surfaces), motions[:ns], settings, supplied, body_segments=list(segments),
                body_motions=motions[ns:],
                root_rotation=plant.EvalBodyPoseInWorld(ctx, root).rotation().matrix(),
                downwash_guess=state["wake"], unconverged_wake="return", wake_jump="blend",
                lag_state=eq.lag_state(y))
            state["wake"] = res.downwash
            if res.wake_residual >= settings.wake_tolerance:
                first, worst, n = state["unconverged"] or (tk, 0.0, 0)
                state["unconverged"] = (first, max(worst, res.wake_residual), n + 1)
            wrench[:ns, :3], wrench[:ns, 3:] = res.surface_moment, res.surface_force
            wrench[ns:, :3], wrench[ns:, 3:] = 0.0, res.body_force
            f = np.einsum("bkv,bk->v", J, wrench)
        return eq.rates(eq.solve(vdot, f), y, res)

    plant.SetPositionsAndVelocities(ctx, np.asarray(x0, float))
    y0 = eq.start(lag_state)
    sol = solve_ivp(rhs, (t[0], t[-1]), y0, method=FREE_BODY_METHOD, t_eval=t,
                    rtol=accuracy, atol=accuracy)
    if not sol.success:
        raise ValueError(f"{what}: the free-coordinate integration failed: {sol.message}")
    qd, vd, _ = source.evaluate(t)
    states = np.tile(np.concatenate([eq.q, eq.v]), (t.size, 1))
    states[:, eq.qp], states[:, nq + eq.vp] = qd[:, cols], vd[:, cols]
    states[:, eq.qf], states[:, nq + eq.vf] = sol.y[:eq.qf.size].T, sol.y[eq.qf.size:eq.nf].T
    return {"states": states, "rhs_evaluations": int(sol.nfev),
            "lag_states": None if lag is None else eq.lag_state(sol.y.T),
            "distances": None if lag is None else eq.distance(sol.y.T),
            "unconverged_wake": state["unconverged"]}
