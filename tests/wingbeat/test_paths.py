"""The held plant's per-sample loop (wingbeat.paths.HeldPlant.evaluate, method="drake")
against Drake asked directly, one sample at a time, on a fresh context: the loop's
list-building, the held root evaluated once outside the loop and ``accelerations=False``
must not change a bit. (The vectorised tree, the default method: test_held_dynamics.py.)"""

import numpy as np
import pytest
from drake_per_sample import drake_per_sample


@pytest.fixture(scope="module")
def bat_held():
    from flight_systems.studies.bat import forward_flight as ff
    from flight_systems.studies.bat import model as batmodel
    params = batmodel.load_parameters()
    return params, ff.PlantEvaluator(params)


def test_held_plant_equals_drake_sample_by_sample(bat_held):
    from pydrake.math import RigidTransform, RotationMatrix
    params, held = bat_held
    rng = np.random.default_rng(12)
    n, J = 7, len(held.q_index)
    q, v, a = (rng.normal(scale=s, size=(n, J)) for s in (0.4, 5.0, 300.0))
    X_WB = RigidTransform(RotationMatrix.MakeYRotation(-0.2), np.zeros(3))
    ref = drake_per_sample(held, q, v, a, [X_WB] * n)
    assert any(b.index() == held.root.index() for b in held.bodies)   # the held-root path
    got = held.evaluate(q, v, a, X_WB, method="drake")
    assert set(got) == set(ref)
    for key in ref:
        np.testing.assert_array_equal(got[key], ref[key], err_msg=key)
    no_acc = held.evaluate(q, v, a, X_WB, accelerations=False, method="drake")
    assert set(no_acc) == set(ref) - {"alpha", "acc"}
    for key in no_acc:
        np.testing.assert_array_equal(no_acc[key], ref[key], err_msg=key)


def _regime_lag_model():
    """The hummingbird with no ``circulation_lag`` or ``wagner_start`` named: the flight
    regime chooses them (hover at k ≈ 0.3 > 0.05: Wagner's lag from its periodic state)."""
    from dataclasses import replace
    from flight_systems.models.model import Model, load_model
    d = load_model("anna_hummingbird").description
    keep = {k: v for k, v in d.aerodynamics.items() if k not in ("circulation_lag", "wagner_start")}
    return Model(replace(d, aerodynamics=keep))


def test_regime_lag_gives_the_same_forces_on_batch_and_diagram_from_the_first_wingbeat():
    """With the lag chosen by the flight regime, the held Diagram carries it from the same
    periodic state as the batch path: their forces agree over the first wingbeat to the
    batch convolution's own error (second order in the step: 2.3e-4 of the peak force at
    100 samples, 5.7e-5 at 200, 9.7e-4 at 50, measured). Before, the Diagram had no lag
    (29 % of the peak apart), and a Diagram lag from rest is 0.5 Γ_qs off at its start."""
    from flight_systems.wingbeat.pipeline import simulate
    model = _regime_lag_model()
    batch = simulate(model=model, samples=50, method="batch")
    diagram = simulate(model=model, samples=50, method="diagram", accuracy=1e-6)
    quasi = simulate(model=model.with_aerodynamics(circulation_lag="none"), samples=50)
    fb, fd, fq = (r.surface_force for r in (batch, diagram, quasi))
    peak = np.max(np.abs(fb))
    assert np.max(np.abs(fq - fb)) > 0.1 * peak          # the lag is on and matters
    assert np.max(np.abs(fd - fb)) < 2e-3 * peak
    np.testing.assert_allclose(diagram.torque, batch.torque, rtol=0,
                               atol=1e-3 * np.max(np.abs(batch.torque)))
    for k in batch.aero_power:
        np.testing.assert_allclose(diagram.aero_power[k], batch.aero_power[k], rtol=0,
                                   atol=1e-3 * np.max(np.abs(batch.aero_power[k])) + 1e-12,
                                   err_msg=k)


