"""Wall time per analysed hovering wingbeat: library batch analysis vs. plain numpy vs. Drake.

Run:  python benchmarks/bench_hover.py [--samples 1000] [--repeats 5] [--elements 100]

Times, for one wingbeat of ``load_model("anna_hummingbird")``:

(a) ``flight_systems.hover.analyze_hover(params, samples=n)`` (the library's batch path);
(b) ``plain_numpy_hover`` below: the same equations written directly in vectorised numpy,
    importing none of flight_systems' physics (only the parameter values and the planform's
    blade-element chord/radius arrays are taken from the loaded model);
(c) the Drake Diagram paths ``evaluate_hover_diagram`` and ``simulate_hover`` (run once).

(a) and (b) are best of ``--repeats``; before timing, the two are checked to produce the
same total shoulder power, torques and aerodynamic powers, so the comparison is of equal
work. Target: library batch analysis <= 3x plain numpy.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

from flight_systems.models import load_model

TARGET_RATIO = 3.0
#: Radius of gyration of the wing mass normal to its plane [m] (same constant the model uses).
WING_THICKNESS_GYRATION = 0.5e-3
SPEED_FLOOR = 1e-12


# ------------------------------------------------------------------------------------------
# (b) plain numpy
# ------------------------------------------------------------------------------------------

def _dot(a, b):
    """Row-wise dot product over a last axis of length 3."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def _cross(a, b):
    """Row-wise cross product over a last axis of length 3 (np.cross is slower)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0), axis=-1)


def _axis_rotation(axis, angle):
    """Rotation matrices about a fixed unit axis, angle (n,) -> (n, 3, 3) (Rodrigues)."""
    k = np.asarray(axis, float)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    s = np.sin(angle)[:, None, None]
    c = np.cos(angle)[:, None, None]
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def plain_numpy_hover(params, samples: int = 1000, n_elements: int = 100) -> dict:
    """One hovering wingbeat evaluated with plain numpy (Ingersoll & Lentink 2018 model).

    Returns time, q, v (n, 6), torque and its parts (n, 6), joint power (n, 6), total power
    (n,), aerodynamic powers {profile, rotational, added_mass, induced, induced_applied}
    (n,), forces {lift, drag, rotational, added_mass, induced} (n, 3), own vertical force (n,),
    supplied trace (n,), per-wing vertical force (2, n).
    """
    k = params.kinematics
    wing = params.wing
    aero = params.aero
    coef = aero.coefficients          # ProfileDragSplit: read its split geometry only
    assert k.tip_twist == 0.0 and k.deviation_amplitude == 0.0
    f = k.wingbeat_frequency
    w0 = 2.0 * np.pi * f
    t = np.arange(samples) / samples / f

    # --- kinematics: harmonic stroke, no deviation, SmoothedSquare pitch -------------------
    Phi = k.stroke_amplitude
    c1, s1 = np.cos(w0 * t), np.sin(w0 * t)
    phi, dphi, ddphi = -Phi * c1, Phi * w0 * s1, Phi * w0 * w0 * c1
    gam = dgam = ddgam = np.zeros_like(t)
    mean = 0.5 * (k.aoa_downstroke + np.pi - k.aoa_upstroke)
    amp = 0.5 * (k.aoa_downstroke - (np.pi - k.aoa_upstroke))
    C = k.pitch_sharpness
    psi = w0 * t + k.pitch_phase
    sp, cp = np.sin(psi), np.cos(psi)
    th = np.tanh(C * sp)
    sech2 = 1.0 - th * th
    g = amp / np.tanh(C)
    eta = mean + g * th
    deta = g * C * sech2 * cp * w0
    ddeta = g * C * w0 * w0 * sech2 * (-2.0 * C * th * cp * cp - sp)
    q1 = np.stack([phi, gam, eta], axis=1)
    v1 = np.stack([dphi, dgam, deta], axis=1)
    a1 = np.stack([ddphi, ddgam, ddeta], axis=1)

    # --- blade elements -----------------------------------------------------------------
    el = wing.planform.elements(n_elements)
    radius, chord_len, width = el.radius, el.chord, el.width
    rho = aero.air_density
    C_r = np.pi * (0.75 - wing.rotation_axis)
    split = coef.induced_power_factor * (coef.r2 / coef.r3) ** 3 * np.sqrt(
        coef.wing_area / (2.0 * coef.disk_area))

    # --- wing inertia about the shoulder, wing frame ------------------------------------
    m_w = wing.mass
    I_pitch = m_w * (wing.pitch_radius_of_gyration * wing.planform.area / wing.planform.length) ** 2
    I_sh = np.diag([wing.moment_of_inertia, I_pitch,
                    wing.moment_of_inertia + I_pitch - 2.0 * m_w * WING_THICKNESS_GYRATION ** 2])
    grav = np.array([0.0, 0.0, -params.gravity]) * m_w

    axes_of = {"right": ((0, 0, 1), (-1, 0, 0), (0, -1, 0)),
               "left": ((0, 0, -1), (1, 0, 0), (0, -1, 0))}
    span_sign = {"right": -1.0, "left": 1.0}
    sides = params.wing_sides

    per_wing = []
    for side in sides:
        R = np.broadcast_to(np.eye(3), (samples, 3, 3))
        w = np.zeros((samples, 3))
        al = np.zeros((samples, 3))
        joint_axes = []
        for j, ax in enumerate(axes_of[side]):
            a_W = R @ np.asarray(ax, float)                      # (n, 3)
            joint_axes.append(a_W)
            al = al + a1[:, j, None] * a_W + _cross(w, v1[:, j, None] * a_W)
            w = w + v1[:, j, None] * a_W
            R = R @ _axis_rotation(ax, q1[:, j])
        chord = R[:, None, :, 0]                                 # x: chord, to the LE
        normal = R[:, None, :, 2]                                # z: normal
        span_u = _cross(normal, chord)                           # n x c, (n, 1, 3)
        r = span_sign[side] * radius[None, :, None] * R[:, None, :, 1]   # (n, N, 3)
        wb, alb = w[:, None, :], al[:, None, :]
        u = _cross(wb, r)
        acc = _cross(alb, r) + _cross(wb, u)
        omega = -_dot(wb, span_u)                                # (n, 1)
        per_wing.append(dict(R=R, w=w, al=al, axes=joint_axes, chord=chord, normal=normal,
                             span=span_u, r=r, u=u, acc=acc, omega=omega))

    # --- blade-element loads, wing by wing (elements along axis 1) ----------------------
    rho_c2dr = rho * chord_len ** 2 * width
    cdr = chord_len * width
    P_ind = None
    loads = []
    for d in per_wing:
        u, acc, span, chord, normal, omega = (d[k] for k in ("u", "acc", "span", "chord",
                                                             "normal", "omega"))
        u = u - _dot(u, span)[..., None] * span
        a_sec = acc - _dot(acc, span)[..., None] * span
        speed = np.sqrt(_dot(u, u))
        accel = np.sqrt(_dot(a_sec, a_sec))
        moving = speed > SPEED_FLOOR
        inv_s = np.where(moving, 1.0 / np.where(moving, speed, 1.0), 0.0)
        inv_a = np.where(accel > 0, 1.0 / np.where(accel > 0, accel, 1.0), 0.0)
        u_hat = np.where(moving[..., None], u * inv_s[..., None], a_sec * inv_a[..., None])
        sin_a = -_dot(u_hat, normal)
        cos_a = _dot(u_hat, chord)
        alpha = np.arctan2(sin_a, cos_a)
        C_L = 1.6 * np.sin(2.0 * alpha)
        C_D = np.maximum(1.135 - 1.05 * np.cos(2.0 * alpha) - split * np.abs(C_L) ** 1.5, 0.0)
        qdyn = 0.5 * rho * cdr * speed ** 2
        F_lift = (qdyn * C_L)[..., None] * _cross(u_hat, span)
        F_drag = -(qdyn * C_D)[..., None] * u_hat
        F_rot = (C_r * rho_c2dr * speed * omega)[..., None] * normal
        F_am = (np.pi / 4.0 * rho_c2dr * (_dot(u_hat, acc) * sin_a + speed * omega * cos_a)
                )[..., None] * normal
        loads.append(dict(u=u, speed=speed, lift=F_lift, drag=F_drag, rotational=F_rot,
                          added_mass=F_am, wing=F_lift + F_drag + F_rot + F_am))
    surf_vertical = np.stack([L["wing"][..., 2].sum(axis=1) for L in loads])
    own_vertical = surf_vertical.sum(axis=0)

    # --- induced power from the A9b trace, applied as induced drag on all elements ------
    phase = np.mod(t * f, 1.0)
    chi = aero.upstroke_force_fraction
    trace = 4.0 * params.weight * s1 ** 2 * np.where(phase < 0.5, 1.0 - chi, chi)
    P_ind = (aero.spatial_cost_factor * np.sqrt(1.0 / (2.0 * rho * aero.disk_area))
             * np.abs(trace) ** 1.5)
    cube = np.maximum(sum((cdr * L["speed"] ** 3).sum(axis=1) for L in loads),
                      len(sides) * cdr.sum() * aero.induced_drag_speed_floor ** 3)
    kI = np.where(cube > 0, P_ind / np.where(cube > 0, cube, 1.0), 0.0)
    for L in loads:
        L["induced"] = -(kI[:, None] * cdr * L["speed"])[..., None] * L["u"]

    def power(key):
        return -sum(_dot(L["u"], L[key]).sum(axis=1) for L in loads)

    aero_power = {"profile": power("drag"), "rotational": power("rotational"),
                  "added_mass": power("added_mass"), "induced": P_ind,
                  "induced_applied": power("induced")}
    aero_force = {k: sum(L[k].sum(axis=1) for L in loads)
                  for k in ("lift", "drag", "rotational", "added_mass", "induced")}

    # --- shoulder torques: inertial (Euler's equations), gravity, aerodynamic -----------
    parts = {p: np.zeros((samples, 3 * len(sides))) for p in ("inertial", "gravity", "aerodynamic")}
    for i, (side, d, L) in enumerate(zip(sides, per_wing, loads)):
        M_aero = _cross(d["r"], L["wing"] + L["induced"]).sum(axis=1)
        R, w, al = d["R"], d["w"], d["al"]
        I_W = R @ I_sh @ np.swapaxes(R, 1, 2)
        M_in = np.einsum("nij,nj->ni", I_W, al) + _cross(w, np.einsum("nij,nj->ni", I_W, w))
        p_com = R @ np.array([0.0, span_sign[side] * wing.r1_mass * wing.length, 0.0])
        M_g = _cross(p_com, np.broadcast_to(grav, p_com.shape))
        for j in range(3):
            ax = d["axes"][j]
            parts["inertial"][:, 3 * i + j] = _dot(ax, M_in)
            parts["gravity"][:, 3 * i + j] = -_dot(ax, M_g)
            parts["aerodynamic"][:, 3 * i + j] = -_dot(ax, M_aero)
    q = np.tile(q1, (1, len(sides)))
    v = np.tile(v1, (1, len(sides)))
    torque = parts["inertial"] + parts["gravity"] + parts["aerodynamic"]
    joint_power = torque * v
    return dict(time=t, q=q, v=v, torque=torque, torque_parts=parts, joint_power=joint_power,
                total_power=joint_power.sum(axis=1), aero_power=aero_power,
                aero_force=aero_force, own_vertical_force=own_vertical, vertical_force=trace,
                surface_vertical_force=surf_vertical)


# ------------------------------------------------------------------------------------------

def best_of(fn, repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def rel_diff(a, b) -> float:
    """max |a − b| / max |b| over the wingbeat."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = np.max(np.abs(b))
    return float(np.max(np.abs(a - b)) / scale) if scale > 0 else float(np.max(np.abs(a - b)))


