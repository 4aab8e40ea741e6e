"""The hover controller (flight_systems.control.hover): the wingbeat-to-wingbeat map of the
trimmed free hover, its discrete LQR and a short closed-loop flight.

One trim, one linearisation and one 3-wingbeat flight (both loops stacked) per session
(tests/conftest.py: hover_case), at rtol 1e-8 with 8 samples per wingbeat; about a minute
on 2 cores."""

import numpy as np
import pytest

from flight_systems.control.hover import design_lqr, lqr_weights, simulate

WINGBEATS = 3   # of the shared flight (tests/conftest.py: hover_case)


@pytest.fixture(scope="module")
def case(hover_case):
    """The trim (from the stored trimmed start), map and 3-wingbeat flight shared with the
    closed-loop Diagram's tests (tests/conftest.py)."""
    h = hover_case
    return h.model, h.trim, h.plant, h.wmap, h.result


def test_stored_trim_is_the_trim_and_a_near_start(case):
    """The trimmed start stored in the model folder (computed by flight-systems trim) is
    the periodic wingbeat the solve returns, and the solve from it is a few integrations
    (from kinematics.toml's 50 Hz guess it takes 11)."""
    from flight_systems.control.hover import FREE
    from flight_systems.wingbeat.trim import canonical, stored_trim

    model, trim = case[0], case[1]
    g = stored_trim(model, ("frequency", "pitch_shift", "pitch_phase"), FREE, 0.0)
    assert trim.start == "stored trim (trims.toml)"
    assert trim.wingbeat_frequency_hz == pytest.approx(g["frequency"], rel=1e-6)
    for name in ("pitch_shift", "pitch_phase"):       # trims.toml's keys are canonical
        assert trim.solved[name] == pytest.approx(g[canonical(name)], abs=1e-5)
    for c in ("x", "z", "pitch"):
        assert trim.initial_velocity[c] == pytest.approx(g[f"v_{c}"], rel=1e-4, abs=1e-6)
    assert trim.iterations <= 4
    assert trim.mean_force_per_weight["z"] == pytest.approx(1.0, abs=1e-6)


def test_trimmed_cycle_is_a_fixed_point_of_the_map(case):
    _, trim, plant, wmap, _ = case
    assert trim.wingbeat_frequency_hz == pytest.approx(35.414, abs=5e-4)
    T = plant.period
    scale = np.array([1e-3, 1e-3, 1e-3, 1e-3 / T, 1e-3 / T, 1e-3 / T])
    assert np.all(wmap.fixed_point_error / scale < 1e-3), wmap.fixed_point_error


def test_map_is_invariant_to_horizontal_and_vertical_position(case):
    """The free-body equations do not contain x or z: their columns of A are unit vectors
    (a property of the physics, not of the finite differences)."""
    A = case[3].A
    e = np.eye(9)
    assert np.max(np.abs(A[:, 0] - e[:, 0])) < 1e-5
    assert np.max(np.abs(A[:, 1] - e[:, 1])) < 1e-5


def test_open_loop_hover_is_unstable(case):
    """An oscillatory pair of Floquet multipliers outside the unit circle (as the Brown
    group's hover limit cycle: unstable without control)."""
    lam = case[3].eigenvalues()
    assert np.abs(lam[0]) > 1.02
    assert abs(lam[0].imag) > 0.02


def test_linear_map_predicts_the_nonlinear_open_loop(case):
    """The open-loop flight (nonlinear, one wingbeat at a time) beside A^k δz_0: a second
    method for the map; the residual is second order in the 5 mm / 5° perturbation."""
    _, _, plant, wmap, r = case
    z_star = np.concatenate([plant.z_trim, np.zeros(3)])
    dz = np.concatenate([r.open_start[0], np.zeros(3)]) - z_star
    T = plant.period
    scale = np.array([1e-3, 1e-3, np.radians(1), 1e-3 / T, 1e-3 / T, np.radians(1) / T])
    for k in range(1, WINGBEATS + 1):
        dz = wmap.A @ dz
        nonlinear = (r.open_start[k] - plant.z_trim) / scale
        linear = dz[:6] / scale
        assert np.linalg.norm(nonlinear - linear) < 0.15 * np.linalg.norm(linear), k


def test_lqr_gain_satisfies_the_discrete_riccati_equation(case):
    """Drake's gain against scipy's solve_discrete_are (an independent solver)."""
    from scipy.linalg import solve_discrete_are

    _, _, plant, wmap, r = case
    Q, R = lqr_weights(plant.period)
    K, S = design_lqr(wmap, Q, R)
    A, B = wmap.A, wmap.B
    P = solve_discrete_are(A, B, Q, R)
    K_scipy = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
    assert np.allclose(K, K_scipy, rtol=1e-6, atol=1e-8 * np.max(np.abs(K)))
    assert np.allclose(S, P, rtol=1e-6, atol=1e-9 * np.max(np.abs(P)))
    assert np.max(np.abs(np.linalg.eigvals(A - B @ K))) < 1.0
    assert np.allclose(r.gain, K)


