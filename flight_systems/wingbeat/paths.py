"""The computing paths of the one wingbeat pipeline (:mod:`flight_systems.wingbeat.pipeline`):
the held plant and batch evaluation, the free-body integration without a Diagram, and the
Drake Diagram with its replay. See :mod:`flight_systems.wingbeat.pipeline` for the equations.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field, replace

import numpy as np
from pydrake.systems.framework import LeafSystem

from ..aerodynamics.blocked import block_kernel_carries, evaluate_surfaces_blocked
from ..aerodynamics.evaluation import evaluate_surfaces
from ..aerodynamics.instant import InstantLoads
from ..aerodynamics.surfaces import FORCE_COMPONENTS, POWER_COMPONENTS, SurfaceMotion
from ..aerodynamics.system import BladeElementAerodynamics
from ..aerodynamics.terms import settle_lag
from ..dynamics.driver import TORQUE_PARTS, joint_indices
from ..dynamics.held_tree import HeldTree, unsupported_joints
from ..kinematics import KinematicsSource
from ..models.model import Model
from ..util.limits import PROGRESS_SECONDS
from ..util.validation import require_positive
from ..dynamics.wiring import build_checked, connect_prescribed_motion


#: How many finalized held plants :class:`HeldPlant` keeps for reuse (most recent first).
PLANT_CACHE_SIZE = 8

#: ε of :meth:`Model.add_to_plant` for the Diagram with the body free: massless links get
#: ε times the model's mass (Drake's forward dynamics needs positive joint inertias).
MASSLESS_REGULARIZATION = 1e-7


def build_plant(model: Model, condition, body: str, plant=None,
                massless_regularization: float = 0.0):
    """Add ``model`` to a (new, continuous) MultibodyPlant, its root welded at the
    condition's pose (``body="held"``) or floating; not finalized."""
    from pydrake.multibody.plant import MultibodyPlant

    plant = plant if plant is not None else MultibodyPlant(0.0)
    model.add_to_plant(plant, stroke_plane_angle=condition.chain_tilt,
                       massless_regularization=massless_regularization)
    if body == "held":
        plant.WeldFrames(plant.world_frame(),
                         plant.GetFrameByName(model.description.root), condition.X_WB())
    return plant


def hinge_power(w_rel, v_rel, moment, force):
    """P_hinge = −(ω_rel·M + v_rel·F) of one surface: its link's angular and origin velocity
    relative to the root body and its aerodynamic moment (about the link origin) and force,
    all in W; leading dims broadcast, last axis 3 [W] (module docstring)."""
    return -(np.sum(np.asarray(w_rel) * moment, -1) + np.sum(np.asarray(v_rel) * force, -1))


def wing_hinge_powers(plant, ctx, model: Model, wrench_by_surface) -> dict:
    """Aerodynamic hinge power of each wing at the context's state (module docstring)."""
    root = plant.GetBodyByName(model.description.root)
    V_root = plant.EvalBodySpatialVelocityInWorld(ctx, root)
    X_root = plant.EvalBodyPoseInWorld(ctx, root)
    w0, v0, p0 = V_root.rotational(), V_root.translational(), X_root.translation()
    links = {s.name: s.link for s in model.description.surfaces}
    out = {}
    for wname, wing in model.wings.items():
        P = 0.0
        for sname in wing.surfaces:
            b = plant.GetBodyByName(links[sname])
            V = plant.EvalBodySpatialVelocityInWorld(ctx, b)
            p = plant.EvalBodyPoseInWorld(ctx, b).translation()
            w_rel = V.rotational() - w0
            v_rel = V.translational() - (v0 + np.cross(w0, p - p0))
            M, F = wrench_by_surface[sname]
            P += float(hinge_power(w_rel, v_rel, M, F))
        out[wname] = P
    return out


# ----------------------------------------------------------------------------- batch
def twist_series(model: Model, source: KinematicsSource, t):
    """The source's twist channels if it has the model's number of them, else zeros."""
    if source.twist_count == model.twist_channels:
        return source.twist(t)
    z = np.zeros((t.size, model.twist_channels))
    return z, z.copy()


