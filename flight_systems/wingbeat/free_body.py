"""One wingbeat of a free body, the root on a chain of chosen free coordinates and the joints
prescribed: the stacked free-coordinate integrator of :func:`flight_systems.wingbeat.trim.trim_wingbeat`
(equations of :func:`flight_systems.wingbeat.paths.free_batch_series`, module docstring of
:mod:`flight_systems.wingbeat.trim`). SI units; angles in rad.
"""

from __future__ import annotations

import numpy as np

from ..aerodynamics.evaluation import evaluate_surfaces
from ..aerodynamics.surfaces import SurfaceMotion
from ..models.model import Model
from ..util.validation import require_positive

#: Free coordinates of the root body: translations along W's axes, rotations about the
#: body's own axes (roll x, pitch nose-up about −y, yaw z), applied in this order.
FREE_COORDINATES = ("x", "y", "z", "yaw", "pitch", "roll")
TRANSLATIONS = ("x", "y", "z")


def add_root_chain(plant, model: Model, instance, free, body_pitch: float) -> list:
    """Put ``model``'s root (already in ``plant``, not finalized) on a chain of the free
    coordinates ``free`` (names of :data:`FREE_COORDINATES`, in chain order) from the world:
    prismatic joints along W's x, y, z, then revolute yaw, pitch (nose-up, about −y) and
    roll, named ``trim_<name>``, joined by massless bodies. Without a free pitch the chain's
    last frame holds the root at ``body_pitch`` [rad]; with it, the pitch joint's angle is
    the body angle. Returns the joints in chain order."""
    from pydrake.multibody.tree import (FixedOffsetFrame, PrismaticJoint, RevoluteJoint,
                                        SpatialInertia)

    from .pipeline import FlightCondition

    root = plant.GetBodyByName(model.description.root)
    parent = plant.world_frame()
    joints = []
    axes = {"x": [1, 0, 0], "y": [0, 1, 0], "z": [0, 0, 1], "yaw": [0, 0, 1],
            "pitch": [0, -1, 0], "roll": [1, 0, 0]}
    X_ref = FlightCondition(body_pitch=body_pitch).X_WB()
    free = tuple(free)
    pitch_free = "pitch" in free
    for k, c in enumerate(free):
        if k == len(free) - 1:   # the root; without a free pitch at the body angle
            child = (root.body_frame() if pitch_free else plant.AddFrame(FixedOffsetFrame(
                "trim_reference", root.body_frame(), X_ref.inverse())))
        else:
            child = plant.AddRigidBody(f"trim_{c}", instance,
                                       SpatialInertia.Zero()).body_frame()
        kind = PrismaticJoint if c in TRANSLATIONS else RevoluteJoint
        joints.append(plant.AddJoint(kind(f"trim_{c}", parent, child, axes[c])))
        parent = child
    return joints


