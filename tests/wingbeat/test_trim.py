"""Free-flight trim and the model-file features of the Brown group's hover case: massless
wings, force at the quarter chord, a body-axis momentum wake, harmonic sine schedules."""

import json
import re
import shutil

import numpy as np
import pytest

from flight_systems.wingbeat import trim
from flight_systems.wingbeat.free_body import FreeCycle
from flight_systems.wingbeat.trim_speeds import trim_speeds
from flight_systems.wingbeat import pipeline as wb
from flight_systems.aerodynamics.evaluation import evaluate_surfaces
from flight_systems.aerodynamics.surfaces import AeroSettings, SurfaceMotion
from flight_systems.cli.main import main
from flight_systems.kinematics.fileformat import (kinematics_from_document, load_experiment,
                                           load_kinematics, read_toml)
from flight_systems.kinematics.parameters import KinematicParameters
from flight_systems.models.model import load_model, models_directory
from flight_systems.models.description import read_model

NAME = "calypte_anna_free_hover"
FOLDER = models_directory() / NAME


@pytest.fixture(scope="module")
def model():
    return load_model(NAME)


def _condition():
    return wb.FlightCondition(**load_experiment(FOLDER / "kinematics.toml"))


def test_massless_wings_have_exactly_zero_inertial_and_gravity_torque(model):
    """Massless wings: the plant's inverse dynamics of the prescribed joints carry no
    inertial or gravity part at all (exactly 0.0), only the aerodynamic one; the Diagram
    agrees."""
    assert all(model.description.link(n).massless and model.description.link(n).mass == 0.0
               for n in ("right_wing", "left_wing", "right_stroke_link", "left_stroke_link"))
    b = wb.simulate(model=model, condition=_condition(), samples=24)
    d = wb.simulate(model=model, condition=_condition(), samples=24, method="diagram")
    for r in (b, d):
        assert np.max(np.abs(r.torque_parts["inertial"])) == 0.0
        assert np.max(np.abs(r.torque_parts["gravity"])) == 0.0
        assert np.max(np.abs(r.torque_parts["aerodynamic"])) > 0.0
        assert np.array_equal(r.torque, r.torque_parts["aerodynamic"])


def _copy(tmp_path, edit):
    folder = tmp_path / "m"
    shutil.copytree(FOLDER, folder)
    p = folder / "model.toml"
    p.write_text(edit(p.read_text()))
    return folder


def test_massless_declaration_is_checked(tmp_path):
    with pytest.raises(ValueError, match=r"\[links.wing\] mass is not allowed with massless"):
        read_model(_copy(tmp_path / "a", lambda s: s.replace(
            'massless = true\norigin = { value = [0, 0, 0], unit = "mm", source = "the hinge',
            'massless = true\nmass = { value = 1, unit = "mg", source = "x" }\n'
            'origin = { value = [0, 0, 0], unit = "mm", source = "the hinge')))
    with pytest.raises(ValueError, match="carries surface 'right_wing' but has no mass"):
        read_model(_copy(tmp_path / "b", lambda s: s.replace(
            '[links.wing]\nmirror = true\nmassless = true', '[links.wing]\nmirror = true')))


def _one_element_motion(u, R=np.eye(3)):
    return [SurfaceMotion(R_WB=R, p_WBo=np.zeros(3), w_WB=np.zeros(3), v_WBo=np.asarray(u, float),
                          alpha_WB=np.zeros(3), a_WBo=np.zeros(3), twist=np.asarray(0.0),
                          twist_rate=np.asarray(0.0))]


