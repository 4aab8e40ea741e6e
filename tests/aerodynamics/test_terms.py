"""The switchable aerodynamic terms (flight_systems.aerodynamics.terms) against closed forms and
limiting cases: a sudden start gives Wagner's function (Jones's fit) exactly; the lag
scale → 0 recovers the quasi-steady lift; the ODE (a Diagram's state) integrated by scipy
and by Drake equals the batch convolution; a wing pitching at a constant rate gives each
rotational form's closed value; a plate pitching in still air gets the potential-flow
added mass of its mid-chord only with the pitch-axis form; a plate heaving and pitching in
a stream gets Theodorsen's non-circulatory force only with the potential-flow form."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flight_systems.aerodynamics.evaluation import evaluate_surfaces
from flight_systems.aerodynamics.surfaces import AeroSettings, LiftingSurface, SurfaceMotion
from flight_systems.aerodynamics.terms import (ConstantRotationalCoefficient, NoRotationalForce,
                                      SaneDickinson2002, WagnerLag, rotational_model)
from flight_systems.aerodynamics.coefficients import CamberedThinAerofoil
from flight_systems.models.model import Model, load_model

RHO = 1.2
C = np.array([0.02, 0.03, 0.025])
X0 = np.array([0.1, 0.25, 0.6])


def _surface(x0=X0):
    n = C.size
    return LiftingSurface(name="w", body="w", p_BoE_B=np.c_[np.zeros(n), [0.02, 0.05, 0.08],
                                                            np.zeros(n)],
                          chord_B=np.array([1.0, 0, 0]), normal_B=np.array([0, 0, 1.0]),
                          chord_length=C.copy(), width=np.full(n, 0.01),
                          twist_scale=np.zeros(n), rotation_axis=x0)


def _settings(**kw):
    return AeroSettings(coefficients=CamberedThinAerofoil(), air_density=RHO,
                        rotational_coefficient=0.0, disk_area=1.0, induced_model="none", **kw)


def _translation(t, U=3.0, alpha=0.3):
    n = t.size
    v = np.tile([U * np.cos(alpha), 0.0, -U * np.sin(alpha)], (n, 1))
    z = np.zeros((n, 3))
    return SurfaceMotion(R_WB=np.tile(np.eye(3), (n, 1, 1)), p_WBo=z, w_WB=z, v_WBo=v,
                         alpha_WB=z, a_WBo=z, twist=np.zeros(n), twist_rate=np.zeros(n))


def _flapping(t, f=20.0, amp=1.0):
    """A rigid wing stroking about the body z axis, φ = amp sin 2πft, at 0.4 rad pitch."""
    phi = amp * np.sin(2 * np.pi * f * t)
    dphi = amp * 2 * np.pi * f * np.cos(2 * np.pi * f * t)
    ddphi = -(2 * np.pi * f) ** 2 * phi
    p = 0.4
    Rz = np.array([[[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]]
                   for a in phi])
    Ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    R = Rz @ Ry
    z = np.zeros((t.size, 3))
    w = np.c_[z[:, :2], dphi]
    al = np.c_[z[:, :2], ddphi]
    return SurfaceMotion(R_WB=R, p_WBo=z, w_WB=w, v_WBo=z, alpha_WB=al, a_WBo=z,
                         twist=np.zeros(t.size), twist_rate=np.zeros(t.size))


def test_sudden_start_gives_wagner_function():
    U = 3.0
    t = np.linspace(0.0, 0.05, 201)
    lag = WagnerLag()
    qs = evaluate_surfaces([_surface()], [_translation(t, U)], _settings())
    lagged = evaluate_surfaces([_surface()], [_translation(t, U)],
                               _settings(circulation_lag=lag), times=t)
    s = 2 * U * t[:, None] / C[None, :]
    jones = 1 - 0.165 * np.exp(-0.0455 * s) - 0.335 * np.exp(-0.3 * s)
    lift_qs = _lift_elements(t, U)
    np.testing.assert_allclose(qs.forces["lift"], lift_qs.sum(axis=1), rtol=1e-12)
    np.testing.assert_allclose(lagged.forces["lift"], np.einsum("tn,tnk->tk", jones, lift_qs),
                               rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(lag.function(s), jones, rtol=1e-15)
    assert lag.function(0.0) == pytest.approx(0.5)
    # drag, rotational and added-mass forces are not lagged
    assert np.array_equal(lagged.forces["drag"], qs.forces["drag"])


def _lift_elements(t, U):
    """The quasi-steady lift of every element, ½ ρ c U² C_L Δr (û × ŝ), by hand."""
    alpha = 0.3
    cl = CamberedThinAerofoil().lift(alpha)
    u_hat = np.array([np.cos(alpha), 0.0, -np.sin(alpha)])
    span = np.cross([0, 0, 1.0], [1.0, 0, 0])
    mag = 0.5 * RHO * C * U ** 2 * cl * 0.01
    return np.broadcast_to(mag[:, None] * np.cross(u_hat, span)[None, :], (t.size, C.size, 3))


def test_lag_scale_to_zero_recovers_quasi_steady_lift():
    t = np.linspace(0.0, 0.1, 801)
    m = _flapping(t)
    qs = evaluate_surfaces([_surface()], [m], _settings())
    exact = evaluate_surfaces([_surface()], [m], _settings(circulation_lag=WagnerLag(0.0)),
                              times=t)
    np.testing.assert_allclose(exact.forces["lift"], qs.forces["lift"], rtol=1e-13, atol=1e-18)
    errors = []
    for lam in (1e-2, 1e-3):
        r = evaluate_surfaces([_surface()], [m], _settings(circulation_lag=WagnerLag(lam)),
                              times=t)
        late = t > 0.05   # past the start from rest
        errors.append(np.max(np.abs(r.forces["lift"][late] - qs.forces["lift"][late]))
                      / np.max(np.abs(qs.forces["lift"])))
    assert errors[1] < 0.02 and errors[1] < 0.3 * errors[0]   # → 0 with λ
    full = evaluate_surfaces([_surface()], [m], _settings(circulation_lag=WagnerLag()), times=t)
    assert np.max(np.abs(full.forces["lift"] - qs.forces["lift"])) > 0.05 * np.max(
        np.abs(qs.forces["lift"]))   # and the lag itself is not negligible here


def test_batch_convolution_equals_the_integrated_state_equation():
    t = np.linspace(0.0, 0.1, 2001)
    m = _flapping(t)
    lag = WagnerLag()
    batch = evaluate_surfaces([_surface()], [m], _settings(circulation_lag=lag), times=t)
    g, sd = batch.circulation_qs, batch.semichord_rate

    def rhs(tk, y):
        gi = np.array([np.interp(tk, t, g[:, j]) for j in range(C.size)])
        si = np.array([np.interp(tk, t, sd[:, j]) for j in range(C.size)])
        return lag.derivatives(gi, si, y.reshape(C.size, 2)).ravel()

    sol = solve_ivp(rhs, (t[0], t[-1]), np.zeros(2 * C.size), t_eval=t[::50], rtol=1e-10,
                    atol=1e-14, method="DOP853", max_step=t[1] - t[0])
    y_ode = sol.y.T.reshape(-1, C.size, 2)
    np.testing.assert_allclose(batch.lag_states[::50], y_ode, rtol=0,
                               atol=3e-5 * np.max(np.abs(g)))   # second order in the step


def test_wagner_lag_diagram_state_equals_batch_convolution():
    base = load_model("anna_hummingbird")
    d = base.description
    model = Model(replace(d, aerodynamics={**d.aerodynamics, "circulation_lag": "wagner"}))
    from flight_systems.wingbeat.pipeline import simulate
    # the batch convolution is second order in the sample step: 100 samples give 2e-4,
    # 200 give 5e-5 of the peak force (measured), against the Diagram's integrated state
    batch = simulate(model=model, samples=100, method="batch")
    diagram = simulate(model=model, samples=100, method="diagram", accuracy=1e-8)
    quasi = simulate(model="anna_hummingbird", samples=100, method="batch")
    fb, fd, fq = (r.surface_force for r in (batch, diagram, quasi))
    scale = np.max(np.abs(fb))
    assert np.max(np.abs(fd - fb)) < 5e-4 * scale
    assert np.max(np.abs(fq - fb)) > 0.1 * scale    # the lag changes the forces (24 %)
    np.testing.assert_allclose(diagram.torque, batch.torque, rtol=0,
                               atol=5e-4 * np.max(np.abs(batch.torque)))


@pytest.mark.parametrize("model, closed", [
    (SaneDickinson2002(), np.pi * (0.75 - X0)),
    (ConstantRotationalCoefficient(1.55), np.full(3, 1.55)),
    (NoRotationalForce(), np.zeros(3)),
    (None, np.pi * (0.75 - X0)),   # the default: per-element Sane & Dickinson
])
def test_constant_pitch_rate_gives_the_rotational_closed_value(model, closed):
    """A wing translating at U along its chord while pitching at a constant rate Ω about its
    span: F_R = C_rot ρ Ω c² U Δr on each element, whatever α is at that instant."""
    U, Om = 2.0, 15.0
    n = 1
    R = np.eye(3)[None]
    m = SurfaceMotion(R_WB=R, p_WBo=np.zeros((n, 3)), w_WB=np.array([[0.0, -Om, 0.0]]),
                      v_WBo=np.array([[U, 0.0, 0.0]]), alpha_WB=np.zeros((n, 3)),
                      a_WBo=np.zeros((n, 3)), twist=np.zeros(n), twist_rate=np.zeros(n))
    s = _surface()
    s = replace(s, p_BoE_B=s.p_BoE_B * [1, 0, 1])   # elements on the pitch axis (no sweep)
    r = evaluate_surfaces([s], [m], _settings(rotational_model=model))
    # ŝ = n̂ × ĉ = +y, so ω_e = −w·ŝ = Ω; u at each element: U x̂ (on the axis)
    expected = closed * RHO * Om * C ** 2 * U * 0.01
    assert r.forces["rotational"][0, 2] == pytest.approx(expected.sum(), rel=1e-12, abs=1e-15)


def test_added_mass_of_a_plate_pitching_in_still_air():
    """Pure pitch about x̂0 at angular acceleration Ω̇ from rest: the mid-chord point
    accelerates normal to the plate at (x̂0 − ½) c Ω̇ (away from +n̂ for x̂0 > ½), so the
    potential-flow added mass ρπc²/4 per span pushes back with ρπc²/4 (x̂0 − ½) c Ω̇; the
    pitch-axis form gets it, the default form (rate of |u| sin α at the axis) gives 0."""
    dOm = 400.0
    n = 1
    m = SurfaceMotion(R_WB=np.eye(3)[None], p_WBo=np.zeros((n, 3)), w_WB=np.zeros((n, 3)),
                      v_WBo=np.zeros((n, 3)), alpha_WB=np.array([[0.0, -dOm, 0.0]]),
                      a_WBo=np.zeros((n, 3)), twist=np.zeros(n), twist_rate=np.zeros(n))
    s = _surface()
    s = replace(s, p_BoE_B=s.p_BoE_B * [1, 0, 1])
    plain = evaluate_surfaces([s], [m], _settings())
    offset = evaluate_surfaces([s], [m], _settings(added_mass_pitch_axis_offset=True))
    assert np.all(plain.element_forces == 0.0)
    expected = -RHO * np.pi * C ** 2 / 4 * (X0 - 0.5) * C * dOm * 0.01
    np.testing.assert_allclose(offset.element_forces[0, :, 2], expected, rtol=1e-12)


def test_added_mass_of_a_plate_heaving_and_pitching_in_a_stream():
    """Theodorsen's (1935, NACA Report 496, the non-circulatory lift) added mass of a
    thin plate in a stream U: per span, −ρπb² (ḧ + U α̇ − b a α̈) along the normal, with h
    the normal displacement of the pitch axis, b = c/2 and a = 2x̂0 − 1 the axis behind
    mid-chord in semichords, i.e. −ρπc²/4 × (normal acceleration of the mid-chord point
    relative to the air). At α = 0 the plate's acceleration is all normal: Eqn A4f (the
    acceleration along the flow only) drops the ḧ part; the potential-flow form keeps it."""
    U, hdd, w, wd = 5.0, 30.0, 2.0, 150.0    # m/s, m/s², rad/s, rad/s² (nose up: α̇ = w)
    z = np.zeros((1, 3))
    s = _surface()
    s = replace(s, p_BoE_B=s.p_BoE_B * [1, 0, 1])   # every element on the pitch axis line
    # the plate moves leading edge first along +x at U through still air, accelerates
    # along +z (ḧ = −hdd, h down), pitches nose-up (the chord points along +x: about −y)
    m = SurfaceMotion(R_WB=np.eye(3)[None], p_WBo=z, w_WB=np.array([[0.0, -w, 0.0]]),
                      v_WBo=np.array([[U, 0.0, 0.0]]), alpha_WB=np.array([[0.0, -wd, 0.0]]),
                      a_WBo=np.array([[0.0, 0.0, hdd]]), twist=np.zeros(1),
                      twist_rate=np.zeros(1))
    full = evaluate_surfaces([s], [m], _settings(added_mass_normal_acceleration=True,
                                                 added_mass_pitch_axis_offset=True))
    b, a = C / 2, 2 * X0 - 1
    expected = RHO * np.pi * b ** 2 * (-hdd + U * w - b * a * wd) * 0.01   # per element
    np.testing.assert_allclose(full.forces["added_mass"][0, 2], expected.sum(), rtol=1e-12)
    plain = evaluate_surfaces([s], [m], _settings())
    # Eqn A4f keeps only U α̇ here (u ∥ +x̂, a ⊥ u): the ḧ and α̈ parts are missing
    np.testing.assert_allclose(plain.forces["added_mass"][0, 2],
                               (RHO * np.pi * b ** 2 * U * w * 0.01).sum(), rtol=1e-12)


def test_rotational_model_names_and_bad_values():
    assert isinstance(rotational_model("sane_dickinson_2002"), SaneDickinson2002)
    assert rotational_model("constant", 1.2).coefficient == 1.2
    with pytest.raises(ValueError, match="rotational_model = 'magnus'"):
        rotational_model("magnus")
    with pytest.raises(ValueError, match="rotational_coefficient"):
        rotational_model("constant")
    with pytest.raises(ValueError, match="wagner_scale = -1"):
        WagnerLag(-1)
    with pytest.raises(ValueError, match="times"):
        evaluate_surfaces([_surface()], [_translation(np.arange(3.0))],
                          _settings(circulation_lag=WagnerLag()))
    with pytest.raises(ValueError, match="pitch_axis"):
        SaneDickinson2002().coefficients([1.5])


def test_model_file_switches_terms_and_names_bad_keys():
    d = load_model("anna_hummingbird").description
    a = d.aerodynamics
    src = {"unit": "-", "source": "test value"}
    m = Model(replace(d, aerodynamics={**a, "rotational_model": "constant",
                                       "rotational_coefficient": {"value": 1.1, **src},
                                       "added_mass": "pitch_axis",
                                       "circulation_lag": "wagner",
                                       "wagner_scale": {"value": 0.5, **src}}))
    st = m.aero_settings()
    assert st.rotational_model == ConstantRotationalCoefficient(1.1)
    assert st.added_mass_pitch_axis_offset and st.circulation_lag == WagnerLag(0.5)
    default = load_model("anna_hummingbird").aero_settings()
    assert default.rotational_model is None and default.circulation_lag is None
    assert not default.added_mass_pitch_axis_offset
    assert not default.added_mass_normal_acceleration
    pf = Model(replace(d, aerodynamics={**a, "added_mass": "potential_flow"})).aero_settings()
    assert pf.added_mass_pitch_axis_offset and pf.added_mass_normal_acceleration
    ll = {**a, "induced": "lifting_line", "lifting_line_form": "weissinger"}
    assert Model(replace(d, aerodynamics=ll)).aero_settings().lifting_line_form == "weissinger"
    assert default.lifting_line_form == "prandtl"
    with pytest.raises(ValueError, match="lifting_line_form = 'horseshoe' is not allowed"):
        Model(replace(d, aerodynamics={**ll, "lifting_line_form": "horseshoe"})).aero_settings()
    for bad, match in ((dict(lifting_line_form="weissinger"), "lifting_line_form needs"),
                       (dict(circulation_lag="theodorsen"), "circulation_lag = 'theodorsen'"),
                       (dict(rotational_model="magnus"), "rotational_model = 'magnus'"),
                       (dict(added_mass="yes"), "added_mass"),
                       (dict(rotational_coefficient={"value": 1.0, **src}),
                        "rotational_coefficient needs")):
        with pytest.raises(ValueError, match=match):
            Model(replace(d, aerodynamics={**a, **bad})).aero_settings()


def _elliptic_wing(n, alpha, half=0.3):
    c0 = 0.1
    w = half / n
    y = (np.arange(n) + 0.5) * w
    c = c0 * np.sqrt(1 - (y / half) ** 2)
    R = np.array([[np.cos(alpha), 0, np.sin(alpha)], [0, 1, 0],
                  [-np.sin(alpha), 0, np.cos(alpha)]])[None]
    z = np.zeros((1, 3))
    surfaces = [LiftingSurface(name=f"w{s}", body="b", p_BoE_B=np.c_[np.zeros(n), s * y,
                                                                     np.zeros(n)],
                               chord_B=np.array([-1.0, 0, 0]), normal_B=np.array([0, 0, 1.0]),
                               chord_length=c, width=np.full(n, w), twist_scale=np.zeros(n))
                for s in (1, -1)]
    motions = [SurfaceMotion(R_WB=R, p_WBo=z, w_WB=z, v_WBo=z, alpha_WB=z, a_WBo=z,
                             twist=np.zeros(1), twist_rate=np.zeros(1)) for _ in surfaces]
    return surfaces, motions, 2 * np.sum(c * w), 2 * half


def test_lifting_line_wake_gives_the_elliptic_wing_closed_form():
    """Prandtl's lifting line for an elliptic wing: uniform downwash, C_L = 2π α/(1 + 2/AR)
    (thin-plate slope 2π) and induced drag C_L²/(π AR)."""
    from flight_systems.aerodynamics.coefficients import PotentialFlowPlate
    U, alpha = 10.0, np.radians(4.0)
    surfaces, motions, S, b = _elliptic_wing(200, alpha)
    st = AeroSettings(coefficients=PotentialFlowPlate(), air_density=RHO,
                      rotational_coefficient=0.0, disk_area=1.0, freestream_W=(U, 0, 0),
                      induced_model="lifting_line", added_mass_coefficient=0.0)
    r = evaluate_surfaces(surfaces, motions, st)
    AR, q = b ** 2 / S, 0.5 * RHO * U ** 2 * S
    F = r.surface_force.sum(axis=0)[0]
    cl = 2 * np.pi * np.sin(alpha) / (1 + 2 / AR)
    assert F[2] / q == pytest.approx(cl, rel=2e-3)
    assert F[0] / q == pytest.approx((F[2] / q) ** 2 / (np.pi * AR), rel=5e-3)   # drag, +x
    assert r.powers["induced"][0] == pytest.approx(F[0] * U, rel=5e-3)
    with pytest.raises(ValueError, match="lifting_line"):
        evaluate_surfaces(surfaces, motions, replace(st, freestream_W=(0.0, 0.0, 0.0)))


def test_weissinger_lifting_line_on_elliptic_wings():
    """Weissinger's form (bound vortex at c/4, flow angle at 3c/4) on elliptic wings: the
    induced drag is the elliptic load's C_L²/(π AR); at aspect ratio 76 the lift is
    Prandtl's 2π α/(1 + 2/AR); at 7.6 it is lower, the lifting surface's effect, and within
    3 % of Helmbold's (1942) lifting-surface slope for elliptic wings, 2π AR/(2 + √(AR² + 4))."""
    from flight_systems.aerodynamics.coefficients import PotentialFlowPlate
    U, alpha = 10.0, np.radians(4.0)
    for half in (0.3, 3.0):
        surfaces, motions, S, b = _elliptic_wing(200, alpha, half)
        surfaces = [replace(sf, rotation_axis=np.full(sf.count, 0.25)) for sf in surfaces]
        st = AeroSettings(coefficients=PotentialFlowPlate(), air_density=RHO,
                          rotational_coefficient=0.0, disk_area=1.0, freestream_W=(U, 0, 0),
                          induced_model="lifting_line", added_mass_coefficient=0.0,
                          lifting_line_form="weissinger")
        r = evaluate_surfaces(surfaces, motions, st)
        AR, q = b ** 2 / S, 0.5 * RHO * U ** 2 * S
        F = r.surface_force.sum(axis=0)[0]
        cl, cd = F[2] / q, F[0] / q
        prandtl = 2 * np.pi * np.sin(alpha) / (1 + 2 / AR)
        helmbold = 2 * np.pi * AR / (2 + np.sqrt(AR ** 2 + 4)) * np.sin(alpha)
        assert cd == pytest.approx(cl ** 2 / (np.pi * AR), rel=5e-3)
        assert r.powers["induced"][0] == pytest.approx(F[0] * U, rel=1e-9)
        if AR > 50:
            assert cl == pytest.approx(prandtl, rel=3e-3)
        else:
            assert 0.9 * prandtl < cl < 0.98 * prandtl
            assert cl == pytest.approx(helmbold, rel=0.03)
    with pytest.raises(ValueError, match="lifting_line_form = 'x'"):
        replace(st, lifting_line_form="x")