class HeldPlant:
    """The model's plant with its root floating but held, built once: the poses,
    velocities, accelerations and spatial-velocity Jacobians (origin, W) of every body that
    carries a lifting surface or body segment, and the joint-space inverse dynamics split
    into inertial (M v̇ + C v, no forces) and gravity (−τ_g) parts, at every sample.

    The root is put at a pose X_WB with zero velocity and acceleration at every sample (on
    its mean path: a force balance or a wind tunnel), so one plant serves any body attitude;
    the root's rows of the generalized forces are what holds it there. :meth:`evaluate`
    also takes a moving root (X_WB per sample, V_WB, A_WB).
    stroke_plane_angle: tilt of the wing chains (:meth:`Model.sdf_text`); gravity: g [m/s²]
    in place of the model's

    :meth:`evaluate` runs the vectorised recursive Newton–Euler of
    :class:`~flight_systems.dynamics.held_tree.HeldTree` (all samples at once, the plant's
    data read once) when the tree carries every joint of the plant (revolute, prismatic and
    weld joints below a quaternion-floating root: ``tree`` is then not None); otherwise, and
    with ``method="drake"``, Drake's own calls sample by sample (``CalcInverseDynamics``,
    ``CalcGravityGeneralizedForces``, ``CalcJacobianSpatialVelocity``,
    ``CalcSpatialAccelerationsFromVdot``).
    """

    METHODS = ("tree", "drake")

    #: Finalized plants and their trees by (SDF text, gravity, root, joints, bodies): the
    #: plant is a function of these alone and is not changed after Finalize, so held plants
    #: of the same model share it (each has its own context and its own kept answer);
    #: the :data:`PLANT_CACHE_SIZE` most recent are kept.
    _plants: "OrderedDict" = None

    def __init__(self, model: Model, stroke_plane_angle: float | None = None,
                 gravity: float | None = None):
        from pydrake.multibody.tree import MultibodyForces

        self.model = model
        bodies = tuple(s.body for s in model.lifting_surfaces() + model.body_segments())
        key = (model.sdf_text(stroke_plane_angle=stroke_plane_angle),
               None if gravity is None else float(gravity), model.description.gravity,
               model.description.root, tuple(model.joint_names), bodies)
        cache = HeldPlant._plants
        if cache is None:
            cache = HeldPlant._plants = OrderedDict()
        if key in cache:
            cache.move_to_end(key)
        else:
            cache[key] = self._build(model, stroke_plane_angle, gravity, bodies)
            while len(cache) > PLANT_CACHE_SIZE:
                cache.popitem(last=False)
        (self.plant, self.root, self.bodies, self.q_index, self.v_index, self.root_velocities,
         self.tree) = cache[key]
        self.bodies = list(self.bodies)
        self.context = self.plant.CreateDefaultContext()
        self._none = MultibodyForces(self.plant)

    @staticmethod
    def _build(model: Model, stroke_plane_angle, gravity, bodies) -> tuple:
        """The finalized plant and what is read from it once (the held tree among them)."""
        from pydrake.multibody.plant import MultibodyPlant

        plant = MultibodyPlant(0.0)
        model.add_to_plant(plant, stroke_plane_angle=stroke_plane_angle)
        if gravity is not None:
            plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, -gravity])
        plant.Finalize()
        root = plant.GetBodyByName(model.description.root)
        if not root.is_floating_base_body():
            raise ValueError(f"model {model.name!r}: its root {model.description.root!r} must "
                             "be free (attached to nothing) to be held")
        q_index, v_index = joint_indices(plant, model.joint_names)
        body_list = tuple(plant.GetBodyByName(b) for b in bodies)
        start = root.floating_velocities_start_in_v()
        # the root's six velocities (root_velocities): their rows of the generalized forces
        # hold the body; the vectorised tree (tree) is None when the plant has a joint it
        # does not carry
        tree = HeldTree.of_plant(plant, root, body_list, q_index, v_index)
        q_index.flags.writeable = v_index.flags.writeable = False
        return plant, root, body_list, q_index, v_index, slice(start, start + 6), tree

    def evaluate(self, q, v, a, X_WB, accelerations: bool = True, V_WB=None, A_WB=None,
                 method: str | None = None) -> dict:
        """Per sample k of joint angles q, rates v, accelerations a (n, J, model joint order)
        with the root at X_WB (a RigidTransform, or a sequence of n of them) moving with
        V_WB = [w_WB; v_WBo] and A_WB = [α_WB; a_WBo] in W ((6,) or (n, 6) [rad/s, m/s,
        rad/s², m/s²]; None: at rest): arrays R (B, n, 3, 3), p, w, vel, alpha, acc
        (B, n, 3), J (B, n, 6, nv), inertial and gravity (n, nv) [SI]; ``accelerations=False``
        leaves out alpha and acc (the bodies' spatial accelerations, which an analysis
        without added mass does not use). method: "tree" (the vectorised tree; the default
        when ``tree`` is not None) or "drake" (the per-sample loop of Drake calls, the
        default otherwise). The last call's answer is kept: called again with equal inputs
        (the cambered and flat-plate analyses of one wingbeat) it returns the same arrays
        (read-only) without evaluating again."""
        if method is None:
            method = "tree" if self.tree is not None else "drake"
        if method not in self.METHODS:
            raise ValueError(f"method = {method!r} is not allowed; allowed: "
                             f"{', '.join(self.METHODS)}")
        if method == "tree" and self.tree is None:
            raise ValueError(f"method = 'tree' is not allowed for model {self.model.name!r}: "
                             "its plant has joints the held tree does not carry ("
                             f"{', '.join(unsupported_joints(self.plant, self.root))})")
        poses = [X_WB] if hasattr(X_WB, "GetAsMatrix4") else list(X_WB)
        n = np.shape(q)[0]
        if len(poses) not in (1, n):
            raise ValueError(f"X_WB has {len(poses)} poses; allowed: one, or one per sample "
                             f"({n})")
        motion = [np.zeros(6) if x is None else np.asarray(x, float) for x in (V_WB, A_WB)]
        for name, x in zip(("V_WB", "A_WB"), motion):
            if x.shape not in ((6,), (n, 6)):
                raise ValueError(f"{name} has shape {x.shape}; allowed: (6,) or ({n}, 6)")
        T = np.array([X.GetAsMatrix4() for X in poses])
        inputs = tuple(np.ascontiguousarray(x, dtype=float).tobytes()
                       for x in (q, v, a, T, *motion)) + (bool(accelerations), method)
        last = getattr(self, "_last", None)
        if last is not None and last[0] == inputs:
            return dict(last[1])
        if method == "tree":
            R_WB, p_WB = T[:, :3, :3], T[:, :3, 3]
            out = self.tree.evaluate(q, v, a, R_WB if len(poses) > 1 else R_WB[0],
                                     p_WB if len(poses) > 1 else p_WB[0], *motion,
                                     accelerations=accelerations)
        else:
            out = self._drake_loop(np.asarray(q, float), np.asarray(v, float),
                                   np.asarray(a, float), poses, *motion, accelerations)
        for arr in out.values():
            arr.flags.writeable = False   # shared with the next equal call
        self._last = (inputs, out)
        return dict(out)

    def _drake_loop(self, q, v, a, poses, V_WB, A_WB, accelerations):
        """:meth:`evaluate` by Drake's calls, sample by sample. The loop makes only the
        Drake calls and appends their results to lists (one array per quantity at the end):
        numpy item writes per body and sample cost more than the Drake calls they store."""
        from pydrake.multibody.tree import JacobianWrtVariable

        plant, ctx = self.plant, self.context
        n, nv, nb = q.shape[0], plant.num_velocities(), len(self.bodies)
        nq = plant.num_positions()
        root_v = self.root_velocities
        root_fixed = len(poses) == 1 and not np.any(V_WB) and not np.any(A_WB)
        plant.SetFreeBodyPose(ctx, self.root, poses[0])   # the same at every sample if fixed
        root_q = [plant.GetPositions(ctx)]
        for X in poses[1:]:
            plant.SetFreeBodyPose(ctx, self.root, X)
            root_q.append(plant.GetPositions(ctx))
        x = np.concatenate([root_q[0], np.zeros(nv)])
        aa = np.zeros(nv)
        V_root = np.broadcast_to(V_WB, (n, 6))
        A_root = np.broadcast_to(A_WB, (n, 6))
        qi, vi = self.q_index, nq + self.v_index
        world = plant.world_frame()
        frames = [body.body_frame() for body in self.bodies]
        index = [int(body.index()) for body in self.bodies]
        origin, kV = np.zeros(3), JacobianWrtVariable.kV
        set_state = plant.SetPositionsAndVelocities
        inverse_dynamics, gravity = plant.CalcInverseDynamics, plant.CalcGravityGeneralizedForces
        pose, velocity = plant.EvalBodyPoseInWorld, plant.EvalBodySpatialVelocityInWorld
        jacobian, spatial_acc = plant.CalcJacobianSpatialVelocity, plant.CalcSpatialAccelerationsFromVdot
        # A held root at rest (e.g. the bat's body segment) has the same pose, zero velocity
        # and the same Jacobian at every sample (they depend on the root's own, fixed,
        # coordinates only): evaluated once here, outside the loop.
        moving = [b for b, body in enumerate(self.bodies)
                  if body.index() != self.root.index() or not root_fixed]
        held = [b for b in range(nb) if b not in moving]
        if held:
            set_state(ctx, x)
            X_root = pose(ctx, self.root).GetAsMatrix34()
            V_root0 = velocity(ctx, self.root).get_coeffs()
            J_root = jacobian(ctx, kV, self.root.body_frame(), origin, world, world)
        pairs = [(self.bodies[b], frames[b]) for b in moving]
        inertial, grav, X_all, V_all, J_all, A_all = [], [], [], [], [], []
        for k in range(n):
            if len(root_q) > 1:
                x[:nq] = root_q[k]
            x[qi], x[vi], aa[self.v_index] = q[k], v[k], a[k]
            if not root_fixed:
                x[nq + root_v.start:nq + root_v.stop], aa[root_v] = V_root[k], A_root[k]
            set_state(ctx, x)
            inertial.append(inverse_dynamics(ctx, aa, self._none))
            grav.append(gravity(ctx))
            if accelerations:
                A = spatial_acc(ctx, aa)
                A_all.extend(A[i].get_coeffs() for i in index)
            for body, frame in pairs:
                X_all.append(pose(ctx, body).GetAsMatrix34())
                V_all.append(velocity(ctx, body).get_coeffs())
                J_all.append(jacobian(ctx, kV, frame, origin, world, world))
        # lists are sample-major (k, b): to (B, n, ...), the held root's rows filled in
        nm = len(moving)
        X = np.empty((nb, n, 3, 4))
        V = np.empty((nb, n, 6))
        J = np.empty((nb, n, 6, nv))
        if nm:
            X[moving] = np.array(X_all).reshape(n, nm, 3, 4).swapaxes(0, 1)
            V[moving] = np.array(V_all).reshape(n, nm, 6).swapaxes(0, 1)
            J[moving] = np.array(J_all).reshape(n, nm, 6, nv).swapaxes(0, 1)
        if held:
            X[held], V[held], J[held] = X_root, V_root0, J_root
        out = {"R": np.ascontiguousarray(X[..., :3]),
               "p": np.ascontiguousarray(X[..., 3]),
               "w": np.ascontiguousarray(V[..., :3]),
               "vel": np.ascontiguousarray(V[..., 3:]),
               "J": J,
               "inertial": np.array(inertial).reshape(n, nv),
               "gravity": -np.array(grav).reshape(n, nv)}
        if accelerations:
            A_all = np.array(A_all).reshape(n, nb, 6).swapaxes(0, 1)
            out["alpha"] = np.ascontiguousarray(A_all[..., :3])
            out["acc"] = np.ascontiguousarray(A_all[..., 3:])
        return out