def test_quarter_chord_moves_the_moment_not_the_force(model):
    """Force at the quarter chord: the forces are unchanged; the moment about the link
    origin changes by Σ d × F with d = ± c/4 ĉ towards the edge the flow meets (here
    far from the smoothing, so the sign is that of u·ĉ)."""
    surfaces = model.lifting_surfaces()[:1]
    s = model.aero_settings()
    ref = AeroSettings(**{**s.__dict__, "force_point": "reference", "downwash_axis_B": None,
                          "induced_model": "none"})
    qc = AeroSettings(**{**ref.__dict__, "force_point": "quarter_chord"})
    for u in ([2.0, 0.1, -3.0], [-2.5, 0.2, 2.0]):
        a = evaluate_surfaces(surfaces, _one_element_motion(u), ref)
        b = evaluate_surfaces(surfaces, _one_element_motion(u), qc)
        assert np.array_equal(a.surface_force, b.surface_force)
        c = surfaces[0].chord_length
        side = np.sign(np.dot(u, surfaces[0].chord_B))
        d = 0.25 * c[:, None] * side * surfaces[0].chord_B
        expected = a.surface_moment[0] + np.cross(d, a.element_forces).sum(0)
        assert np.allclose(b.surface_moment[0], expected, rtol=1e-12, atol=1e-18)
        assert not np.allclose(b.surface_moment[0], a.surface_moment[0], rtol=1e-6)


def test_body_axis_wake_is_the_hover_formula(model):
    """The body-axis momentum wake converges to w = √(|F_a|/(2ρA)) with F_a the wings' force
    along the body axis (the peer's V_in, closed form in hover), and with the body axis
    vertical it is the vertical wake."""
    surfaces = model.lifting_surfaces()
    s = model.aero_settings()
    th = np.radians(80.0)
    R = np.array([[np.cos(th), 0, -np.sin(th)], [0, 1, 0], [np.sin(th), 0, np.cos(th)]])
    motions = [_one_element_motion([0.3, 0.0, -4.0], R)[0] for _ in surfaces]
    res = evaluate_surfaces(surfaces, motions, s, root_rotation=R)
    axis = R @ np.array(s.downwash_axis_B)
    Fa = float(np.sum(res.surface_force, axis=0) @ axis)
    assert abs(Fa) > 1e-4
    w = np.sqrt(abs(Fa) / (2 * s.air_density * s.disk_area)) * np.sign(Fa)
    assert abs(float(res.downwash) - w) <= 1e-9 * abs(w)
    Rv = np.array([[0, 0, -1.0], [0, 1, 0], [1.0, 0, 0]])   # body axis straight up
    up = evaluate_surfaces(surfaces, motions, s, root_rotation=Rv)
    vert = evaluate_surfaces(surfaces, motions, AeroSettings(**{**s.__dict__,
                                                                "downwash_axis_B": None}))
    assert np.allclose(up.surface_force, vert.surface_force, rtol=1e-9, atol=1e-15)


def test_harmonic_sine_schedule(tmp_path):
    p = tmp_path / "k.toml"
    p.write_text('[kinematics]\nfrequency = { value = 40.0, unit = "Hz", source = "x" }\n'
                 '[joints.j]\ntype = "harmonic"\nfunction = "sin"\nunit = "deg"\nmean = 5.0\n'
                 'amplitude = -50.0\nphase = 12.0\nsource = "x"\n')
    t = np.linspace(0, 0.05, 17)
    q, v, _ = load_kinematics(p).evaluate(t)
    x = 2 * np.pi * 40 * t + np.radians(12.0)
    assert np.allclose(q[:, 0], np.radians(5.0) - np.radians(50.0) * np.sin(x), atol=1e-14)
    assert np.allclose(v[:, 0], -np.radians(50.0) * 2 * np.pi * 40 * np.cos(x), atol=1e-11)
    p.write_text(p.read_text().replace('"sin"', '"tan"'))
    with pytest.raises(ValueError, match="function = 'tan' is not allowed"):
        load_kinematics(p)


@pytest.fixture(scope="module")
def vertical_trims(model):
    """The vertical hover trim (body free along z only, frequency solved) from two guesses."""
    return [trim.trim_wingbeat(model=model, solve=("frequency",), free=("z",),
                          initial_guess={"frequency": f}, samples=64, accuracy=1e-9,
                          tolerance=5e-9) for f in (31.0, 42.0)]