class FreeCycle:
    """One wingbeat of ``model`` with the root on a chain of the chosen free coordinates
    (the others held at the condition's), the joints prescribed by a kinematics document.

    The plant: world → prismatic joints along W's x, y, z → revolute yaw, pitch, roll →
    root, only the free ones (massless connecting bodies), the chain's last frame at the
    condition's attitude. The free coordinates are these joints' positions and rates; their
    equations are :func:`~flight_systems.wingbeat.paths.free_batch_series`'s.
    """

    def __init__(self, model: Model, free=("x", "z", "pitch"), *, accuracy: float = 1e-11):
        from pydrake.multibody.plant import MultibodyPlant
        from pydrake.multibody.tree import MultibodyForces

        free = tuple(free)
        bad = [c for c in free if c not in FREE_COORDINATES]
        if bad or not free or len(set(free)) != len(free):
            raise ValueError(f"free = {','.join(free)!r} is not allowed: give distinct names "
                             f"from {', '.join(FREE_COORDINATES)}")
        self.model, self.accuracy = model, require_positive("accuracy", accuracy)
        self.free = tuple(c for c in FREE_COORDINATES if c in free)   # chain order
        self.length = max(float(s.planform.get("length", 0.0)) if "length" in s.planform
                          else float(np.max(s.planform.get("stations", [0.0])))
                          for s in model.description.surfaces) if model.description.surfaces \
            else 1.0
        self._plants = {}
        self._parts = (MultibodyPlant, MultibodyForces)
        #: the model's :class:`~flight_systems.aerodynamics.terms.WagnerLag`, or None; and
        #: (N_total, k), the Wagner states of one run ((0, 0) without a lag)
        self.lag = (model.aero_settings().circulation_lag if model.description.surfaces
                    else None)
        self.lag_shape = ((0, 0) if self.lag is None else
                          (sum(s.count for s in model.lifting_surfaces()),
                           self.lag.states_per_element))

    def _plant(self, body_pitch: float):
        """The plant for a body angle (built once per angle)."""
        key = round(float(body_pitch), 15)
        if key in self._plants:
            return self._plants[key]
        from ..dynamics.driver import joint_indices

        MultibodyPlant, MultibodyForces = self._parts
        model = self.model
        plant = MultibodyPlant(0.0)
        instance = model.add_to_plant(plant)
        root = plant.GetBodyByName(model.description.root)
        joints = add_root_chain(plant, model, instance, self.free, body_pitch)
        plant.Finalize()
        ctx = plant.CreateDefaultContext()
        names = model.joint_names
        qp, vp = joint_indices(plant, names)
        qf = np.array([j.position_start() for j in joints])
        vf = np.array([j.velocity_start() for j in joints])
        surfaces, segments = model.lifting_surfaces(), model.body_segments()
        bodies = [plant.GetBodyByName(x.body) for x in surfaces + segments]
        out = dict(plant=plant, ctx=ctx, qp=qp, vp=vp, qf=qf, vf=vf, bodies=bodies,
                   surfaces=surfaces, segments=segments, root=root,
                   applied=MultibodyForces(plant), none=MultibodyForces(plant),
                   settings=model.aero_settings() if bodies else None)
        self._plants[key] = out
        return out


    def held_lag_starts(self, sources, frequencies, body_pitch: float, v0s) -> np.ndarray:
        """Wagner states (K, N_total, k) [m²/s] at t = 0 of each run's wingbeat with the
        body held (:func:`~flight_systems.wingbeat.paths.periodic_lag_state`, at the body
        angle and the run's forward speed, its initial x rate): where a run's lag starts
        unless told otherwise."""
        from .paths import periodic_lag_state
        from .pipeline import FlightCondition

        n, x = 200, (self.free.index("x") if "x" in self.free else None)
        v0s = np.asarray(v0s, float).reshape(len(sources), len(self.free))
        return np.array([periodic_lag_state(
            self.model, src, FlightCondition(body_pitch=body_pitch,
                                             speed=0.0 if x is None else float(v[x])),
            np.arange(n) / (n * float(f))) for src, f, v in zip(sources, frequencies, v0s)])

    def integrate(self, sources, frequencies, body_pitch: float, v0s, *,
                  samples: int | None = None, deadline=None, q0s=None,
                  lag0s=None) -> list:
        """One wingbeat of each of K runs at once (stacked, in wingbeat phase τ = f t ∈ [0, 1],
        so that runs of different frequency share the steps): run j has kinematics
        ``sources[j]``, frequency ``frequencies[j]`` and starts with the free coordinates at
        zero (pitch at ``body_pitch``) and rates ``v0s[j]`` (order :attr:`free`). Returns per
        run y0 and y(T) of [q_f, v_f, ∫F_aero dt], and with ``samples`` the free state, joint
        powers, aerodynamic force and root position at that many equally spaced times of [0, T).
        deadline: a :class:`~flight_systems.util.limits.Deadline` checked at every right-hand
        side evaluation (DOP853 has no step cap of its own: an implausible wingbeat can take
        hours); :class:`~flight_systems.util.limits.BudgetExhausted` when it is spent.
        ``q0s`` (optional, one row per run, order :attr:`free`) is added to the start
        positions [m, rad], so that runs of one integration may start at different poses.

        With a Wagner lag (``circulation_lag``) each run also integrates its lag states
        (:meth:`~flight_systems.aerodynamics.terms.WagnerLag.derivatives`, along the free
        body's element velocities) and the distance S = ∫ṡ dt each element travels [semichords],
        starting at ``lag0s`` (one (N_total, k) array per run; None: each run's
        :meth:`held_lag_starts`); each run then also returns "lag0" and "lagT" (N_total, k)
        and the wingbeat's "distance" S (N_total,), from which
        :meth:`~flight_systems.aerodynamics.terms.WagnerLag.periodic_start` gives the
        periodic start.
        """
        from pydrake.multibody.tree import JacobianWrtVariable
        from scipy.integrate import solve_ivp

        from ..dynamics.driver import SplitEquations
        from .paths import generalized_aerodynamic_forces, twist_series

        P = self._plant(body_pitch)
        plant, ctx, qp, vp, qf, vf = (P[k] for k in ("plant", "ctx", "qp", "vp", "qf", "vf"))
        bodies, surfaces, segments, settings = (P[k] for k in ("bodies", "surfaces",
                                                               "segments", "settings"))
        root, applied, none = P["root"], P["applied"], P["none"]
        nv, k = plant.num_velocities(), len(self.free)
        K = len(sources)
        model = self.model
        cols = [[s.joint_names.index(j) for j in model.joint_names] for s in sources]
        split = SplitEquations(vf, vp)
        world = plant.world_frame()
        q, v = plant.GetDefaultPositions().copy(), np.zeros(nv)
        f = np.asarray(frequencies, float)
        lag = self.lag
        N, kl = self.lag_shape
        nl = N * kl + N if lag is not None else 0   # lag states and distances per run
        m = 2 * k + 3 + nl
        nb = len(bodies)

        def set_state(j, tk, y):
            qd, vd, ad = sources[j].evaluate(np.array([tk]))
            q[qp], q[qf] = qd[0, cols[j]], y[:k]
            v[vp], v[vf] = vd[0, cols[j]], y[k:2 * k]
            plant.SetPositions(ctx, q)
            plant.SetVelocities(ctx, v)
            vdot = np.zeros(nv)
            vdot[vp] = ad[0, cols[j]]
            return vdot

        def kinematics(j, tk, vdot):
            """Body motions (as arrays) and Jacobians of run j at its context's state."""
            A = plant.CalcSpatialAccelerationsFromVdot(ctx, vdot)
            rows = np.empty((nb, 18))
            R = np.empty((nb, 3, 3))
            J = np.empty((nb, 6, nv))
            for i, body in enumerate(bodies):
                X = plant.EvalBodyPoseInWorld(ctx, body)
                V = plant.EvalBodySpatialVelocityInWorld(ctx, body)
                Ab = A[int(body.index())]
                R[i] = X.rotation().matrix()
                rows[i] = np.concatenate([X.translation(), V.rotational(), V.translational(),
                                          Ab.rotational(), Ab.translational(), np.zeros(3)])
                J[i] = plant.CalcJacobianSpatialVelocity(
                    ctx, JacobianWrtVariable.kV, body.body_frame(), np.zeros(3), world, world)
            tw, twr = twist_series(model, sources[j], np.array([tk]))
            return R, rows, J, tw[0], twr[0], plant.EvalBodyPoseInWorld(ctx, root).rotation().matrix()

        wake = [None]

        lag_rates = np.zeros((K, nl))

        def aero(states, lag_states=None):
            """Aerodynamic force on the wings and body (K, 3) and generalized forces (K, nv)
            of the K runs from their kinematics ``states`` (with a lag, its states
            (K, N_total, k); their rates and ṡ are left in ``lag_rates``)."""
            if not bodies:
                return np.zeros((K, 3)), np.zeros((K, nv))
            R = np.stack([st[0] for st in states], 1)            # (B, K, 3, 3)
            rows = np.stack([st[1] for st in states], 1)         # (B, K, 18)
            J = np.stack([st[2] for st in states], 1)            # (B, K, 6, nv)
            tw = np.stack([st[3] for st in states])              # (K, channels)
            twr = np.stack([st[4] for st in states])
            motions = []
            for i in range(nb):
                ch = surfaces[i].twist_channel if i < len(surfaces) else None
                zero = np.zeros(K)
                motions.append(SurfaceMotion(
                    R_WB=R[i], p_WBo=rows[i, :, 0:3], w_WB=rows[i, :, 3:6],
                    v_WBo=rows[i, :, 6:9], alpha_WB=rows[i, :, 9:12], a_WBo=rows[i, :, 12:15],
                    twist=tw[:, ch] if ch is not None else zero,
                    twist_rate=twr[:, ch] if ch is not None else zero))
            n = len(surfaces)
            res = evaluate_surfaces(surfaces, motions[:n], settings, body_segments=segments,
                                    body_motions=motions[n:],
                                    root_rotation=np.stack([st[5] for st in states]),
                                    downwash_guess=wake[0], lag_state=lag_states)
            wake[0] = res.downwash   # warm start of the next call (same fixed point)
            if lag is not None:
                lag_rates[:, :N * kl] = lag.derivatives(res.circulation_qs, res.semichord_rate,
                                                        lag_states).reshape(K, N * kl)
                lag_rates[:, N * kl:] = res.semichord_rate
            gen = generalized_aerodynamic_forces(J, res.surface_moment, res.surface_force,
                                                 res.body_force)
            F = res.surface_force.sum(0) + (res.body_force.sum(0) if len(segments) else 0.0)
            return F, gen

        def accelerations(tau, Y):
            """Free accelerations (K, k), aerodynamic forces (K, 3), generalized aerodynamic
            forces (K, nv) and the full v̇ (K, nv) of the K runs at phase τ: one pass over the
            runs for their kinematics, mass matrices and bias terms (b_f without aerodynamics,
            the inverse dynamics at v̇ = 0 under the force elements), then the aerodynamics
            of all runs at once, then M_ff v̇_f = −(b_f − f_aero,f) − M_fp q̈_p."""
            t = tau / f
            vdots, states, Ms, biases = [], [], [], []
            for j in range(K):
                vdot = set_state(j, t[j], Y[j])
                states.append(kinematics(j, t[j], vdot.copy()))
                vdots.append(vdot)
                applied.SetZero()
                plant.CalcForceElementsContribution(ctx, applied)
                biases.append(plant.CalcInverseDynamics(ctx, np.zeros(nv), applied))
                Ms.append(plant.CalcMassMatrix(ctx))
            F, gen = aero(states, None if lag is None
                          else Y[:, 2 * k + 3:2 * k + 3 + N * kl].reshape(K, N, kl))
            acc = np.empty((K, k))
            for j in range(K):
                acc[j] = split.free_accelerations(Ms[j], biases[j], vdots[j], gen[j][vf])
            return acc, F, gen, vdots

        def rhs(tau, y):
            if deadline is not None:
                deadline.check(f"the free-body integration of {model.name!r} (at phase "
                               f"{tau:.3g} of the wingbeat)")
            Y = y.reshape(K, m)
            acc, F, _, _ = accelerations(tau, Y)
            parts = [Y[:, k:2 * k], acc, F] + ([lag_rates] if lag is not None else [])
            return (np.concatenate(parts, axis=1) / f[:, None]).ravel()

        Y0 = np.zeros((K, m))
        if "pitch" in self.free:
            Y0[:, self.free.index("pitch")] = body_pitch
        Y0[:, k:2 * k] = np.asarray(v0s, float).reshape(K, k)
        if q0s is not None:
            Y0[:, :k] += np.asarray(q0s, float).reshape(K, k)
        if lag is not None:
            if lag0s is None:
                lag0s = self.held_lag_starts(sources, f, body_pitch, Y0[:, k:2 * k])
            Y0[:, 2 * k + 3:2 * k + 3 + N * kl] = np.asarray(lag0s, float).reshape(K, N * kl)
        sol = solve_ivp(rhs, (0.0, 1.0), Y0.ravel(), method="DOP853", rtol=self.accuracy,
                        atol=self.accuracy * 1e-3, dense_output=samples is not None)
        if not sol.success:
            raise ValueError(f"the free-body integration of {model.name!r} failed: {sol.message}")
        YT = sol.y[:, -1].reshape(K, m)
        out = [{"y0": Y0[j], "yT": YT[j], "period": 1.0 / f[j], "rhs_evaluations": sol.nfev}
               for j in range(K)]
        if lag is not None:
            a, b = 2 * k + 3, 2 * k + 3 + N * kl
            for j in range(K):
                out[j].update(lag0=Y0[j, a:b].reshape(N, kl), lagT=YT[j, a:b].reshape(N, kl),
                              distance=YT[j, b:].copy())
        if samples is not None:
            tau = np.arange(samples) / samples
            Ys = sol.sol(tau).T.reshape(samples, K, m)
            J = len(model.joint_names)
            power = np.empty((K, samples, J))
            force = np.empty((K, samples, 3))
            root_p = np.empty((K, samples, 3))
            for i in range(samples):
                _, F, gen, vdots = accelerations(tau[i], Ys[i])
                for j in range(K):
                    set_state(j, tau[i] / f[j], Ys[i, j])
                    torque = (plant.CalcInverseDynamics(ctx, vdots[j], none)
                              - plant.CalcGravityGeneralizedForces(ctx) - gen[j])[vp]
                    power[j, i] = torque * v[vp]
                    root_p[j, i] = plant.EvalBodyPoseInWorld(ctx, root).translation()
                force[:, i] = F
            for j in range(K):
                out[j].update(time=tau / f[j], states=Ys[:, j, :2 * k], joint_power=power[j],
                              force=force[j], root_position=root_p[j])
        return out