def generalized_aerodynamic_forces(J, surface_moment, surface_force, segment_force):
    """f_aero = Σ_b J_bᵀ [M_b; F_b] (moments about each body origin; segments' forces act
    at their body origin) from Jacobians J (B, n, 6, nv) and wrenches (·, n, 3) [N m or N]."""
    wrench = np.concatenate(
        [np.concatenate([surface_moment, np.zeros_like(segment_force)]),
         np.concatenate([surface_force, segment_force])], axis=-1)      # (B, n, 6)
    return np.einsum("bnkv,bnk->nv", J, wrench)


def _held_motions(model: Model, source, condition, t):
    """The held body's kinematics at the sample times ``t``: (HeldPlant, its evaluation,
    q, v, a in the model's joint order, the surfaces' and the body segments'
    SurfaceMotion series)."""
    held = HeldPlant(model, condition.chain_tilt)
    q_all, v_all, a_all = source.evaluate(t)
    cols = [source.joint_names.index(j) for j in model.joint_names]
    q, v, a = q_all[:, cols], v_all[:, cols], a_all[:, cols]
    tw, twr = twist_series(model, source, t)
    surfaces = model.lifting_surfaces()
    S = held.evaluate(q, v, a, condition.X_WB())
    R, p, w, vel, alpha, acc = (S[k] for k in ("R", "p", "w", "vel", "alpha", "acc"))
    zero_t = np.zeros(t.size)
    motions = [SurfaceMotion(R_WB=R[i], p_WBo=p[i], w_WB=w[i], v_WBo=vel[i], alpha_WB=alpha[i],
                             a_WBo=acc[i],
                             twist=tw[:, s.twist_channel] if s.twist_channel is not None else zero_t,
                             twist_rate=(twr[:, s.twist_channel] if s.twist_channel is not None
                                         else zero_t))
               for i, s in enumerate(surfaces)]
    seg_motions = [SurfaceMotion(R_WB=R[i], p_WBo=p[i], w_WB=w[i], v_WBo=vel[i],
                                 alpha_WB=alpha[i], a_WBo=acc[i], twist=zero_t, twist_rate=zero_t)
                   for i in range(len(surfaces), len(held.bodies))]
    return held, S, q, v, a, motions, seg_motions


def periodic_lag_state(model: Model, source, condition, t, vertical_force=None) -> np.ndarray:
    """The Wagner states (N_total, k) [m²/s] at ``t[0]`` of the held body's periodic
    wingbeat: the states the held batch path starts from with ``wagner_start =
    "periodic"`` (:meth:`~flight_systems.aerodynamics.terms.WagnerLag.periodic_states`,
    solved together with the wake as :func:`batch_series` solves it), so that a Diagram
    started there gives the batch path's forces from its first wingbeat. ``t``: uniform
    sample times over whole periods [s]; ``vertical_force``: the F(t) [N] of the induced
    power (as :func:`batch_series`), None for the wings' own; the model's lag must be on."""
    settings = model.aero_settings(-condition.flight_velocity)
    lag = settings.circulation_lag
    if lag is None:
        raise ValueError(f"{model.name}: circulation_lag = \"none\": there is no lag state "
                         "to start")
    t = np.asarray(t, dtype=float)
    if lag.start != "periodic":
        settings = replace(settings, circulation_lag=replace(lag, start="periodic"))
    _, _, _, _, _, motions, seg_motions = _held_motions(model, source, condition, t)
    supplied = None if vertical_force is None else vertical_force(t)
    res = evaluate_surfaces(model.lifting_surfaces(), motions, settings, supplied,
                            body_segments=model.body_segments(), body_motions=seg_motions,
                            times=t, root_rotation=condition.X_WB().rotation().matrix())
    return np.array(res.lag_states[0])