def test_trim_from_two_guesses_is_one_periodic_hover(vertical_trims):
    a, b = vertical_trims
    assert abs(a.wingbeat_frequency_hz - b.wingbeat_frequency_hz) <= 1e-7 * a.wingbeat_frequency_hz
    for r in (a, b):
        assert r.periodicity_error <= 1e-8
        # independent of the residual: quadrature of the aerodynamic force over the cycle
        assert abs(r.mean_force_per_weight["z"] - 1.0) <= 1e-6
        p = r.power_w_per_kg
        assert p["no_storage"] >= p["per_joint_net"] >= p["perfect_storage"] > 0
        assert r.body_excursion["z"] > 0 and r.body_excursion["pitch"] == 0.0
        s = json.loads(json.dumps(r.summary(), allow_nan=False))
        assert set(s) >= {"wingbeat_frequency_hz", "solved", "periodicity_error",
                          "mean_force_per_weight", "power_w_per_kg", "body_excursion",
                          "solve_time_s"}


def test_held_body_paths_at_the_trimmed_wingbeat(model, vertical_trims):
    """With the trimmed kinematics and the body held, batch and Diagram agree (1e-9), and
    their mean vertical force differs from the free cycle's (= the weight) only by the
    effect of the body's motion (the free body bobs by ~0.2 mm; < 1 % here)."""
    r = vertical_trims[0]
    src = kinematics_from_document(r.kinematics_document, "trimmed", FOLDER, model.joint_names)
    c = _condition()
    held = [wb.simulate(model=model, kinematics=src, condition=c, samples=64, method=m)
            for m in ("batch", "diagram")]
    ws = [h.summary()["weight_support"] for h in held]
    assert abs(ws[0] - ws[1]) <= 1e-9
    assert abs(ws[0] - r.mean_force_per_weight["z"]) < 0.01


@pytest.mark.parametrize("args, needle", [
    (["--free", "x,q"], "free = 'x,q' is not allowed"),
    (["--solve", "frequency"], "give 3 parameters"),
    (["--solve", "frequency,wing.mean,pitch_phase"], "parameter 'wing.mean' is not allowed"),
    (["--speed", "-1"], "speed = -1.0 m/s is not allowed"),
    (["--speed", "1", "--speed-step", "-1"], "--speed-step -1.0 is not allowed"),
    (["--minimize", "frequency"], "give 4 parameters"),
    (["--minimize", "stroke_amplitude"], "minimize = 'stroke_amplitude' is not allowed"),
    (["--guess", "frequency=abc"], "--guess 'frequency=abc' is not allowed"),
    (["--model", "anna_hummingbird", "--kinematics", "/nonexistent.toml"], "does not exist"),
])
def test_trim_cli_bad_input(capsys, args, needle):
    assert main(["trim", *args]) == 2
    err = capsys.readouterr().err
    assert needle in err and len(err.strip().splitlines()) == 1


@pytest.fixture(scope="module")
def speed_paths(model):
    """Forward flight at 0.2 m/s by continuation from one hover trim (body free in x and z,
    frequency and pitch shift solved): in one step of 0.2 m/s and in two of 0.1 m/s."""
    options = dict(model=model, solve=("frequency", "pitch_shift"), free=("x", "z"),
                   samples=32, accuracy=1e-9, tolerance=5e-9)
    hover = trim.trim_wingbeat(speed=0.0, initial_guess={"frequency": 36.0}, **options)
    return [trim_speeds(speed=0.2, step=step, start=hover, **options)
            for step in (0.2, 0.1)]


def test_speed_continuation_is_periodic_and_independent_of_the_step(speed_paths):
    one, two = speed_paths
    assert [r.speed for r in one] == [0.0, 0.2]
    assert [r.speed for r in two] == [0.0, 0.1, 0.2] and two[-1].continuation == (0.0, 0.1, 0.2)
    a, b = one[-1], two[-1]
    for r in (a, b):
        assert r.periodicity_error <= 5e-9
        # independent of the residual: the cycle-mean force by quadrature balances the weight
        assert abs(r.mean_force_per_weight["z"] - 1.0) <= 1e-6
        assert abs(r.mean_force_per_weight["x"]) <= 1e-6
        # the body's mean forward velocity is the flight speed (the x residual's meaning)
        assert abs(np.mean(r.velocities[:, 0]) - 0.2) <= 1e-3
    assert a.solved.keys() == b.solved.keys()
    for key in a.solved:
        assert abs(a.solved[key] - b.solved[key]) <= 1e-6 * max(abs(a.solved[key]), 1e-2)
    for c in ("x", "z"):
        assert abs(a.initial_velocity[c] - b.initial_velocity[c]) <= 1e-6
    # flying at 0.2 m/s needs a different wingbeat than hover (the test can see a change)
    assert abs(a.solved["pitch_shift"] - one[0].solved["pitch_shift"]) > 1e-3