def test_horseshoe_of_a_long_wing_induces_half_an_infinite_vortex_at_its_root():
    """A single horseshoe of width 2L ≫ h: at a point h behind the bound vortex's middle the
    bound segment induces Γ L/(2π h √(L² + h²)) (Biot–Savart, finite segment)."""
    from flight_systems.aerodynamics.liftingline import horseshoe_influence
    L = 50.0
    x = np.array([[0.0, 0.0, 0.0]])
    # ŝ = −y (chord −x, normal +z): the bound vector −ŝ = +y lifts upwards in a +x stream
    A = horseshoe_influence(x, np.array([[0.0, -1.0, 0.0]]), np.array([2 * L]),
                            np.array([1.0, 0.0, 0.0]))
    # own bound segment: nothing on itself; the legs at ±L: 2 × 1/(4π L), a downwash
    np.testing.assert_allclose(A[0, 0], [0, 0, -2 / (4 * np.pi * L)], rtol=1e-12)
    from flight_systems.aerodynamics.liftingline import _segment
    h = 0.3
    v = _segment(np.array([h, 0.0, 0.0]), np.array([0.0, L, 0.0]), np.array([0.0, -L, 0.0]),
                 1e-6)
    assert abs(v[2]) == pytest.approx(L / (2 * np.pi * h * np.sqrt(L ** 2 + h ** 2)), rel=1e-12)