def batch_series(model: Model, source, condition, t, vertical_force=None) -> dict:
    """The held body's series (batch); ``vertical_force``: the force F(t) [N] (a callable
    of the sample times) that sets the induced power, None for the wings' own vertical
    force (:func:`flight_systems.wingbeat.pipeline.induced_power_trace`)."""
    held, S, q, v, a, motions, seg_motions = _held_motions(model, source, condition, t)
    n, vi = t.size, held.v_index
    surfaces, segments = model.lifting_surfaces(), model.body_segments()
    nb = len(held.bodies)
    R, p, w, vel, alpha, acc = (S[k] for k in ("R", "p", "w", "vel", "alpha", "acc"))
    inertial, gravity = S["inertial"], S["gravity"]
    if nb:
        settings = model.aero_settings(-condition.flight_velocity)
        supplied = None if vertical_force is None else vertical_force(t)
        if not segments and block_kernel_carries(settings):
            # independent samples and only the terms the structure-of-arrays kernel carries:
            # in blocks of samples (the same numbers to rounding, less memory, faster)
            res = evaluate_surfaces_blocked(surfaces, motions, settings, supplied)
            surface_force, surface_moment = res["surface_force"], res["surface_moment"]
            body_force = np.zeros((0, n, 3))
            extra = {}
            aero_power, aero_force = res["powers"], res["forces"]
            own_vf, used_vf = res["own_vertical_force"], res["vertical_force"]
            surf_vf = res["surface_vertical_force"]
        else:
            res = evaluate_surfaces(surfaces, motions, settings, supplied,
                                    body_segments=segments, body_motions=seg_motions, times=t,
                                    root_rotation=condition.X_WB().rotation().matrix())
            surface_force, surface_moment, body_force = (res.surface_force,
                                                         res.surface_moment, res.body_force)
            extra = {"aero": res, "alpha": res.alpha}
            aero_power = {k: np.asarray(v, float) for k, v in res.powers.items()}
            aero_force = {k: np.asarray(v, float) for k, v in res.forces.items()}
            own_vf, used_vf = res.own_vertical_force, res.vertical_force
            surf_vf = res.surface_vertical_force
    else:   # a model without aerodynamics (e.g. Bergou et al.'s articulated bat)
        surface_force = surface_moment = body_force = np.zeros((0, n, 3))
        extra = {}
        aero_power = {k: np.zeros(n) for k in POWER_COMPONENTS}
        aero_force = {k: np.zeros((n, 3)) for k in FORCE_COMPONENTS}
        own_vf = used_vf = np.zeros(n)
        surf_vf = np.zeros((0, n))
    f_aero = generalized_aerodynamic_forces(S["J"], surface_moment, surface_force, body_force)
    parts = {"inertial": inertial[:, vi], "gravity": gravity[:, vi],
             "aerodynamic": -f_aero[:, vi], "applied": np.zeros((n, vi.size))}
    # hinge power: surface links relative to the (held, fixed) root
    hinge = np.zeros((n, len(model.wings)))
    index = {s.name: i for i, s in enumerate(surfaces)}
    for c, wing in enumerate(model.wings.values()):
        for sname in wing.surfaces:
            i = index[sname]
            hinge[:, c] += hinge_power(w[i], vel[i], surface_moment[i], surface_force[i])
    X = condition.X_WB()
    return {"q": q, "v": v, "a": a, "torque": sum(parts.values()), "parts": parts,
            "surface_force": surface_force, "surface_moment": surface_moment,
            "segment_force": body_force, "hinge": hinge,
            "body_position": np.tile(X.translation(), (n, 1)), "aero_power": aero_power,
            "aero_force": aero_force, "own_vertical_force": own_vf,
            "induced_vertical_force": used_vf, "surface_vertical_force": surf_vf,
            "extra": {**extra, "root_wrench_W": f_aero[:, held.root_velocities]}}