def test_speed_continuation_bad_input(model):
    with pytest.raises(ValueError, match="speed = 0.0 m/s is not allowed for a continuation"):
        trim_speeds(model=model, speed=0.0)
    with pytest.raises(ValueError, match="min_step = 0.5 m/s is not allowed"):
        trim_speeds(model=model, speed=1.0, step=0.25, min_step=0.5)
    with pytest.raises(ValueError, match="speed = 1.0 m/s is not allowed without x"):
        trim_speeds(model=model, speed=1.0, solve=("frequency",), free=("z",))


@pytest.mark.parametrize("name, options, tolerance", [
    (NAME, {}, 1e-7),
    ("anna_hummingbird", {}, 1e-7),
    ("cynopterus_brachyotis", dict(solve=("frequency", "handwing_twist.a[0]"), free=("x", "z"),
                                   speed=5.0, accuracy=1e-9), 1e-8),
])
def test_stored_trims_are_periodic(name, options, tolerance):
    """A model's stored trim (trims.toml) is the default start, and it is periodic by itself
    within the integrator's own error at the default accuracy: one integration, no Newton
    step. The bound is that error, not the trim's default tolerance: the periodicity of the
    stored trims at their accuracy (rtol 1e-10; the bat's 1e-9) is 1e-11 / 3.9e-10 / 1e-12,
    but at rtol 0.7 and 1.3 times it 1.1e-8 and 1.3e-8 (free hover), 1.4e-8 (anna) and
    5.5e-10 (bat), and a rounding-level change of the kinematics (1e-16, the scalar and the
    array path of a source) moved anna's to 1.4e-8: another CPU's arithmetic picks another
    step sequence. Independent of the residual: the cycle-mean aerodynamic force
    (quadrature) balances the weight."""
    r = trim.trim_wingbeat(model=name, samples=16, tolerance=tolerance, **options)
    assert r.start == f"stored trim ({trim.TRIMS_FILE})" and r.iterations == 1
    assert r.periodicity_error <= tolerance
    assert abs(r.mean_force_per_weight["z"] - 1.0) <= 1e-6
    assert abs(r.mean_force_per_weight["x"]) <= 1e-6


def _stored(tmp_path, frequency, v_z=0.0):
    """A copy of the hover model storing a trim of the vertical problem at ``frequency``
    [Hz] and start rate ``v_z`` [m/s]."""
    folder = tmp_path / "m"
    shutil.copytree(FOLDER, folder)
    (folder / trim.TRIMS_FILE).write_text(
        '[[trim]]\nsolve = ["frequency"]\nfree = ["z"]\n'
        'speed = { value = 0, unit = "m/s", source = "test" }\n[trim.values]\n'
        f'frequency = {{ value = {frequency!r}, unit = "Hz", source = "test" }}\n'
        f'v_z = {{ value = {float(v_z)!r}, unit = "m/s", source = "test" }}\n')
    return folder


@pytest.mark.parametrize("offset", [1e-7, 0.03])
def test_a_stored_start_that_is_not_periodic_is_only_a_start(tmp_path, vertical_trims, offset):
    """A stored trim off the solution (the model changed since it was stored): near it, chord
    Newton from the stored start; far from it, the coarse stage. Either way the trim reaches
    the solution found from two other guesses (vertical_trims)."""
    f_ref = vertical_trims[0].wingbeat_frequency_hz
    folder = _stored(tmp_path, f_ref * (1 + offset), vertical_trims[0].initial_velocity["z"])
    r = trim.trim_wingbeat(model=folder, solve=("frequency",), free=("z",), samples=16,
                           accuracy=1e-9, tolerance=5e-9)
    assert r.start == f"stored trim ({trim.TRIMS_FILE})" and r.iterations >= 2
    # each offset takes its own branch: a near start (chord Newton from the stored trim; its
    # first residual 2.9e-8) for 1e-7, a far one (the coarse stage from it) for 0.03
    assert (r.residual_history[0] <= trim.STORED_NEAR) == (offset == 1e-7)
    assert r.periodicity_error <= 5e-9
    assert abs(r.wingbeat_frequency_hz - f_ref) <= 1e-7 * f_ref