def test_an_unconverged_wake_raises_naming_the_setting():
    """No silent garbage: a wake iteration that runs out of ``wake_iterations`` raises
    ValueError naming the setting (both iterative wakes); given enough iterations, the same
    case converges (so the error is the iteration limit's, not the case's)."""
    from flight_systems.aerodynamics.coefficients import PotentialFlowPlate
    surfaces, motions, S, _ = _elliptic_wing(40, np.radians(4.0))
    line = AeroSettings(coefficients=PotentialFlowPlate(), air_density=RHO,
                        rotational_coefficient=0.0, disk_area=1.0, freestream_W=(10.0, 0, 0),
                        induced_model="lifting_line", added_mass_coefficient=0.0)
    wake = replace(line, induced_model="momentum_downwash", freestream_W=(2.0, 0, 0))
    for st, what in ((line, "lifting line"), (wake, "momentum wake")):
        assert evaluate_surfaces(surfaces, motions, st).wake_residual < st.wake_tolerance
        with pytest.raises(ValueError, match=f"{what}.*wake_iterations = 1 .*wake_tolerance"):
            evaluate_surfaces(surfaces, motions, replace(st, wake_iterations=1))


def test_the_drake_system_reports_an_unconverged_wake(caplog):
    """The Drake system keeps the last iterate of a wake that runs out of iterations (an
    instant of a simulation), logs it once and records it in the result's warnings."""
    from flight_systems.wingbeat import pipeline as wb
    from flight_systems.models.model import load_model
    import flight_systems.aerodynamics.system as aerosystem
    m = load_model("bombus_terrestris")   # momentum wake; its Diagram given one iteration
    assert m.aero_settings().induced_model == "momentum_downwash"
    original = aerosystem.BladeElementAerodynamics.__init__

    def one_iteration(self, plant, surfaces, settings, *a, **k):
        original(self, plant, surfaces, replace(settings, wake_iterations=1), *a, **k)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(aerosystem.BladeElementAerodynamics, "__init__", one_iteration)
        with caplog.at_level("WARNING", logger="flight_systems"):
            r = wb.simulate(model=m, method="diagram", samples=8)
    assert any("wake_iterations = 1" in w for w in r.extra["warnings"])
    assert caplog.text.count("the wake did not converge") == 1