def free_batch_series(model: Model, source, condition, t, accuracy: float,
                      vertical_force=None, *, integrator: str = "DOP853") -> dict:
    """The body free without a Diagram: scipy (``integrator``: DOP853 or RK45, rtol
    ``accuracy``, atol 1e-3 of it) integrates the free coordinates alone,
    M_ff v̇_f = −b_f − M_fp q̈_p with b the inverse dynamics at v̇ = 0 under gravity and the
    aerodynamic generalized forces (the driver's split equations,
    :class:`~flight_systems.dynamics.free_flight.FreeCoordinateEquations`), the prescribed
    joints following the source exactly; then every output is evaluated at the integrated
    state. The added-mass term sees the prescribed accelerations with v̇_f = 0, as in the
    Diagram. With a Wagner lag (``circulation_lag``) its states are integrated with the free
    coordinates, dy/dt of :meth:`~flight_systems.aerodynamics.terms.WagnerLag.derivatives`
    along the free body's own element velocities, starting from rest or (``wagner_start =
    "periodic"``, ``t`` uniform over whole periods) at the start that this free wingbeat
    brings back to itself (:func:`~flight_systems.aerodynamics.terms.settle_lag` from the held
    body's periodic states, :func:`periodic_lag_state`: two or three integrations);
    ``extra["lag_states"]`` holds them at ``t`` (n, N_total, k), ``extra["lag_periodicity"]``
    the settled start's last move (None from rest)."""
    from pydrake.multibody.math import SpatialVelocity
    from pydrake.multibody.tree import JacobianWrtVariable, MultibodyForces
    from pydrake.math import RigidTransform
    from scipy.integrate import solve_ivp

    from ..dynamics.free_flight import FreeCoordinateEquations

    plant = free_plant(model, condition)
    names = model.joint_names
    src_cols = [source.joint_names.index(j) for j in names]
    surfaces, segments = model.lifting_surfaces(), model.body_segments()
    bodies = [plant.GetBodyByName(x.body) for x in surfaces + segments]
    settings = model.aero_settings() if bodies else None
    lag = settings.circulation_lag if settings is not None and surfaces else None
    # one instant at a time: the source's scalar path (a duck-typed source without one: its
    # evaluate's row)
    evaluate_at = getattr(source, "evaluate_at", None) or (
        lambda tk: tuple(x[0] for x in source.evaluate(np.array([tk]))))
    eq = FreeCoordinateEquations(plant, names,
                                 lambda tk: tuple(x[src_cols] for x in evaluate_at(tk)),
                                 lag=lag, lag_elements=sum(s.count for s in surfaces))
    ctx, nq, nv, qp, vp, q, v = eq.ctx, eq.nq, eq.nv, eq.qp, eq.vp, eq.q, eq.v
    world = plant.world_frame()
    none = MultibodyForces(plant)
    root = plant.GetBodyByName(model.description.root)
    plant.SetFreeBodyPose(ctx, root, RigidTransform(condition.X_WB().rotation(), np.zeros(3)))
    plant.SetFreeBodySpatialVelocity(ctx, root, SpatialVelocity(condition.angular_velocity_W,
                                                                condition.flight_velocity))

    # the surfaces' loads at one instant in one pass over their elements (the same equations
    # as evaluate_surfaces, to rounding) where the settings allow; else evaluate_surfaces
    instant = (InstantLoads(surfaces, settings) if settings is not None
               and InstantLoads.carries(settings, segments) else None)
    channels = [x.twist_channel for x in surfaces]

    def instant_aero(tk, vdot):
        tw, twr = twist_series(model, source, np.array([tk]))
        A = plant.CalcSpatialAccelerationsFromVdot(ctx, vdot)
        S = len(bodies)
        R, kin, J = np.empty((S, 3, 3)), np.empty((6, S, 3)), np.empty((S, 6, nv))
        for i, body in enumerate(bodies):
            X = plant.EvalBodyPoseInWorld(ctx, body)
            V = plant.EvalBodySpatialVelocityInWorld(ctx, body)
            Ab = A[int(body.index())]
            R[i] = X.rotation().matrix()
            kin[:, i] = (X.translation(), V.rotational(), V.translational(), Ab.rotational(),
                         Ab.translational(), np.zeros(3))
            J[i] = plant.CalcJacobianSpatialVelocity(
                ctx, JacobianWrtVariable.kV, body.body_frame(), np.zeros(3), world, world)
        twist = np.array([tw[0, c] if c is not None else 0.0 for c in channels])
        rate = np.array([twr[0, c] if c is not None else 0.0 for c in channels])
        supplied = None if vertical_force is None else vertical_force(np.array([tk]))[0]
        F, M = instant.loads(R, kin[0], kin[1], kin[2], kin[3], kin[4], twist, rate, supplied)
        body_force = np.zeros((0, 3))
        f = generalized_aerodynamic_forces(J[:, None], M[:, None], F[:, None],
                                           body_force[:, None])[0]
        return M, F, body_force, f, None

    def aero(tk, vdot, lag_state=None):
        """Surface and segment wrenches, their generalized forces and the evaluate_surfaces
        result (None from InstantLoads) at the context's state (with a lag, its states
        ``lag_state`` (N_total, k))."""
        if not bodies:
            return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(nv), None
        if instant is not None:
            return instant_aero(tk, vdot)
        tw, twr = twist_series(model, source, np.array([tk]))
        A = plant.CalcSpatialAccelerationsFromVdot(ctx, vdot)
        motions, J = [], []
        for i, body in enumerate(bodies):
            X = plant.EvalBodyPoseInWorld(ctx, body)
            V = plant.EvalBodySpatialVelocityInWorld(ctx, body)
            Ab = A[int(body.index())]
            ch = surfaces[i].twist_channel if i < len(surfaces) else None
            motions.append(SurfaceMotion(
                R_WB=X.rotation().matrix(), p_WBo=X.translation(), w_WB=V.rotational(),
                v_WBo=V.translational(), alpha_WB=np.asarray(Ab.rotational()),
                a_WBo=np.asarray(Ab.translational()),
                twist=np.asarray(tw[0, ch] if ch is not None else 0.0),
                twist_rate=np.asarray(twr[0, ch] if ch is not None else 0.0)))
            J.append(plant.CalcJacobianSpatialVelocity(
                ctx, JacobianWrtVariable.kV, body.body_frame(), np.zeros(3), world, world))
        k = len(surfaces)
        supplied = None if vertical_force is None else vertical_force(np.array([tk]))[0]
        res = evaluate_surfaces(surfaces, motions[:k], settings, supplied, body_segments=segments,
                                body_motions=motions[k:],
                                root_rotation=plant.EvalBodyPoseInWorld(ctx, root).rotation().matrix(),
                                lag_state=lag_state)
        f = generalized_aerodynamic_forces(np.array(J)[:, None], res.surface_moment[:, None],
                                           res.surface_force[:, None],
                                           res.body_force[:, None])[0]
        return res.surface_moment, res.surface_force, res.body_force, f, res

    def accelerations(tk, y):
        """v̇ with the free part solved, and the loads; the aerodynamics see v̇_f = 0."""
        vdot = eq.set_state(tk, y)
        loads = aero(tk, vdot.copy(), eq.lag_state(y))
        return eq.solve(vdot, loads[3]), loads

    def rhs(tk, y):
        vdot, loads = accelerations(tk, y)
        return eq.rates(vdot, y, loads[4])

    def integrate(y0, times):
        sol = solve_ivp(rhs, (times[0], times[-1]), y0, method=integrator, t_eval=times,
                        rtol=accuracy, atol=accuracy * 1e-3)
        if not sol.success:
            raise ValueError(f"the free-body integration of {model.name!r} failed: "
                             f"{sol.message}")
        return sol

    y0 = eq.start()
    if lag is not None and lag.start == "periodic":
        def run(span, start):
            sol = integrate(eq.restart(y0, start), span)
            return eq.lag_state(sol.y[:, -1]), eq.distance(sol.y[:, -1]), sol

        sol, _, lag_change = settle_free_lag(
            lag, run, periodic_lag_state(model, source, condition, t, vertical_force), t,
            accuracy, f"the free-body wingbeat of {model.name!r}")
        sol.t, sol.y = sol.t[:-1], sol.y[:, :-1]
    else:
        sol, lag_change = integrate(y0, t), None
    n, J = t.size, len(names)
    out = {"torque": np.empty((n, J)), "parts": {k: np.empty((n, J)) for k in TORQUE_PARTS},
           "surface_force": np.empty((len(surfaces), n, 3)),
           "surface_moment": np.empty((len(surfaces), n, 3)),
           "segment_force": np.empty((len(segments), n, 3)),
           "hinge": np.empty((n, len(model.wings))), "body_position": np.empty((n, 3)),
           "q": np.empty((n, J)), "v": np.empty((n, J)), "a": np.empty((n, J))}
    states = np.empty((n, nq + nv))
    for k, (tk, y) in enumerate(zip(sol.t, sol.y.T)):
        vdot, (M_s, F_s, F_b, f, _) = accelerations(tk, y)
        parts = {"inertial": plant.CalcInverseDynamics(ctx, vdot, none),
                 "gravity": -plant.CalcGravityGeneralizedForces(ctx), "aerodynamic": -f,
                 "applied": np.zeros(nv)}
        for p_name, val in parts.items():
            out["parts"][p_name][k] = val[vp]
        out["torque"][k] = sum(val[vp] for val in parts.values())
        out["surface_moment"][:, k], out["surface_force"][:, k] = M_s, F_s
        out["segment_force"][:, k] = F_b
        wrenches = {x.name: (M_s[i], F_s[i]) for i, x in enumerate(surfaces)}
        out["hinge"][k] = list(wing_hinge_powers(plant, ctx, model, wrenches).values())
        out["body_position"][k] = plant.EvalBodyPoseInWorld(ctx, root).translation()
        out["q"][k], out["v"][k], out["a"][k] = q[qp], v[vp], vdot[vp]
        states[k] = np.concatenate([q, v])
    out["extra"] = {"state": states, "rhs_evaluations": sol.nfev, "tracking_error_rad": 0.0}
    if lag is not None:
        out["extra"]["lag_states"] = eq.lag_state(sol.y.T)
        out["extra"]["lag_periodicity"] = lag_change
    return out