def test_a_stored_rotation_rate_must_be_an_angular_velocity(tmp_path):
    """v_pitch of a stored trim is read as an angular velocity (rad/s or deg/s, converted):
    a speed unit is refused naming the key."""
    folder = _stored(tmp_path, 30.0)
    entry = ('[[trim]]\nsolve = ["frequency"]\nfree = ["z", "pitch"]\n'
             'speed = { value = 0, unit = "m/s", source = "test" }\n[trim.values]\n'
             'frequency = { value = 30.0, unit = "Hz", source = "test" }\n'
             'v_z = { value = 0.0, unit = "m/s", source = "test" }\n')
    (folder / trim.TRIMS_FILE).write_text(
        entry + 'v_pitch = { value = 90.0, unit = "deg/s", source = "test" }\n')
    got = trim.stored_trim(load_model(folder), ("frequency",), ("z", "pitch"), 0.0)
    assert got["v_pitch"] == pytest.approx(np.pi / 2, rel=1e-15)
    (folder / trim.TRIMS_FILE).write_text(
        entry + 'v_pitch = { value = 1.0, unit = "m/s", source = "test" }\n')
    with pytest.raises(ValueError, match=r"values\.v_pitch.*unit = 'm/s' is not allowed"):
        trim.stored_trim(load_model(folder), ("frequency",), ("z", "pitch"), 0.0)


@pytest.mark.parametrize("text, needle", [
    ("[[trim]]\nsolve = ['frequency']\n", "give exactly solve, free, speed"),
    ("[[trim]]\nsolve = 'frequency'\nfree = ['z']\nspeed = { value = 0, unit = 'm/s', "
     "source = 'x' }\nvalues = {}\n", "solve and free must be lists"),
    ("[[trim]]\nsolve = ['frequency']\nfree = ['z']\nspeed = { value = 0, unit = 'm/s', "
     "source = 'x' }\nvalues = { frequency = { value = 30, unit = 'Hz', source = 'x' } }\n",
     "values is not allowed: give exactly frequency, v_z"),
    ("[[trim]]\nsolve = ['frequency']\nfree = ['z']\nspeed = { value = 0, unit = 'm/s', "
     "source = 'x' }\nvalues = { frequency = { value = 30, unit = 'deg', source = 'x' }, "
     "v_z = { value = 0, unit = 'm/s', source = 'x' } }\n", "unit = 'deg' is not allowed"),
    ("[[trim]]\nsolve = ['frequency']\nfree = ['z']\nspeed = { value = 0, unit = 'm/s', "
     "source = 'x' }\nvalues = { frequency = { value = nan, unit = 'Hz', source = 'x' }, "
     "v_z = { value = 0, unit = 'm/s', source = 'x' } }\n", "must be finite"),
    ("trim = 3\n", "trim = 3 is not allowed"),
    ("[other]\n", "[other] is not allowed"),
    ("[[trim]\n", "not valid TOML"),
])
def test_bad_stored_trim_file(tmp_path, text, needle):
    folder = _stored(tmp_path, 30.0)
    (folder / trim.TRIMS_FILE).write_text(text)
    m = load_model(folder)
    with pytest.raises(ValueError, match=re.escape(needle)) as err:
        trim.stored_trim(m, ("frequency",), ("z",), 0.0)
    assert trim.TRIMS_FILE in str(err.value)


def _regime_model():
    """The free-hover hummingbird with ``induced``, ``circulation_lag`` and
    ``downwash_axis`` left out: the flight regime chooses them."""
    from dataclasses import replace
    from flight_systems.models.model import Model
    base = load_model(NAME)
    keep = {k: v for k, v in base.description.aerodynamics.items()
            if k not in ("induced", "circulation_lag", "downwash_axis")}
    return Model(replace(base.description, aerodynamics=keep))