def test_rotational_off_keeps_the_pitch_axis_of_the_added_mass():
    """``rotational = false`` switches the rotational force off and nothing else: with the
    pitch axis at x̂0 = ¼ the added-mass pitch-axis term −(ρπc²/4)(x̂0 − ½) c ω̇ Δr n̂
    (bladeelement docstring) is the same with the rotational force on or off (it was lost
    with the force off, when the surfaces dropped their pitch axes)."""
    d = load_model("anna_hummingbird").description
    d = replace(d, surfaces=tuple(replace(s, pitch_axis=0.25) for s in d.surfaces))
    a = {**d.aerodynamics, "induced": "none"}

    def loads(**aero):
        m = Model(replace(d, aerodynamics={**a, **aero}))
        sf = m.lifting_surfaces()[:1]
        motion = SurfaceMotion(R_WB=np.eye(3), p_WBo=np.zeros(3), w_WB=np.array([0.0, 30.0, 0.0]),
                               v_WBo=np.array([3.0, 0.0, -1.0]),
                               alpha_WB=np.array([40.0, -900.0, 25.0]), a_WBo=np.zeros(3),
                               twist=np.asarray(0.0), twist_rate=np.asarray(0.0),
                               twist_acceleration=np.asarray(0.0))
        return sf[0], evaluate_surfaces(sf, [motion], m.aero_settings())

    s, off = loads(rotational=False, added_mass="pitch_axis")
    _, on = loads(rotational=True, added_mass="pitch_axis")
    _, plain = loads(rotational=False, added_mass=True)
    np.testing.assert_allclose(s.rotation_axis, 0.25)
    assert np.all(off.forces["rotational"] == 0.0) and np.any(on.forces["rotational"] != 0.0)
    np.testing.assert_allclose(off.forces["added_mass"], on.forces["added_mass"], rtol=1e-12)
    span = np.cross(s.normal_B, s.chord_B)
    omega_dot = -np.array([40.0, -900.0, 25.0]) @ span
    term = -(RHO * np.pi * s.chord_length ** 2 / 4 * (0.25 - 0.5) * s.chord_length
             * omega_dot * s.width).sum() * s.normal_B
    assert np.linalg.norm(term) > 1e-6
    np.testing.assert_allclose(off.forces["added_mass"] - plain.forces["added_mass"], term,
                               rtol=1e-9, atol=1e-15)


