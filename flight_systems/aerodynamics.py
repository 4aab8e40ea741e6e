"""Blade-element aerodynamics of rigid lifting surfaces, as a pure evaluation and a Drake system.

A :class:`LiftingSurface` is a set of blade elements fixed to one plant body (a whole
hummingbird wing, or a bat's armwing or handwing). :func:`evaluate_surfaces` turns the
bodies' motion into element loads with :mod:`flight_systems.bladeelement`, adds the
actuator-disk induced power (Ingersoll & Lentink 2018, Eqn A5b) and the induced drag that
carries it, and sums each surface's loads into one spatial force about its body origin.
:class:`BladeElementAerodynamics` wraps that for a Diagram; the batch analysis calls
:func:`evaluate_surfaces` directly on whole time series, so both give the same numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialAcceleration, SpatialForce, SpatialVelocity
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from .bladeelement import cross, dot, element_loads, induced_drag, induced_power
from .coefficients import CoefficientModel
from .planform import BladeElements
from .validation import require_nonnegative, require_positive

#: Names of the entries of the ``force_components`` output, each a 3-vector in W [N].
FORCE_COMPONENTS = ("lift", "drag", "rotational", "added_mass", "induced")
#: Names of the entries of the ``power_components`` output [W].
POWER_COMPONENTS = ("profile", "rotational", "added_mass", "induced", "induced_applied")


@dataclass(frozen=True)
class LiftingSurface:
    """Blade elements rigidly attached to one plant body B.

    body: name of the plant body
    p_BoE_B: element reference points (on the pitch axis) in B, shape (N, 3) [m]
    chord_B, normal_B: unit chord (to the leading edge) and normal in B, shape (3,)
    chord_length, width: element chord c and width Δr, shape (N,) [m]
    twist_scale: factor on the twist channel for each element (r/R for linear twist), (N,)
    twist_channel: index into the ``wing_twist`` input, or None for a rigid surface
    coefficients: this surface's C_L, C_D model (e.g. a cambered armwing); None uses the
        settings' model
    """

    name: str
    body: str
    p_BoE_B: np.ndarray
    chord_B: np.ndarray
    normal_B: np.ndarray
    chord_length: np.ndarray
    width: np.ndarray
    twist_scale: np.ndarray
    twist_channel: int | None = None
    coefficients: CoefficientModel | None = None

    @property
    def count(self) -> int:
        return int(self.chord_length.size)


def wing_surface(name: str, body: str, elements: BladeElements, span_B,
                 chord_B=(1.0, 0.0, 0.0), normal_B=(0.0, 0.0, 1.0),
                 twist_channel: int | None = None) -> LiftingSurface:
    """A wing whose elements lie along the unit span ``span_B`` from the body origin."""
    span_B = np.asarray(span_B, dtype=float)
    return LiftingSurface(
        name=name, body=body, p_BoE_B=elements.radius[:, None] * span_B[None, :],
        chord_B=np.asarray(chord_B, float), normal_B=np.asarray(normal_B, float),
        chord_length=elements.chord.copy(), width=elements.width.copy(),
        twist_scale=elements.radius / elements.length, twist_channel=twist_channel)


@dataclass(frozen=True)
class AeroSettings:
    """Air and model constants for :func:`evaluate_surfaces`.

    coefficients: C_L(α), C_D(α); air_density: ρ [kg/m³]
    rotational_coefficient: C_r [-]; disk_area: A of all wings together [m²]
    spatial_cost_factor: κσ [-]; induced_drag_speed_floor: u_f [m/s]
    vertical_W: unit "up" vector in W (against gravity)
    freestream_W: velocity of the air in W [m/s] (zero: still air; −U x̂ is flight at U
        along x through still air, as in a wind tunnel)
    """

    coefficients: CoefficientModel
    air_density: float
    rotational_coefficient: float
    disk_area: float
    spatial_cost_factor: float
    induced_drag_speed_floor: float = 0.1
    vertical_W: tuple = (0.0, 0.0, 1.0)
    freestream_W: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        require_positive("air_density", self.air_density, "kg/m^3")
        require_positive("disk_area", self.disk_area, "m^2")
        require_positive("spatial_cost_factor", self.spatial_cost_factor)
        require_nonnegative("induced_drag_speed_floor", self.induced_drag_speed_floor, "m/s")


@dataclass
class SurfaceMotion:
    """Motion of a surface's body, arrays with leading shape (...,) (e.g. time).

    R_WB: (..., 3, 3); p_WBo: (..., 3); w_WB, v_WBo: (..., 3); alpha_WB, a_WBo: (..., 3)
    twist, twist_rate: tip twist θ_t and θ̇_t of the surface's channel, (...,)
    """

    R_WB: np.ndarray
    p_WBo: np.ndarray
    w_WB: np.ndarray
    v_WBo: np.ndarray
    alpha_WB: np.ndarray
    a_WBo: np.ndarray
    twist: np.ndarray
    twist_rate: np.ndarray


@dataclass
class AeroResult:
    """Loads of all surfaces. Forces in W [N], moments about each body origin in W [N m].

    forces: {component: (..., 3)} summed over surfaces (FORCE_COMPONENTS)
    powers: {component: (...,)} [W] (POWER_COMPONENTS)
    own_vertical_force: vertical force of the wings without induced drag (...,) [N]
    vertical_force: the force used for induced power (...,) [N]
    surface_force, surface_moment: per-surface resultant, (n_surfaces, ..., 3)
    surface_vertical_force: per surface, (n_surfaces, ...)
    element_forces: total force on every element (..., N_total, 3)
    element_points: p_WE of every element (..., N_total, 3)
    alpha: signed angle of attack of every element (..., N_total) [rad]
    """

    forces: dict
    powers: dict
    own_vertical_force: np.ndarray
    vertical_force: np.ndarray
    surface_force: np.ndarray
    surface_moment: np.ndarray
    surface_vertical_force: np.ndarray
    element_forces: np.ndarray
    element_points: np.ndarray
    alpha: np.ndarray


@dataclass(frozen=True)
class SurfaceCoefficients(CoefficientModel):
    """Each surface's own coefficient model on its slice of the elements (last axis)."""

    models: tuple
    counts: tuple

    def _apply(self, name, alpha):
        out, start = [], 0
        for m, n in zip(self.models, self.counts):
            out.append(getattr(m, name)(alpha[..., start:start + n]))
            start += n
        return np.concatenate(out, axis=-1)

    def lift(self, alpha):
        return self._apply("lift", alpha)

    def drag(self, alpha):
        return self._apply("drag", alpha)