def compare(lib, ref: dict) -> dict:
    out = {"total_power": rel_diff(lib.total_power, ref["total_power"]),
           "torque": rel_diff(lib.torque, ref["torque"]),
           "own_vertical_force": rel_diff(lib.own_vertical_force, ref["own_vertical_force"])}
    for key in ("profile", "rotational", "induced", "induced_applied"):
        out[f"aero_power[{key}]"] = rel_diff(lib.aero_power[key], ref["aero_power"][key])
    out["aero_power[added_mass]"] = rel_diff(
        lib.aero_power["added_mass"], ref["aero_power"]["added_mass"])
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--samples", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--elements", type=int, default=100, help="blade elements per wing")
    ap.add_argument("--no-drake", action="store_true", help="skip the Diagram paths (c)")
    args = ap.parse_args(argv)

    from flight_systems.hover import analyze_hover, evaluate_hover_diagram, simulate_hover

    params = load_model("anna_hummingbird")
    if params.aero.blade_elements_per_wing != args.elements:
        params = params.replace(aero=dataclasses.replace(
            params.aero, blade_elements_per_wing=args.elements))
    n, N = args.samples, args.elements
    print(f"model {params.name}: {n} samples/wingbeat, {N} blade elements/wing, "
          f"best of {args.repeats}")

    lib = analyze_hover(params, samples=n)                 # warm-up + agreement check
    ref = plain_numpy_hover(params, n, N)
    diffs = compare(lib, ref)
    print("agreement, (a) vs (b), max|a-b| / max|b| over the wingbeat:")
    for k, d in diffs.items():
        print(f"  {k:28s} {d:.2e}")
    agree = diffs["total_power"] < 1e-9
    print(f"  total power agrees to 1e-9: {'yes' if agree else 'NO'}")

    t_a = best_of(lambda: analyze_hover(params, samples=n), args.repeats)
    t_b = best_of(lambda: plain_numpy_hover(params, n, N), args.repeats)
    print()
    print(f"(a) analyze_hover (library batch)      {t_a * 1e3:9.1f} ms / wingbeat")
    print(f"(b) plain numpy                        {t_b * 1e3:9.1f} ms / wingbeat")
    ratio = t_a / t_b
    print(f"    ratio (a)/(b) = {ratio:.2f}")
    if not args.no_drake:
        t0 = time.perf_counter()
        diag = evaluate_hover_diagram(params, samples=n)
        t_d = time.perf_counter() - t0
        t0 = time.perf_counter()
        sim = simulate_hover(params, samples=n)
        t_s = time.perf_counter() - t0
        print(f"(c) evaluate_hover_diagram (Drake)     {t_d * 1e3:9.1f} ms / wingbeat"
              f"   (c)/(b) = {t_d / t_b:.0f}")
        print(f"(c) simulate_hover (Drake Simulator)   {t_s * 1e3:9.1f} ms / wingbeat"
              f"   (c)/(b) = {t_s / t_b:.0f}")
        print(f"    Diagram vs plain numpy, total power: replay {rel_diff(diag.total_power, ref['total_power']):.1e},"
              f" simulated {rel_diff(sim.total_power, ref['total_power']):.1e}")
    print()
    met = ratio <= TARGET_RATIO
    print(f"target: library batch analysis <= {TARGET_RATIO:g}x plain numpy: "
          f"{'MET' if met else 'NOT MET'} ({ratio:.2f}x)")
    return 0 if (met and agree) else 1


if __name__ == "__main__":
    raise SystemExit(main())