def settle_free_lag(lag, run, start, t, accuracy: float, what: str):
    """The free body's periodic Wagner start over the whole periods that the uniform samples
    ``t`` cover, closing one step past the last (as
    :meth:`~flight_systems.aerodynamics.terms.WagnerLag.periodic_states` closes the held
    body's): :func:`~flight_systems.aerodynamics.terms.settle_lag` from ``start`` (N, k),
    ``run(span, start)`` integrating over span = t and t[-1] + Δt and returning (end
    states, distances, result), to the integration's ``accuracy``. Returns settle_lag's
    (result, start, change)."""
    span = np.append(t, t[-1] + (t[1] - t[0]))
    return settle_lag(lag, lambda y: run(span, y), start, tolerance=accuracy,
                      accuracy=accuracy, what=what)


def free_plant(model: Model, condition):
    """A finalized continuous plant of ``model`` with its root free (stroke plane tilted as
    the condition asks)."""
    plant = build_plant(model, condition, "free")
    plant.Finalize()
    return plant


# ----------------------------------------------------------------------------- Diagram
class VerticalForceTraceSource(LeafSystem):
    """A Drake source of a vertical-force trace F(t) [N], output port ``vertical_force``;
    ``trace``: a callable of time t [s] (a numpy array) returning F [N]."""

    def __init__(self, trace):
        super().__init__()
        self._trace = trace
        self._out = self.DeclareVectorOutputPort(
            "vertical_force", 1,
            lambda c, o: o.SetFromVector([float(self._trace(np.array([c.get_time()]))[0])]))

    def get_vertical_force_output_port(self):
        return self._out


@dataclass
class WingbeatDiagram:
    """The built Diagram and its parts (plant, kinematics, driver, aerodynamics,
    body_accelerations) and the state logger."""

    diagram: object
    plant: object
    kinematics: object
    driver: object
    aerodynamics: object
    body_accelerations: object
    state_logger: object | None
    scene_graph: object | None = None
    spatial_force_multiplexer: object | None = None
    spatial_force_inputs: list = field(default_factory=list)
    generalized_forces: object | None = None


def build_diagram(model: Model, source: KinematicsSource, condition, *,
                  body: str = "held", builder=None, log_period: float | None = None,
                  spatial_force_inputs: int = 0, scene_graph: bool = False,
                  vertical_force=None, generalized_forces=None,
                  tracking_frequency: float = 0.0, lag_times=None) -> WingbeatDiagram:
    """Kinematics source → prescribed-motion driver → plant; the blade-element
    aerodynamics reads the plant's body poses and velocities (and the prescribed body
    accelerations, for added mass) and applies its forces to the plant and the driver.
    The free body's own acceleration is not fed to the added-mass term (it would close an
    algebraic loop through the aerodynamics); with the body held this is exact.

    builder: add to your own DiagramBuilder (not built here; ``diagram`` is None).
    log_period: log the plant state every log_period seconds (None: no logger).
    spatial_force_inputs: inputs of the multiplexer that feeds the aerodynamic forces to
        the plant and the driver left open for your own forces (``spatial_force_inputs``
        of the result; connect each before building).
    scene_graph: add the plant with a SceneGraph (for a MeshcatVisualizer).
    vertical_force: F(t) [N] (a callable of time) fed to the aerodynamics' ``vertical_force``
        input by a :class:`VerticalForceTraceSource` to set the induced power; None: the
        wings' own vertical force.
    generalized_forces: a function of the finalized plant returning a System (e.g.
        ``lambda plant: ShoulderSpringSystem(plant, springs)``) with a
        ``generalized_forces`` output (all plant velocities) and a ``plant_state`` input,
        added and wired to the plant and the driver (``generalized_forces`` of the result).
    tracking_frequency: the driver's PD natural frequency [rad/s] (0: none), which a
        simulation that integrates the prescribed joints needs to stay on its prescription.
    lag_times: with a Wagner lag that starts ``"periodic"`` (``wagner_start``), the uniform
        sample times over whole periods [s] whose periodic solution the aerodynamics'
        lag state starts at (:func:`periodic_lag_state`, the held body at ``condition``:
        the batch path's start; with the body free, the wingbeat on its initial path);
        None: 200 samples of one period from t = 0. A lag that starts ``"rest"`` starts
        at zero.
    """
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import LogVectorOutput

    own = builder is None
    builder = builder or DiagramBuilder()
    sg = None
    if scene_graph:
        plant, sg = AddMultibodyPlantSceneGraph(builder, MultibodyPlant(0.0))
        build_plant(model, condition, body, plant,
                    massless_regularization=MASSLESS_REGULARIZATION if body == "free" else 0.0)
    else:
        plant = builder.AddSystem(build_plant(
            model, condition, body,
            massless_regularization=MASSLESS_REGULARIZATION if body == "free" else 0.0))
    plant.set_name("plant")
    plant.Finalize()
    aero = None
    if model.lifting_surfaces() or model.body_segments():
        settings = model.aero_settings(-condition.flight_velocity if body == "held"
                                       else np.zeros(3))
        lag, y0 = settings.circulation_lag, None
        if lag is not None and lag.start == "periodic" and model.lifting_surfaces():
            if lag_times is None:
                if source.period is None:
                    raise ValueError(f"{model.name}: wagner_start = 'periodic' needs periodic "
                                     "kinematics or lag_times (uniform samples over whole "
                                     "periods); give wagner_start = 'rest' otherwise")
                lag_times = np.arange(200) * (source.period / 200)
            y0 = periodic_lag_state(model, source, condition, lag_times, vertical_force)
        aero = builder.AddSystem(BladeElementAerodynamics(
            plant, model.lifting_surfaces(), settings,
            twist_channels=model.twist_channels, body_segments=model.body_segments(),
            root=model.description.root, initial_lag_state=y0))
        aero.set_name("aerodynamics")
        if vertical_force is not None:
            trace = builder.AddSystem(VerticalForceTraceSource(vertical_force))
            trace.set_name("vertical_force_trace")
            builder.Connect(trace.get_vertical_force_output_port(),
                            aero.get_vertical_force_input_port())
    twist = bool(model.twist_channels) and source.twist_count == model.twist_channels
    forces = None
    if generalized_forces is not None:
        forces = builder.AddSystem(generalized_forces(plant))
    wired = connect_prescribed_motion(builder, plant, source, aerodynamics=aero,
                                      connect_twist=twist, generalized_forces=forces,
                                      tracking_frequency=tracking_frequency,
                                      spatial_force_inputs=spatial_force_inputs)
    kin, driver, acc = wired.kinematics, wired.driver, wired.body_accelerations
    logger = None
    if log_period is not None:
        logger = LogVectorOutput(plant.get_state_output_port(), builder,
                                 require_positive("log_period", log_period, "s"))
        logger.set_name("log_state")
    diagram = build_checked(builder) if own else None
    return WingbeatDiagram(diagram=diagram, plant=plant, kinematics=kin,
                           driver=driver, aerodynamics=aero, body_accelerations=acc,
                           state_logger=logger, scene_graph=sg,
                           spatial_force_multiplexer=wired.spatial_force_multiplexer,
                           spatial_force_inputs=wired.spatial_force_inputs,
                           generalized_forces=forces)