def _rotate(R, v):
    """R @ v over leading dims; R (..., 3, 3), v (N, 3) or (3,) in B -> (..., N, 3) or (..., 3)."""
    if v.ndim == 1:
        return np.einsum("...ij,j->...i", R, v)
    return np.einsum("...ij,nj->...ni", R, v)


def evaluate_surfaces(surfaces, motions, settings: AeroSettings,
                      supplied_vertical_force=None) -> AeroResult:
    """Blade-element loads on every surface (see module docstring).

    surfaces: list of LiftingSurface; motions: matching list of SurfaceMotion
    supplied_vertical_force: F(t) for induced power [N], (...,); None uses the wings'
        own vertical force (lift, drag, rotational and added-mass parts)
    """
    up = np.asarray(settings.vertical_W, dtype=float)
    kin = []
    for s, m in zip(surfaces, motions):
        r = _rotate(m.R_WB, s.p_BoE_B)                       # p_BoE_W
        w = m.w_WB[..., None, :]
        u = m.v_WBo[..., None, :] + cross(w, r) - np.asarray(settings.freestream_W, float)
        a = (m.a_WBo[..., None, :] + cross(m.alpha_WB[..., None, :], r)
             + cross(w, cross(w, r)))
        c0 = _rotate(m.R_WB, s.chord_B)[..., None, :]
        n0 = _rotate(m.R_WB, s.normal_B)[..., None, :]
        th = m.twist[..., None] * s.twist_scale
        ct, st = np.cos(th)[..., None], np.sin(th)[..., None]
        chord = ct * c0 + st * n0
        normal = ct * n0 - st * c0
        span = cross(normal, chord)
        omega = -dot(w, span) + m.twist_rate[..., None] * s.twist_scale
        kin.append((r, u, a, chord, normal, omega, m.p_WBo[..., None, :] + r))
    cat = [np.concatenate([k[i] for k in kin], axis=-2 if i != 5 else -1) for i in range(7)]
    r_all, u_all, a_all, chord_all, normal_all, omega_all, p_all = cat
    c_len = np.concatenate([s.chord_length for s in surfaces])
    width = np.concatenate([s.width for s in surfaces])
    coefficients = settings.coefficients
    if any(sf.coefficients is not None for sf in surfaces):
        coefficients = SurfaceCoefficients(
            tuple(sf.coefficients or settings.coefficients for sf in surfaces),
            tuple(sf.count for sf in surfaces))
    loads = element_loads(u=u_all, a=a_all, chord=chord_all, normal=normal_all, omega=omega_all,
                          chord_length=c_len, width=width, coefficients=coefficients,
                          air_density=settings.air_density,
                          rotational_coefficient=settings.rotational_coefficient)
    wing_total = loads.total
    own_vertical = np.sum(dot(wing_total, up), axis=-1)
    if supplied_vertical_force is None:
        f_vert = own_vertical
    else:
        f_vert = np.broadcast_to(np.asarray(supplied_vertical_force, float), own_vertical.shape)
    p_ind = induced_power(f_vert, air_density=settings.air_density, disk_area=settings.disk_area,
                          spatial_cost_factor=settings.spatial_cost_factor)
    f_ind = induced_drag(loads, c_len, width, p_ind, settings.induced_drag_speed_floor)
    element_forces = wing_total + f_ind
    forces = {"lift": loads.lift.sum(-2), "drag": loads.drag.sum(-2),
              "rotational": loads.rotational.sum(-2), "added_mass": loads.added_mass.sum(-2),
              "induced": f_ind.sum(-2)}
    powers = {"profile": loads.power(loads.drag), "rotational": loads.power(loads.rotational),
              "added_mass": loads.power(loads.added_mass), "induced": p_ind,
              "induced_applied": loads.power(f_ind)}
    sf, sm, sv = [], [], []
    start = 0
    for s in surfaces:
        sl = slice(start, start + s.count)
        start += s.count
        f = element_forces[..., sl, :]
        sf.append(f.sum(-2))
        sm.append(cross(r_all[..., sl, :], f).sum(-2))
        sv.append(np.sum(dot(wing_total[..., sl, :], up), axis=-1))
    return AeroResult(forces=forces, powers=powers, own_vertical_force=own_vertical,
                      vertical_force=f_vert, surface_force=np.stack(sf),
                      surface_moment=np.stack(sm), surface_vertical_force=np.stack(sv),
                      element_forces=element_forces, element_points=p_all, alpha=loads.alpha)