def test_trim_takes_the_regime_defaults_the_pipeline_takes():
    """A model that leaves ``induced`` and ``circulation_lag`` out is trimmed with what the
    wingbeat pipeline would choose at the same speed: the actuator disk in hover, Glauert's
    momentum wake above J = 0.1 (before: the disk at every speed), Wagner's lag at
    k >= 0.05 (before: none, or an error about times for a lag the model named)."""
    from flight_systems.models.model import HOVER_ADVANCE_RATIO
    m = _regime_model()
    path = models_directory() / NAME / "kinematics.toml"
    hover = trim.trim_aerodynamics(m, path, 0.0).aero_settings()
    assert hover.induced_model == "actuator_disk" and hover.circulation_lag is not None
    doc = read_toml(path)
    f = KinematicParameters(doc, path.name, load_experiment(path)).frequency()
    src = kinematics_from_document(doc, path.name, path.parent, m.joint_names)
    t = np.arange(100) / (100.0 * f)
    regime = m.flight_regime(src, f, t, 1.0)
    assert regime["circulation_lag"] == "wagner"
    flap = 1.0 / regime["advance_ratio"]                     # mean tip speed [m/s]
    fast = trim.trim_aerodynamics(m, path, 3.0 * HOVER_ADVANCE_RATIO * flap)
    assert fast.aero_settings().induced_model == "momentum_downwash"
    named = trim.trim_aerodynamics(load_model(NAME), path, 0.0).aero_settings()
    assert named.induced_model == "momentum_downwash" and named.circulation_lag is None


def test_free_cycle_lag_start_is_periodic_where_its_formula_says():
    """WagnerLag.periodic_start (the lag's linear map over the wingbeat inverted) against the
    integration itself: restarted from it, the lag's states come back to their start; the
    miss shrinks by two orders a restart (the orbit moves with the start), measured
    1.4e-2 → 9.7e-5 → 4.2e-7 of the largest state from the held body's periodic start."""
    m = trim.trim_aerodynamics(_regime_model(), models_directory() / NAME / "kinematics.toml",
                               0.0)
    cycle = FreeCycle(m, accuracy=1e-10)
    src = load_kinematics(models_directory() / NAME / "kinematics.toml", m.joint_names)
    f, bp = 1.0 / src.period, np.radians(80.0)
    lag0, misses = None, []
    for _ in range(3):
        run = cycle.integrate([src], [f], bp, [np.zeros(3)], lag0s=lag0)[0]
        scale = np.max(np.abs(run["lagT"]))
        misses.append(np.max(np.abs(run["lagT"] - run["lag0"])) / scale)
        lag0 = [cycle.lag.periodic_start(run["lag0"], run["lagT"], run["distance"])]
    assert misses[0] > 1e-3                      # the held body's start is not the free one's
    assert misses[1] < 1e-2 * misses[0] and misses[2] < 1e-5


def test_trim_with_the_wagner_lag_is_periodic_and_balances_the_weight():
    """The regime's lag carried through the trim: periodic body (to the tolerance) and lag
    (its start settled), and the mean aerodynamic force equal to the weight by quadrature of
    the force along the cycle (independent of the residual). The start is near the solution
    (found by this trim from the stored quasi-steady one in 43 s: 37.08 Hz, against 31.75 Hz
    for the same model quasi-steady — the lag costs lift)."""
    g = {"frequency": 37.0832, "pitch_shift": np.radians(4.004),
         "pitch_phase": np.radians(16.527), "v_x": 0.0901, "v_z": -0.0103, "v_pitch": -2.635}
    r = trim.trim_wingbeat(model=_regime_model(), tolerance=1e-7, accuracy=1e-8, samples=32,
                           initial_guess=g)
    assert r.periodicity_error <= 1e-7
    assert r.lag_periodicity is not None and r.lag_periodicity <= 1e-6
    assert r.mean_force_per_weight["z"] == pytest.approx(1.0, abs=1e-6)
    assert abs(r.mean_force_per_weight["x"]) < 1e-6
    assert json.loads(json.dumps(r.summary(), allow_nan=False))["lag_periodicity"] \
        == r.lag_periodicity
    from flight_systems.cli.trim import format_trim, trim_units
    assert "lag start settled to [-]" in format_trim(r.summary())
    assert trim_units(r.summary())["lag_periodicity"] == "-"