def replay(model, wd: WingbeatDiagram, root_ctx, t, states, aero_states=None) -> dict:
    """Evaluate the Diagram's ports at each (time, plant state) (module docstring);
    ``aero_states``: the aerodynamics' own (Wagner) state at each sample, if it has one."""
    plant, driver, aero = wd.plant, wd.driver, wd.aerodynamics
    pctx = plant.GetMyMutableContextFromRoot(root_ctx)
    dctx = driver.GetMyContextFromRoot(root_ctx)
    actx = aero.GetMyContextFromRoot(root_ctx) if aero is not None else None
    surfaces = aero.surfaces if aero is not None else []
    segments = aero.body_segments if aero is not None else []
    n, J = t.size, len(model.joint_names)
    order = [driver.joint_names.index(j) for j in model.joint_names]
    out = {"torque": np.empty((n, J)), "parts": {k: np.empty((n, J)) for k in TORQUE_PARTS},
           "surface_force": np.empty((len(surfaces), n, 3)),
           "surface_moment": np.empty((len(surfaces), n, 3)),
           "segment_force": np.empty((len(segments), n, 3)),
           "hinge": np.empty((n, len(model.wings))), "body_position": np.empty((n, 3)),
           "aero_power": {k: np.zeros(n) for k in POWER_COMPONENTS},
           "aero_force": {k: np.zeros((n, 3)) for k in FORCE_COMPONENTS},
           "own_vertical_force": np.zeros(n), "induced_vertical_force": np.zeros(n),
           "surface_vertical_force": np.zeros((len(surfaces), n))}
    root = plant.GetBodyByName(model.description.root)
    nd = len(driver.joint_names)
    for k in range(n):
        root_ctx.SetTime(t[k])
        plant.SetPositionsAndVelocities(pctx, states[k])
        if aero_states is not None:
            aero.GetMyMutableContextFromRoot(root_ctx).SetContinuousState(aero_states[k])
        out["torque"][k] = np.asarray(driver.get_joint_torques_output_port().Eval(dctx))[order]
        parts = np.asarray(driver.get_joint_torque_components_output_port().Eval(dctx))
        for i, p in enumerate(TORQUE_PARTS):
            out["parts"][p][k] = parts[i * nd:(i + 1) * nd][order]
        forces = aero.get_spatial_forces_output_port().Eval(actx) if aero is not None else []
        if aero is not None:
            pw = aero.get_power_components_output_port().Eval(actx)
            for i, c in enumerate(POWER_COMPONENTS):
                out["aero_power"][c][k] = pw[i]
            out["own_vertical_force"][k], out["induced_vertical_force"][k] = (
                aero.get_vertical_force_output_port().Eval(actx))
            fc = aero.get_force_components_output_port().Eval(actx)
            for i, c in enumerate(FORCE_COMPONENTS):
                out["aero_force"][c][k] = fc[3 * i:3 * i + 3]
            out["surface_vertical_force"][:, k] = (
                aero.get_surface_vertical_forces_output_port().Eval(actx))
        wrenches = {}
        for i, s in enumerate(surfaces):
            F = forces[i].F_Bq_W
            out["surface_force"][i, k], out["surface_moment"][i, k] = F.translational(), F.rotational()
            wrenches[s.name] = (F.rotational(), F.translational())
        for i in range(len(segments)):
            out["segment_force"][i, k] = forces[len(surfaces) + i].F_Bq_W.translational()
        out["hinge"][k] = list(wing_hinge_powers(plant, pctx, model, wrenches).values())
        out["body_position"][k] = plant.EvalBodyPoseInWorld(pctx, root).translation()
    return out


def prescribed_states(plant, model, source, t, base_state=None):
    q, v, _ = source.evaluate(t)
    nq = plant.num_positions()
    x0 = (np.array(base_state) if base_state is not None
          else np.concatenate([plant.GetDefaultPositions(), np.zeros(plant.num_velocities())]))
    states = np.tile(x0, (t.size, 1))
    for i, name in enumerate(source.joint_names):
        if not plant.HasJointNamed(name):
            continue
        j = plant.GetJointByName(name)
        states[:, j.position_start()] = q[:, i]
        states[:, nq + j.velocity_start()] = v[:, i]
    return states


#: How :func:`diagram_series` integrates the body free (not scipy's methods of the batch
#: path, :data:`flight_systems.wingbeat.pipeline.FREE_INTEGRATORS`).
FREE_BODY_ROUTES = ("free_coordinates", "simulator")