def test_periodic_start_is_the_state_after_many_wingbeats():
    """``WagnerLag(start="periodic")`` starts the states at the periodic solution: one
    wingbeat so evaluated equals the last of 40 wingbeats run from rest (the transient
    decays as e^(−0.0455 s/λ), s the semichords travelled: here e^(−13) after 40
    wingbeats), and differs from one wingbeat run from rest."""
    f, n = 20.0, 80
    t1 = np.arange(n) / (n * f)
    t40 = np.arange(40 * n) / (n * f)
    rest = evaluate_surfaces([_surface()], [_flapping(t40, f)],
                             _settings(circulation_lag=WagnerLag()), times=t40)
    periodic = evaluate_surfaces([_surface()], [_flapping(t1, f)],
                                 _settings(circulation_lag=WagnerLag(start="periodic")),
                                 times=t1)
    first = evaluate_surfaces([_surface()], [_flapping(t1, f)],
                              _settings(circulation_lag=WagnerLag()), times=t1)
    peak = np.max(np.abs(rest.forces["lift"]))
    np.testing.assert_allclose(periodic.forces["lift"], rest.forces["lift"][-n:], rtol=0,
                               atol=1e-5 * peak)
    assert np.max(np.abs(first.forces["lift"] - periodic.forces["lift"])) > 1e-2 * peak
    with pytest.raises(ValueError, match="uniform sample times"):
        evaluate_surfaces([_surface()], [_flapping(t1 ** 1.1, f)],
                          _settings(circulation_lag=WagnerLag(start="periodic")),
                          times=t1 ** 1.1)
    with pytest.raises(ValueError, match="wagner_start = 'warm' is not allowed"):
        WagnerLag(start="warm")