def test_closed_loop_reduces_the_error_within_the_modulation_limits(case):
    r = case[4]
    s = r.summary()
    assert s["wingbeats"] == WINGBEATS
    per = r.time.size // WINGBEATS
    # the last wingbeat's errors well below the perturbation, and below the open loop's
    assert s["closed_loop_final_error_m"] < 0.7 * 0.005
    assert s["closed_loop_final_pitch_error_deg"] < 0.5 * 5.0
    assert np.max(r.closed_pitch_error[-per:]) < 0.5 * np.max(r.open_pitch_error[-per:])
    assert s["closed_loop_max_error_m"] <= 0.005 * 1.05
    assert np.all(np.abs(r.modulation) <= r.modulation_limits)
    # power of the controlled flight near the trim's (no modulation: 114.7 W/kg)
    assert s["power_w_per_kg"]["no_storage"] == pytest.approx(114.7, rel=0.1)
    assert np.all(np.isfinite(r.closed_position_error))


def test_bad_input_is_refused_before_any_work():
    with pytest.raises(ValueError, match="perturb_pitch"):
        simulate(perturb_pitch=1.0)
    with pytest.raises(ValueError, match="wingbeats"):
        simulate(wingbeats=0)
    with pytest.raises(ValueError, match="input_scale"):
        simulate(input_scale=-1.0)


def test_a_lag_is_refused_named_or_chosen_by_the_regime():
    """The map's state is the body's alone: a Wagner lag (states carried from one wingbeat
    to the next) is refused, whether the model names it or the regime chooses it for a
    model that leaves it out; the bundled model's named "none" passes."""
    from dataclasses import replace
    from flight_systems.control.closed_loop import hover_design
    from flight_systems.control.hover import hover_model
    from flight_systems.models.model import Model, load_model
    base = load_model("calypte_anna_free_hover")
    assert hover_model(base).aero_settings().circulation_lag is None
    keep = {k: v for k, v in base.description.aerodynamics.items()
            if k not in ("induced", "circulation_lag", "downwash_axis")}
    left_out = Model(replace(base.description, aerodynamics=keep))
    with pytest.raises(ValueError, match="circulation_lag .*chosen by the flight regime"):
        simulate(model=left_out)
    with pytest.raises(ValueError, match="circulation_lag .*named in the model"):
        hover_design(model=base.with_aerodynamics(circulation_lag="wagner"))
    assert hover_model(left_out.with_aerodynamics(circulation_lag="none")) \
        .aero_settings().induced_model == "actuator_disk"       # the regime's, in hover


def test_cli_prints_the_issue_keys_and_writes_plot_and_csv(case, capsys, tmp_path, monkeypatch):
    """The thin CLI over simulate (the module's flight stands in for a new one)."""
    import json

    import flight_systems.control.hover as hover
    from flight_systems.cli.main import main

    r = case[4]
    seen = {}

    def fake(**kw):
        seen.update(kw)
        return r

    monkeypatch.setattr(hover, "simulate", fake)
    png, csv = tmp_path / "h.png", tmp_path / "h.csv"
    assert main(["hover-control", "--wingbeats", str(WINGBEATS), "--perturb-pitch", "5",
                 "--json", "--plot", str(png), "--csv", str(csv)]) == 0
    s = json.loads(capsys.readouterr().out)
    for key in ("wingbeats", "open_loop_final_error_m", "closed_loop_max_error_m",
                "closed_loop_final_error_m", "closed_loop_max_pitch_error_deg", "solve_time_s"):
        assert np.isfinite(s[key]), key
    assert set(s["power_w_per_kg"]) == {"no_storage", "perfect_storage"}
    assert seen["perturb_pitch"] == pytest.approx(np.radians(5.0))
    assert png.stat().st_size > 0
    assert len(csv.read_text().splitlines()) == r.time.size + 1
    assert main(["hover-control", "--wingbeats", str(WINGBEATS)]) == 0
    assert "closed loop max position error" in capsys.readouterr().out


def test_held_modulation_is_the_diagram_s_wingbeat(case):
    """HeldModulation (the batch path's kinematics) against ModulatedKinematics sampling a
    constant modulation in a Drake Simulator: the same q, q̇, q̈ over the first wingbeat."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource

    from flight_systems.control.hover import HeldModulation
    from flight_systems.control.modulated import ModulatedKinematics

    plant = case[2]
    u = np.tile([0.05, -0.04, 0.03, 0.0], plant.wings)
    builder = DiagramBuilder()
    kin = builder.AddSystem(ModulatedKinematics(plant.nominal, plant.wing_joints,
                                                blend_fraction=0.5))
    src = builder.AddSystem(ConstantVectorSource(u))
    builder.Connect(src.get_output_port(), kin.get_modulation_input_port())
    diagram = builder.Build()
    sim = Simulator(diagram)
    held = HeldModulation(plant.system, np.zeros_like(u), u)
    ctx = kin.GetMyContextFromRoot(sim.get_mutable_context())
    for t in np.linspace(0.1, 0.95, 5) * plant.period:
        sim.AdvanceTo(t)
        q, v, a = kin.motion(ctx)
        qh, vh, ah = (x[0] for x in held.evaluate([t]))
        assert np.allclose(q, qh, atol=1e-12) and np.allclose(v, vh, rtol=1e-10, atol=1e-9)
        assert np.allclose(a, ah, rtol=1e-10, atol=1e-6)