def diagram_series(model: Model, source, condition, body: str, t, frequency,
                   accuracy: float, vertical_force=None,
                   free_integrator: str = "free_coordinates") -> dict:
    """The Diagram's series at the sample times ``t`` [s] (module docstring of
    :mod:`flight_systems.wingbeat.pipeline`). With the body free, ``free_integrator`` says
    how the plant states (and a Wagner lag's) at ``t`` are found before the Diagram's
    outputs are evaluated along them: "free_coordinates" (default) integrates the free
    coordinates alone on the Diagram's plant, the prescribed joints following the source
    exactly, with the lag's states from the Diagram's own start
    (:func:`~flight_systems.dynamics.free_flight.integrate_free_aerodynamic_states`:
    the driver's equations, no tracking error); "simulator" integrates the whole Diagram
    state with Drake's Simulator (RK5, target accuracy ``accuracy``), as before; the two
    agree to the integrators' accuracy (tests/wingbeat/test_pipeline.py, test_paths.py)."""
    from pydrake.math import RigidTransform
    from pydrake.multibody.math import SpatialVelocity
    from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator

    from ..util.limits import Deadline, simulation_deadline, watch_simulator

    if free_integrator not in FREE_BODY_ROUTES:
        raise ValueError(f"free_integrator = {free_integrator!r} is not allowed: choose one "
                         f"of {', '.join(FREE_BODY_ROUTES)}")
    wd = build_diagram(model, source, condition, body=body, vertical_force=vertical_force,
                       lag_times=t)
    lagged = (wd.aerodynamics is not None
              and wd.aerodynamics.settings.circulation_lag is not None)
    if body == "held" and not lagged:
        ctx = wd.diagram.CreateDefaultContext()
        states = prescribed_states(wd.plant, model, source, t)
        extra, aero_states = {}, None
    else:
        ctx = None
    free_start = None   # the free orbit's own periodic lag start, when the lag asks for one
    settle = (body != "held" and lagged
              and wd.aerodynamics.settings.circulation_lag.start == "periodic")
    if ctx is None and body != "held" and (free_integrator == "free_coordinates" or settle):
        from ..dynamics.free_flight import integrate_free_aerodynamic_states

        plant = wd.plant
        pctx = plant.CreateDefaultContext()
        root = plant.GetBodyByName(model.description.root)
        plant.SetFreeBodyPose(pctx, root, RigidTransform(condition.X_WB().rotation(),
                                                         np.zeros(3)))
        plant.SetFreeBodySpatialVelocity(pctx, root, SpatialVelocity(
            condition.angular_velocity_W, condition.flight_velocity))
        twist = bool(model.twist_channels) and source.twist_count == model.twist_channels
        aero = wd.aerodynamics
        lag = aero.settings.circulation_lag if lagged else None

        def fast(times, lag_start):
            return integrate_free_aerodynamic_states(
                plant, source, model.joint_names, times,
                surfaces=aero.surfaces if aero is not None else [],
                segments=aero.body_segments if aero is not None else [],
                settings=aero.settings if aero is not None else None, root=root,
                accuracy=accuracy, x0=plant.GetPositionsAndVelocities(pctx),
                twist=source.twist if twist else None, vertical_force=vertical_force,
                # its progress every PROGRESS_SECONDS (this module's name: a test shortens it)
                deadline=Deadline(simulation_deadline().seconds, "time_budget",
                                  progress_every=PROGRESS_SECONDS),
                what=f"the {body} body's wingbeat of {model.name!r}", lag_state=lag_start)

        # a lag starts where the Diagram's own state does (build_diagram: rest or the held
        # body's periodic state) and, periodic, settles at the free orbit's own
        lag0 = (aero.GetMyContextFromRoot(wd.diagram.CreateDefaultContext())
                .get_continuous_state_vector().CopyToVector()
                .reshape(-1, lag.states_per_element) if lagged else None)
        if settle:
            def one(span, start):
                r = fast(span, start)
                return r["lag_states"][-1], r["distances"][-1], r

            run, free_start, _ = settle_free_lag(
                lag, one, lag0, t, accuracy, f"the {body} body's wingbeat of {model.name!r}")
            run = {**run, "states": run["states"][:-1], "lag_states": run["lag_states"][:-1]}
        else:
            run = fast(t, lag0)
        if free_integrator == "free_coordinates":
            states = run["states"]
            aero_states = (None if run["lag_states"] is None
                           else [x.ravel() for x in run["lag_states"]])
            extra = {"rhs_evaluations": run["rhs_evaluations"]}
            if run["lag_states"] is not None:
                extra["lag_states"] = run["lag_states"]
            if aero is not None and run["unconverged_wake"] is not None:
                aero.unconverged_wake = run["unconverged_wake"]
            ctx = wd.diagram.CreateDefaultContext()
    if ctx is None:   # Drake's Simulator on the whole Diagram
        sim = Simulator(wd.diagram)
        ctx = sim.get_mutable_context()
        plant = wd.plant
        pctx = plant.GetMyMutableContextFromRoot(ctx)
        if free_start is not None:
            wd.aerodynamics.GetMyMutableContextFromRoot(ctx).SetContinuousState(
                free_start.ravel())
        if body != "held":   # the free body's initial pose and velocity
            root = plant.GetBodyByName(model.description.root)
            plant.SetFreeBodyPose(pctx, root, RigidTransform(condition.X_WB().rotation(),
                                                             np.zeros(3)))
            plant.SetFreeBodySpatialVelocity(pctx, root, SpatialVelocity(
                condition.angular_velocity_W, condition.flight_velocity))
        x0 = prescribed_states(plant, model, source, t[:1],
                                plant.GetPositionsAndVelocities(pctx))[0]
        plant.SetPositionsAndVelocities(pctx, x0)
        ResetIntegratorFromFlags(sim, "runge_kutta5", 0.01 / frequency)
        sim.get_mutable_integrator().set_target_accuracy(accuracy)
        # the state at each sample time, integrated (the logger is not used for sampling)
        states = np.empty((t.size, x0.size))
        sim.Initialize()
        watch_simulator(sim, f"the {body} body's wingbeat of {model.name!r}")
        aero_states = [] if lagged else None
        for k, tk in enumerate(t):
            sim.AdvanceTo(tk)
            states[k] = plant.GetPositionsAndVelocities(pctx)
            if lagged:
                aero_states.append(wd.aerodynamics.GetMyContextFromRoot(ctx)
                                   .get_continuous_state_vector().CopyToVector())
        extra = {"integrator_steps": sim.get_integrator().get_num_steps_taken()}
        ctx = wd.diagram.CreateDefaultContext()
    q, v, a = source.evaluate(t)
    cols = [source.joint_names.index(j) for j in model.joint_names]
    out = replay(model, wd, ctx, t, states, aero_states)
    nq = wd.plant.num_positions()
    qi, vi = joint_indices(wd.plant, model.joint_names)
    out.update(q=states[:, qi], v=states[:, nq:][:, vi], a=a[:, cols], extra=extra)
    out["extra"]["tracking_error_rad"] = float(np.max(np.abs(states[:, qi] - q[:, cols])))
    out["extra"]["state"] = states
    if wd.aerodynamics is not None and wd.aerodynamics.unconverged_wake is not None:
        first, worst, count = wd.aerodynamics.unconverged_wake
        out["extra"]["warnings"] = [
            f"the wake did not converge in wake_iterations = "
            f"{wd.aerodynamics.settings.wake_iterations} at {count} evaluations (first at "
            f"t = {first:.6g} s; largest last change {worst:.3g} m/s); the last iterate was used"]
    return out