def test_periodic_start_from_one_integration_is_the_closed_form():
    """WagnerLag.periodic_start from any start and one pass of the closed series equals
    periodic_states (the closed form over the sampled wingbeat): the batch convolution is
    affine in its start with the same e^(−D), so the two agree to rounding; and at λ = 0
    nothing is kept."""
    rng = np.random.default_rng(3)
    lag = WagnerLag()
    n, T = 64, 0.05
    t = np.arange(n) * (T / n)
    w = 2 * np.pi * t / T
    g = np.stack([np.sin(w), 0.3 + np.cos(2 * w)], axis=1)          # Γ_qs (T, N = 2)
    sd = np.stack([40 + 10 * np.cos(w), 25 + 5 * np.sin(w)], axis=1)  # ṡ (T, N)
    y0 = rng.normal(size=(2, 2))
    tt = np.append(t, T)
    gg, ss = np.concatenate([g, g[:1]]), np.concatenate([sd, sd[:1]])
    end = lag.convolve(tt, gg, ss, initial=y0)[-1]
    distance = np.sum(0.5 * (ss[1:] + ss[:-1]) * (T / n), axis=0)     # trapezoid, as convolve
    np.testing.assert_allclose(lag.periodic_start(y0, end, distance),
                               lag.periodic_states(t, g, sd), rtol=1e-10, atol=1e-14)
    assert not np.any(WagnerLag(scale=0.0).decay(distance))