class BladeElementAerodynamics(LeafSystem):
    """Quasi-steady blade-element aerodynamics for a MultibodyPlant (Drake-shaped ports).

    Input ports:

    - ``body_poses``: list[RigidTransform], the plant's X_WB (``get_body_poses_output_port``)
    - ``body_spatial_velocities``: list[SpatialVelocity] V_WB
    - ``body_spatial_accelerations``: list[SpatialAcceleration] A_WB (for added mass; if
      unconnected, the bodies' accelerations are taken as zero)
    - ``wing_twist``: [θ_t per channel; θ̇_t per channel] [rad, rad/s] (optional, zero)
    - ``vertical_force``: [F] [N], a supplied vertical-force trace for induced power
      (optional; unconnected: the wings' own vertical force)

    Output ports:

    - ``spatial_forces``: list[ExternallyAppliedSpatialForce], one per surface, applied at
      the body origin (p_BoBq_B = 0) with F_Bq_W the resultant of all its element forces;
      connect to ``plant.get_applied_spatial_force_input_port()``
    - ``force_components``: lift, drag, rotational, added_mass, induced, each a 3-vector in
      W summed over surfaces [N] (15 values, order :data:`FORCE_COMPONENTS`)
    - ``power_components``: profile, rotational, added_mass, induced (actuator disk),
      induced_applied [W] (order :data:`POWER_COMPONENTS`)
    - ``vertical_force``: [own vertical force, force used for induced power] [N]
    - ``surface_vertical_forces``: own vertical force of each surface [N]

    All outputs share one cached evaluation per context.
    """

    def __init__(self, plant, surfaces, settings: AeroSettings, twist_channels: int = 0):
        super().__init__()
        if len(surfaces) == 0:
            raise ValueError("surfaces = [] is not allowed: give at least one LiftingSurface")
        self._surfaces = list(surfaces)
        self._settings = settings
        self._body_index = []
        for s in self._surfaces:
            if not plant.HasBodyNamed(s.body):
                raise ValueError(f"lifting surface {s.name!r}: the plant has no body {s.body!r}")
            self._body_index.append(plant.GetBodyByName(s.body).index())
            if s.twist_channel is not None and not 0 <= s.twist_channel < twist_channels:
                raise ValueError(f"lifting surface {s.name!r}: twist_channel {s.twist_channel} "
                                 f"is not allowed with {twist_channels} twist channels")
        self._n_twist = twist_channels
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()]))
        self._velocities = self.DeclareAbstractInputPort(
            "body_spatial_velocities", AbstractValue.Make([SpatialVelocity()]))
        self._accelerations = self.DeclareAbstractInputPort(
            "body_spatial_accelerations", AbstractValue.Make([SpatialAcceleration()]))
        self._twist = self.DeclareVectorInputPort("wing_twist", max(2 * twist_channels, 1))
        self._vertical_in = self.DeclareVectorInputPort("vertical_force", 1)
        self._cache = self.DeclareCacheEntry(
            "blade element loads",
            ValueProducer(allocate=AbstractValue.Make(object()).Clone, calc=self._calc_loads),
            {self.all_input_ports_ticket()})
        self._forces_out = self.DeclareAbstractOutputPort(
            "spatial_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc_spatial_forces, {self._cache.ticket()})
        self._components_out = self.DeclareVectorOutputPort(
            "force_components", 3 * len(FORCE_COMPONENTS),
            lambda c, o: o.SetFromVector(np.concatenate(
                [self._eval(c).forces[k] for k in FORCE_COMPONENTS])), {self._cache.ticket()})
        self._power_out = self.DeclareVectorOutputPort(
            "power_components", len(POWER_COMPONENTS),
            lambda c, o: o.SetFromVector([self._eval(c).powers[k] for k in POWER_COMPONENTS]),
            {self._cache.ticket()})
        self._vertical_out = self.DeclareVectorOutputPort(
            "vertical_force", 2,
            lambda c, o: o.SetFromVector([self._eval(c).own_vertical_force,
                                          self._eval(c).vertical_force]), {self._cache.ticket()})
        self._surface_vertical_out = self.DeclareVectorOutputPort(
            "surface_vertical_forces", len(self._surfaces),
            lambda c, o: o.SetFromVector(self._eval(c).surface_vertical_force),
            {self._cache.ticket()})

    @property
    def surfaces(self):
        return list(self._surfaces)

    @property
    def settings(self) -> AeroSettings:
        return self._settings

    def _eval(self, context) -> AeroResult:
        return self._cache.Eval(context)

    def _calc_loads(self, context, value):
        poses = self._poses.Eval(context)
        vels = self._velocities.Eval(context)
        accs = self._accelerations.Eval(context) if self._accelerations.HasValue(context) else None
        if self._n_twist and self._twist.HasValue(context):
            tw = self._twist.Eval(context)
        else:
            tw = np.zeros(max(2 * self._n_twist, 1))
        motions = []
        for s, bi in zip(self._surfaces, self._body_index):
            X = poses[int(bi)]
            V = vels[int(bi)]
            if accs is not None:
                A = accs[int(bi)]
                alpha, a = A.rotational(), A.translational()
            else:
                alpha, a = np.zeros(3), np.zeros(3)
            ch = s.twist_channel
            motions.append(SurfaceMotion(
                R_WB=X.rotation().matrix(), p_WBo=X.translation(), w_WB=V.rotational(),
                v_WBo=V.translational(), alpha_WB=np.asarray(alpha), a_WBo=np.asarray(a),
                twist=np.asarray(tw[ch] if ch is not None else 0.0),
                twist_rate=np.asarray(tw[self._n_twist + ch] if ch is not None else 0.0)))
        supplied = self._vertical_in.Eval(context)[0] if self._vertical_in.HasValue(context) else None
        value.set_value(evaluate_surfaces(self._surfaces, motions, self._settings, supplied))

    def _calc_spatial_forces(self, context, output):
        res = self._eval(context)
        forces = []
        for k, (s, bi) in enumerate(zip(self._surfaces, self._body_index)):
            f = ExternallyAppliedSpatialForce()
            f.body_index = bi
            f.p_BoBq_B = np.zeros(3)
            f.F_Bq_W = SpatialForce(res.surface_moment[k], res.surface_force[k])
            forces.append(f)
        output.set_value(forces)

    def get_body_poses_input_port(self):
        return self._poses

    def get_body_spatial_velocities_input_port(self):
        return self._velocities

    def get_body_spatial_accelerations_input_port(self):
        return self._accelerations

    def get_wing_twist_input_port(self):
        return self._twist

    def get_vertical_force_input_port(self):
        return self._vertical_in

    def get_spatial_forces_output_port(self):
        return self._forces_out

    def get_force_components_output_port(self):
        return self._components_out

    def get_power_components_output_port(self):
        return self._power_out

    def get_vertical_force_output_port(self):
        return self._vertical_out

    def get_surface_vertical_forces_output_port(self):
        return self._surface_vertical_out