def test_diagram_lag_state_starts_where_the_lag_says():
    """``wagner_start = "periodic"``: a new Diagram context holds the batch path's periodic
    states (the batch result's own states at its first sample), held or free; ``"rest"``:
    zero."""
    from flight_systems.kinematics.fileformat import load_kinematics
    from flight_systems.models.model import models_directory
    from flight_systems.wingbeat.paths import batch_series, build_diagram
    from flight_systems.wingbeat.pipeline import FlightCondition
    model = _regime_lag_model().with_aerodynamics(circulation_lag="wagner",
                                                  wagner_start="periodic")
    source = load_kinematics(models_directory() / "anna_hummingbird" / "kinematics.toml",
                             model.joint_names)
    t = np.arange(40) * (source.period / 40)
    condition = FlightCondition()
    states = batch_series(model, source, condition, t)["extra"]["aero"].lag_states[0]
    assert np.max(np.abs(states)) > 0.0
    for body in ("held", "free"):
        wd = build_diagram(model, source, condition, body=body, lag_times=t)
        ctx = wd.aerodynamics.GetMyContextFromRoot(wd.diagram.CreateDefaultContext())
        np.testing.assert_allclose(ctx.get_continuous_state_vector().CopyToVector(),
                                   states.ravel(), rtol=1e-12, atol=1e-15, err_msg=body)
    rest = build_diagram(model.with_aerodynamics(wagner_start="rest"), source, condition)
    ctx = rest.aerodynamics.GetMyContextFromRoot(rest.diagram.CreateDefaultContext())
    assert not np.any(ctx.get_continuous_state_vector().CopyToVector())


def test_free_paths_carry_the_lag_as_the_simulator_does():
    """The body free with the lag chosen by the flight regime (as on the held paths): the
    batch path (scipy DOP853 on the free coordinates and Wagner's states) and the Diagram's
    default route (scipy RK45, the same equations, the Diagram's own lag start) against
    Drake's Simulator on the whole Diagram (RK5; the lag as the aerodynamics system's
    continuous state: a second implementation of its equations), all three starting the lag
    where the free wingbeat brings it back to (settle_lag; the Simulator from the default
    route's). Measured on this hummingbird against the Simulator: forces 1.4e-4 (batch) and
    4.5e-4 (Diagram, rtol 1e-6) of the peak apart, the body's path 4.4e-7 and 5.1e-7 m of its
    1.4 mm; the lag is 27 % of the peak force."""
    from flight_systems.wingbeat import paths
    from flight_systems.wingbeat.pipeline import (FlightCondition, induced_power_force,
                                                  kinematics_and_experiment, simulate)
    model = _regime_lag_model()
    batch = simulate(model=model, samples=50, body="free", accuracy=1e-8)
    quasi = simulate(model=model.with_aerodynamics(circulation_lag="none"), samples=50,
                     body="free", accuracy=1e-8)
    src, experiment = kinematics_and_experiment(model)
    f = src.wingbeat_frequency
    t = np.arange(50) / (50 * f)
    c = FlightCondition(**experiment)
    m = model.with_regime_defaults(src, f, t, c.speed, periodic=True)   # as simulate does
    assert m.aero_settings().circulation_lag is not None
    trace = induced_power_force(m, f)[1]
    fast, ref = (paths.diagram_series(m, src, c, "free", t, f, 1e-6, trace,
                                      free_integrator=k)
                 for k in ("free_coordinates", "simulator"))
    fb, fq = batch.surface_force, quasi.surface_force
    peak = np.max(np.abs(fb))
    assert np.max(np.abs(fq - fb)) > 0.1 * peak          # the lag is on and matters
    path = np.max(np.abs(ref["body_position"]))
    assert path > 1e-4
    for got in (fb, fast["surface_force"]):
        assert np.max(np.abs(got - ref["surface_force"])) < 2e-3 * peak
    for got in (batch.body_position, fast["body_position"]):
        np.testing.assert_allclose(got, ref["body_position"], rtol=0, atol=1e-2 * path)
    assert fast["extra"]["tracking_error_rad"] == 0.0 < ref["extra"]["tracking_error_rad"]
    # the lag starts where this free wingbeat brings it back (settle_lag), not at the held
    # body's periodic state: measured 4.3 % of the largest state apart here
    held = paths.periodic_lag_state(m, src, c, t, trace)
    free = batch.extra["lag_states"][0]
    assert np.max(np.abs(free - held)) > 1e-3 * np.max(np.abs(held))
    assert batch.extra["lag_periodicity"] <= 1e-5
    # settled apart, each to what its integration resolves (rtol 1e-6: 1.1e-4; measured 8.9e-5)
    np.testing.assert_allclose(fast["extra"]["lag_states"][0], free, rtol=0,
                               atol=1e-3 * np.max(np.abs(free)))