def test_settle_lag_restarts_until_the_start_settles_and_names_what_did_not():
    """settle_lag on a linear lag whose motion depends weakly on the start (a contraction:
    the periodic start of y is y* + 0.01 (y − y*)): it settles at y*, and a motion that
    moves the periodic start as far as the start itself never settles, naming ``what``."""
    from flight_systems.aerodynamics.terms import LAG_PASSES, settle_lag
    lag = WagnerLag()
    distance = np.array([30.0, 50.0])
    e = lag.decay(distance)
    target = np.array([[1.0, 2.0], [0.5, -1.0]])
    calls = []

    def integrate(coupling):
        def run(y):
            calls.append(1)
            want = target + coupling * (y - target)     # the periodic start for this orbit
            return e * y + (1 - e) * want, distance, y.copy()
        return run

    out, start, change = settle_lag(lag, integrate(0.01), np.zeros((2, 2)), tolerance=1e-8,
                                    accuracy=1e-16, what="the test motion")
    np.testing.assert_allclose(start, target, rtol=0, atol=1e-7)
    assert change <= 1e-8 and len(calls) <= LAG_PASSES
    with pytest.raises(ValueError, match="the test motion: the Wagner lag's periodic start did "
                                         "not settle"):
        settle_lag(lag, integrate(-1.0), np.zeros((2, 2)), tolerance=1e-8, accuracy=1e-16,
                   what="the test motion")
