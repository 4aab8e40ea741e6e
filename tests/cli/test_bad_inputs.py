"""The bad-input catalogue: every subcommand of ``flight-systems`` and the public API given
inputs a user could give by mistake. Each must be refused before any long work with exit
status 2 (ValueError/FileNotFoundError in Python), one line on stderr, no traceback, and
the name of the parameter the user gave in the message.

The CLI runs in this process (``main(argv)``), so the catalogue takes seconds."""

import json
import re
import shutil

import numpy as np
import pytest

from flight_systems.studies.bat import sweep as batsweep
from flight_systems.util import runner
from flight_systems.util import safejson
from flight_systems.cli.main import EXIT_USAGE, build_parser, main
from flight_systems.kinematics import FourierSeries, TabulatedKinematics
from flight_systems.kinematics.fileformat import load_kinematics_csv
from flight_systems.models.model import load_model as load_description
from flight_systems.models.model import models_directory
from flight_systems.studies.hover.parameters import hover_study as load_model

MODEL = "anna_hummingbird"

# (argv, the parameter's name as the user gave it)
CLI_CASES = [
    # hover
    (["hover", "--frequency", "-1"], "frequency"),
    (["hover", "--frequency", "nan"], "frequency"),
    (["hover", "--frequency", "1e300", "--json"], "frequency"),
    (["hover", "--frequency", "abc"], "--frequency"),
    (["hover", "--body-mass", "0"], "body_mass"),
    (["hover", "--body-mass", "-1"], "body_mass"),
    (["hover", "--body-mass", "1e-30", "--json"], "body_mass"),
    (["hover", "--wing-length", "100"], "wing_length"),
    (["hover", "--wing-length", "-0.01"], "wing_length"),
    (["hover", "--elements", "5000"], "elements"),
    (["hover", "--elements", "0"], "elements"),
    (["hover", "--samples", "3"], "samples"),
    (["hover", "--r2", "1.5"], "r2"),
    (["hover", "--r2", "0.7", "--r3", "0.5"], "r3"),
    (["hover", "--pectoralis-fraction", "0.7", "--supracoracoideus-fraction", "0.5"],
     "pectoralis_fraction"),
    (["hover", "--wing-mass-fraction", "0.6"], "wing_mass_fraction"),
    (["hover", "--model", "cynopterus_brachyotis"], "model"),
    (["hover", "--model", "nope"], "model"),
    (["hover", "--model", "/nonexistent/model.toml"], "model"),
    (["hover", "--air-density", "-1"], "air_density"),
    (["hover", "--upstroke-fraction", "2"], "upstroke"),
    (["hover", "--wing-area", "0"], "wing_area"),
    (["hover", "--wing-inertia", "-1"], "inertia"),
    (["hover", "--stroke-amplitude", "10"], "stroke_amplitude"),
    (["hover", "--aoa-downstroke", "nan"], "aoa_downstroke"),
    (["hover", "--pitch-sharpness", "-1"], "pitch_sharpness"),
    (["hover", "--disk-area", "-1"], "disk_area"),
    (["hover", "--tip-twist", "inf"], "tip_twist"),
    (["hover", "--deviation-amplitude", "5"], "deviation_amplitude"),
    (["hover", "--induced-power", "bogus"], "--induced-power"),
    # --aero: any [aerodynamics] key, validated as the model file is
    (["wingbeat", "--model", MODEL, "--aero", "induced=bogus"], "induced"),
    (["wingbeat", "--model", MODEL, "--aero", "inducd=none"], "inducd"),
    (["wingbeat", "--model", MODEL, "--aero", "induced"], "--aero"),
    (["wingbeat", "--model", MODEL, "--aero", "wake_tolerance=-1"], "wake_tolerance"),
    (["wingbeat", "--model", MODEL, "--aero", "wake_iterations=0.5"], "wake_iterations"),
    (["wingbeat", "--model", MODEL, "--aero", "force_point=leading_edge"], "force_point"),
    (["hover", "--aero", "rotational=maybe"], "rotational"),
    (["trim", "--aero", "air_density=-1"], "air_density"),
    (["hover-control", "--aero", "circulation_lag=wagner"], "circulation_lag"),
    (["cockatoo", "--aero", "lifting_line_form=weissinger"], "lifting_line_form"),
    (["wingbeat", "--model", "bombus_terrestris", "--induced-power", "weight_trace"],
     "induced_power"),
    (["hover", "--plot", "figure.txt"], "--plot"),
    # elastic-sweep
    (["elastic-sweep", "--model", "cynopterus_brachyotis"], "model"),
    (["elastic-sweep", "--points", "0"], "points"),
    (["elastic-sweep", "--points", "1"], "points"),
    (["elastic-sweep", "--stiffness-min", "-1"], "stiffness_min"),
    (["elastic-sweep", "--stiffness-max", "-1"], "stiffness_max"),
    (["elastic-sweep", "--stiffness-min", "1", "--stiffness-max", "0.5"], "stiffness_min"),
    (["elastic-sweep", "--workers", "0"], "workers"),
    (["elastic-sweep", "--workers", "2"], "workers"),   # removed: accepted and unused
    (["elastic-sweep", "--damping", "-1"], "damping"),
    (["elastic-sweep", "--samples", "2"], "samples"),
    (["elastic-sweep", "--cubic-stiffness", "nan"], "cubic_stiffness"),
    (["elastic-sweep", "--plot", "figure.txt"], "--plot"),
    # reorient
    (["reorient", "--wingbeats", "0"], "wingbeats"),
    (["reorient", "--wingbeats", "1000000000"], "wingbeats"),
    (["reorient", "--wing-inertia-ratio", "-1"], "wing_inertia_ratio"),
    (["reorient", "--drag-coefficient", "-1"], "drag_coefficient"),
    (["reorient", "--model", "fruit-fly", "--maneuver", "landing"], "maneuver"),
    (["reorient", "--kinematics", "joints.csv"], "kinematics"),
    (["reorient", "--html", "animation.txt"], "--html"),
    (["reorient", "--path", "scipy"], "path = 'scipy'"),
    (["reorient", "--model", "articulated-bat", "--maneuver", "landing", "--wingbeats", "1",
      "--path", "scipy"], "path = 'scipy'"),
    (["reorient", "--model", "bogus"], "--model"),
    (["reorient", "--model", "articulated-bat", "--kinematics", "/nonexistent.csv"],
     "kinematics"),
    (["reorient", "--model", "articulated-bat", "--maneuver", "roll"], "maneuver"),
    # bat-power
    (["bat-power", "--speed", "12"], "speed"),
    (["bat-power", "--speed", "nan"], "speed"),
    (["bat-power", "--speed", "4.7", "--seed", "-1"], "seed"),
    (["bat-power", "--speed", "4.7", "--monte-carlo", "-1"], "monte_carlo"),
    (["bat-power", "--speed", "4.7", "--workers", "0"], "workers"),
    (["bat-power", "--speed", "4.7", "--kinematics", "/nonexistent.csv"], "kinematics"),
    (["bat-power"], "--speed"),
    (["bat-power", "--speed", "4.7", "--body-rotation", "free"], "body_rotation"),
    # bat-sweep
    (["bat-sweep", "--speeds", "3.2", "99"], "speeds"),
    (["bat-sweep", "--speeds", "4.4", "4.4"], "speeds"),
    (["bat-sweep", "--speeds", "4.4", "abc"], "--speeds"),
    (["bat-sweep", "--seed", "-1"], "seed"),
    (["bat-sweep", "--monte-carlo", "-2"], "monte_carlo"),
    (["bat-sweep", "--workers", "0"], "workers"),
    (["bat-sweep", "--samples", "2"], "samples"),
    (["bat-sweep", "--out", "/nonexistent/sweep.csv"], "--out"),
    (["bat-sweep", "--out", "/proc/sweep.csv"], "--out"),
    (["bat-sweep", "--out", "sweep.txt"], "--out"),
    (["bat-sweep", "--resume", "/nonexistent.csv"], "--resume"),
    # wingbeat
    (["wingbeat", "--model", "nope"], "model"),
    (["wingbeat", "--model", MODEL, "--samples", "2"], "samples"),
    (["wingbeat", "--model", MODEL, "--wingbeats", "0"], "wingbeats"),
    (["wingbeat", "--model", MODEL, "--wingbeats", "1000000000"], "wingbeats"),
    (["wingbeat", "--model", MODEL, "--frequency", "-5"], "frequency"),
    (["wingbeat", "--model", MODEL, "--kinematics", "/nonexistent.csv"], "kinematics"),
    (["wingbeat", "--model", MODEL, "--csv", "table.txt"], "--csv"),
    (["wingbeat", "--model", MODEL, "--speed", "nan"], "speed"),
    (["wingbeat", "--model", MODEL, "--body-pitch", "inf"], "body_pitch"),
    (["wingbeat", "--model", MODEL, "--climb-angle", "nan"], "climb_angle"),
    (["wingbeat", "--model", MODEL, "--stroke-plane-angle", "inf"], "stroke_plane_angle"),
    (["wingbeat", "--model", MODEL, "--body", "bogus"], "--body"),
    (["wingbeat"], "--model"),
    # cockatoo
    (["cockatoo", "--samples", "1"], "samples"),
    (["cockatoo", "--speed", "-1"], "speed"),
    (["cockatoo", "--pectoralis-mass", "-1"], "pectoralis_mass"),
    (["cockatoo", "--roll-inertia", "0"], "roll_inertia"),
    (["cockatoo", "--span", "-1"], "span"),
    (["cockatoo", "--downstroke-fraction", "2"], "downstroke_fraction"),
    (["cockatoo", "--centripetal-acceleration", "nan"], "centripetal_acceleration"),
    (["cockatoo", "--roll", "nan"], "roll"),
    (["cockatoo", "--model", MODEL], "model"),
    (["cockatoo", "--kinematics", "/nonexistent.toml"], "kinematics"),
    (["cockatoo", "--plot", "figure.txt"], "--plot"),
    # validate
    (["validate", "--check", "bogus"], "--check"),
    (["validate", "--bogus"], "--bogus"),
    # trim
    (["trim", "--free", "x,q"], "free"),
    (["trim", "--speed", "nan"], "speed"),
    (["trim", "--samples", "3"], "samples"),
    (["trim", "--tolerance", "-1"], "tolerance"),
    (["trim", "--model", "nope"], "model"),
    (["trim", "--guess", "frequency=abc"], "--guess"),
    (["trim", "--solve", "frequency"], "solve"),
    (["trim", "--bogus"], "--bogus"),
    (["trim", "--speed", "1", "--speed-step", "nan"], "--speed-step"),
    # resonance
    (["resonance", "--points", "0"], "points"),
    (["resonance", "--frequency-min", "0"], "frequency_min"),
    (["resonance", "--frequency-min", "1.3", "--frequency-max", "1.2"], "frequency_max"),
    (["resonance", "--wingbeats", "2", "--measure-wingbeats", "3"], "measure_wingbeats"),
    (["resonance", "--accuracy", "-1"], "accuracy"),
    (["resonance", "--stiffness", "nan"], "stiffness"),
    (["resonance", "--elements", "0"], "elements"),
    (["resonance", "--model", "nope"], "model"),
    (["resonance", "--plot", "f.txt"], "--plot"),
    # hover-control
    (["hover-control", "--wingbeats", "0"], "wingbeats"),
    (["hover-control", "--perturb-x", "nan"], "perturb_x"),
    (["hover-control", "--perturb-x", "1"], "perturb_x"),
    (["hover-control", "--perturb-pitch", "nan"], "--perturb-pitch"),
    (["hover-control", "--perturb-pitch", "90"], "perturb_pitch"),
    (["hover-control", "--perturb-x", "0", "--perturb-pitch", "0"], "perturb_x"),
    (["hover-control", "--accuracy", "-1"], "accuracy"),
    (["hover-control", "--model", "nope"], "model"),
    (["hover-control", "--plot", "f.txt"], "--plot"),
    # markers
    (["markers", "--model", MODEL, "--markers", "/nonexistent.csv", "--out", "k.csv"],
     "--markers"),
    (["markers", "--model", MODEL, "--markers", "m.csv", "--out", "k.txt"], "--out"),
    (["markers", "--model", MODEL, "--markers", "m.csv", "--out", "k.csv", "--order", "0"],
     "--order"),
    (["markers", "--model", MODEL, "--markers", "m.csv", "--out", "k.csv",
      "--frequency", "-1"], "--frequency"),
    (["markers", "--model", MODEL, "--markers", "m.csv", "--out", "k.csv",
      "--outlier-threshold", "nan"], "--outlier-threshold"),
    (["markers", "--model", MODEL, "--markers", "m.csv", "--out", "k.csv", "--body", "x"],
     "--body"),
    (["markers", "--model", MODEL], "--markers"),
    (["markers", "--model", "nope", "--markers", "m.csv", "--out", "k.csv"], "model"),
    # write-sdf, models
    (["write-sdf", "/nonexistent"], "/nonexistent"),
    (["write-sdf", "/proc"], "/proc/model.toml"),
    (["models", "--bogus"], "--bogus"),
]


def _norm(text: str) -> str:
    return text.replace("-", "_").lower()


def _check_refusal(capsys, argv, name):
    try:
        code = main(argv)
    except SystemExit as exc:       # argparse errors
        code = exc.code
    out, err = capsys.readouterr()
    assert code == EXIT_USAGE, (code, err, out[:200])
    assert err.count("\n") == 1 and err.endswith("\n"), err
    assert "Traceback" not in err and "nan" not in out.lower()
    assert _norm(name.lstrip("-")) in _norm(err), err
    return err


def test_every_subcommand_is_in_the_catalogue():
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    assert set(sub.choices) == {argv[0] for argv, _ in CLI_CASES}


@pytest.mark.parametrize("argv, name", CLI_CASES, ids=[" ".join(a) for a, _ in CLI_CASES])
def test_cli_refuses(capsys, tmp_path, monkeypatch, argv, name):
    monkeypatch.chdir(tmp_path)
    _check_refusal(capsys, argv, name)


def test_existing_out_is_kept_without_overwrite(capsys, tmp_path):
    out = tmp_path / "sweep.csv"
    out.write_text("precious\n")
    _check_refusal(capsys, ["bat-sweep", "--out", str(out)], "--out")
    assert out.read_text() == "precious\n"


def test_partial_file_of_an_interrupted_sweep_is_not_overwritten(capsys, tmp_path):
    (tmp_path / "sweep.csv.partial").write_text("rows\n")
    err = _check_refusal(capsys, ["bat-sweep", "--out", str(tmp_path / "sweep.csv")], "--out")
    assert "--resume" in err


@pytest.mark.parametrize("text", ["", "a,b\n1,2\n", ",".join(batsweep.COLUMNS[:-1]) + "\n"])
def test_resume_file_of_another_table_is_refused(capsys, tmp_path, text):
    f = tmp_path / "other.csv.partial"
    f.write_text(text)
    _check_refusal(capsys, ["bat-sweep", "--resume", str(f)], "--resume")


def test_resume_file_of_another_seed_is_refused(capsys, tmp_path):
    f = tmp_path / "sweep.csv.partial"
    row = {k: "" for k in batsweep.COLUMNS}
    row.update(speed_nominal="4.4", run="-1", seed="5", speed="4.4", trim_converged="True")
    f.write_text(",".join(batsweep.COLUMNS) + "\n" + ",".join(row.values()) + "\n")
    err = _check_refusal(capsys, ["bat-sweep", "--speeds", "4.4", "--resume", str(f)], "seed")
    assert "line 2" in err


# ----------------------------------------------------------------- model files
# (what to replace in the hummingbird's model.toml or SDF, the name the message must give)
MODEL_EDITS = {
    "body mass zero": ('mass = { value = 4.648434e-3, unit = "kg"',
                       'mass = { value = 0.0, unit = "kg"', "mass"),
    "body mass negative": ('mass = { value = 4.648434e-3, unit = "kg"',
                           'mass = { value = -4.6e-3, unit = "kg"', "mass"),
    "body mass NaN": ('mass = { value = 4.648434e-3, unit = "kg"',
                      'mass = { value = nan, unit = "kg"', "mass"),
    "mass a string": ('mass = { value = 4.648434e-3, unit = "kg"',
                      'mass = { value = "heavy", unit = "kg"', "mass"),
    "mass in stone": ('mass = { value = 4.648434e-3, unit = "kg"',
                      'mass = { value = 4.6, unit = "stone"', "unit"),
    "wing mass zero": ('mass = { value = 1.20783e-4, unit = "kg"',
                       'mass = { value = 0.0, unit = "kg"', "mass"),
    "inertia triangle": ("inertia = { value = [2.23e-8, 1.21891144685e-9, 2.34585199469e-8]",
                         "inertia = { value = [2.23e-8, 1.21891144685e-9, 9.0e-8]", "inertia"),
    "ball joint": ('type = "revolute"\nparent = "body"', 'type = "ball"\nparent = "body"',
                   "type"),
    "prismatic stroke": ('type = "revolute"\nparent = "body"',
                         'type = "prismatic"\nparent = "body"', "prismatic"),
    "limits NaN": ("axis = [0, 0, -1]", 'axis = [0, 0, -1]\nlimits = { value = [nan, 1.0], '
                   'unit = "rad", source = "test" }', "limits"),
    "limits reversed": ("axis = [0, 0, -1]", 'axis = [0, 0, -1]\nlimits = { value = [1.0, '
                        '-1.0], unit = "rad", source = "test" }', "limits"),
    "broken TOML": ("[model]", "[model", "TOML"),
    "r2 above 1": ("r2 = { value = 0.50", "r2 = { value = 1.50", "r2"),
    "weight not m g": ("weight = { value = 0.048,", "weight = { value = 0.48,", "weight"),
    "no source": ('source = "I&L 2018, A9: f = 41 Hz"', 'source = ""', "source"),
    "weight in stone": ('weight = { value = 0.048, unit = "N"',
                        'weight = { value = 0.048, unit = "stone"', "unit"),
}


@pytest.mark.parametrize("sdf", ["", "not xml <<<"])
def test_hover_runs_on_model_toml_not_on_a_stale_sdf(capsys, tmp_path, sdf):
    """The plant comes from model.toml (the pipeline's Model): a broken or stale SDF file
    beside it is refused in one line saying to regenerate it (never silently used), and an
    edited model.toml, its SDF regenerated, changes the result."""
    args = ["hover", "--samples", "40", "--elements", "10", "--json"]
    assert main([*args, "--model", MODEL]) == 0
    ref = json.loads(capsys.readouterr().out)
    path = _edited_model(tmp_path / "sdf", None, sdf)
    assert main([*args, "--model", str(path)]) == 2
    err = capsys.readouterr().err
    assert "write-sdf" in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    path = _edited_model(tmp_path / "toml", 'length = { value = 0.0514, unit = "m"',
                         'length = { value = 0.058, unit = "m"')   # longer wings
    assert main([*args, "--model", str(path)]) == 0
    got = json.loads(capsys.readouterr().out)["power_w_per_kg"]
    assert got["profile"] > 1.2 * ref["power_w_per_kg"]["profile"]   # ~ R^3 at equal area


def _edited_model(tmp_path, before, after):
    d = tmp_path / MODEL
    shutil.copytree(models_directory() / MODEL, d)
    if before is None:
        (d / f"{MODEL}.sdf").write_text(after)
    else:
        p = d / "model.toml"
        text = p.read_text()
        assert before in text
        p.write_text(text.replace(before, after, 1))
        # the SDF regenerated where the edit leaves a description, so that the error under
        # test is the edit's own and not the (then stale) SDF's
        from flight_systems.models.description import read_model
        from flight_systems.models.sdf import write_sdf
        try:
            write_sdf(read_model(d, check_sdf=False, force=True))
        except (ValueError, FileNotFoundError):
            pass
    return d / "model.toml"


@pytest.mark.parametrize("case", MODEL_EDITS)
def test_bad_model_file_is_refused_by_hover(capsys, tmp_path, case):
    before, after, name = MODEL_EDITS[case]
    path = _edited_model(tmp_path, before, after)
    _check_refusal(capsys, ["hover", "--model", str(path), "--samples", "20"], name)


@pytest.mark.parametrize("case", [c for c, (b, _, _) in MODEL_EDITS.items()
                                  if b is not None and c not in ("prismatic stroke", "weight not m g",
                                                                 "r2 above 1", "no source",
                                                                 "weight in stone")])
def test_bad_model_file_is_refused_by_load_model(tmp_path, case):
    before, after, name = MODEL_EDITS[case]
    with pytest.raises(ValueError) as exc:
        load_description(_edited_model(tmp_path, before, after))
    assert "\n" not in str(exc.value) and _norm(name) in _norm(str(exc.value))


def test_toml_unit_grams_is_converted(tmp_path):
    path = _edited_model(tmp_path, 'mass = { value = 4.648434e-3, unit = "kg"',
                         'mass = { value = 4.648434, unit = "g"')
    assert load_model(path).total_mass == pytest.approx(load_model(MODEL).total_mass, rel=1e-12)


def test_analysis_table_units_are_converted(tmp_path):
    path = _edited_model(tmp_path / "a", 'weight = { value = 0.048, unit = "N"',
                         'weight = { value = 48.0, unit = "mN"')
    assert load_model(path).weight == pytest.approx(0.048, rel=1e-12)
    path = _edited_model(tmp_path / "b", 'value = 41.0, unit = "Hz"', 'value = 41.0, unit = "1/s"')
    assert load_model(path).kinematics.wingbeat_frequency == 41.0


# ----------------------------------------------------------------- kinematics tables
def _harmonic_rows(n=9):
    t = np.arange(n) / ((n - 1) * 41.0)
    s = -1.29 * np.cos(2 * np.pi * 41.0 * t)
    return [f"{float(ti)!r},{float(si)!r},0.0,1.57" for ti, si in zip(t, s)]


CSV_CASES = {
    "duplicate column": ("time,stroke,stroke,pitch", None, "column 3"),
    "unknown column": ("time,stroke,deviation,pitch,flap", None, "flap"),
    "missing joint": ("time,stroke,deviation", None, "pitch"),
    "no time column": ("t,stroke,deviation,pitch", None, "time"),
    "bad unit": ("time,stroke [furlong],deviation,pitch", None, "furlong"),
    "not a number": (None, (3, "0.1,abc,0,1.57"), "column 2"),
    "NaN value": (None, (3, "0.1,nan,0,1.57"), "column 2"),
    "time not increasing": (None, (3, "0.0,0.1,0,1.57"), "line 5"),
    "too few rows": (None, "short", "4"),
    "ragged row": (None, (3, "0.1,0.2"), "line 5"),
}


def _csv(tmp_path, header, change):
    rows = _harmonic_rows()
    if change == "short":
        rows = rows[:3]
    elif change is not None:
        rows[change[0]] = change[1]
    p = tmp_path / "wingbeat.csv"
    p.write_text("\n".join([header or "time,stroke,deviation,pitch", *rows]) + "\n")
    return p


@pytest.mark.parametrize("case", CSV_CASES)
def test_bad_kinematics_table_names_file_line_and_column(capsys, tmp_path, case):
    header, change, where = CSV_CASES[case]
    p = _csv(tmp_path, header, change)
    err = _check_refusal(capsys, ["wingbeat", "--model", MODEL, "--kinematics", str(p)],
                         "wingbeat.csv")
    assert where in err


def test_kinematics_table_with_bom_and_crlf_is_read(tmp_path):
    rows = ["time,stroke,deviation,pitch", *_harmonic_rows()]
    p = tmp_path / "bom.csv"
    p.write_bytes(("\ufeff" + "\r\n".join(rows) + "\r\n").encode("utf-8"))
    q = tmp_path / "plain.csv"
    q.write_text("\n".join(rows) + "\n")
    joints = load_description(MODEL).joint_names
    t = np.linspace(0, 1 / 41.0, 7)
    a = load_kinematics_csv(p, joints).evaluate(t)
    b = load_kinematics_csv(q, joints).evaluate(t)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))


# ----------------------------------------------------------------- public API
API_CASES = [
    (lambda: batsweep.simulate(speeds=(4.4, 4.4)), "speeds"),
    (lambda: batsweep.simulate(speeds=()), "speeds"),
    (lambda: batsweep.simulate(seed=-1), "seed"),
    (lambda: batsweep.simulate(monte_carlo=1.5), "monte_carlo"),
    (lambda: batsweep.simulate(workers=0), "workers"),
    (lambda: batsweep.simulate(max_restarts=-1), "max_restarts"),
    (lambda: batsweep.simulate(timeout=0), "timeout"),
    (lambda: batsweep.simulate(out="sweep.txt"), "out"),
    (lambda: batsweep.simulate(resume="/nonexistent.csv"), "resume"),
    (lambda: batsweep.power_at_speed(speed=4.7, seed=-1), "seed"),
    (lambda: batsweep.power_at_speed(speed=99.0), "speed"),
    (lambda: runner.check_output("out", "/nonexistent/x.csv", overwrite=False), "out"),
    (lambda: TabulatedKinematics([0.0, 1.0], {"j": [0.0, 1.0]}), "4 time samples"),
    (lambda: TabulatedKinematics([0.0, 1.0, 0.5, 2.0], {"j": [0.0] * 4}), "time"),
    (lambda: TabulatedKinematics(np.arange(5.0), {"j": np.arange(5.0)}, ends="wrap"), "ends"),
    (lambda: load_kinematics_csv("/nonexistent.csv"), "kinematics file"),
    (lambda: FourierSeries(-1.0), "wingbeat_frequency"),
    (lambda: load_model("nope"), "model"),
    (lambda: load_description("nope"), "model"),
]


@pytest.mark.parametrize("call, name", API_CASES, ids=[n + str(i) for i, (_, n) in
                                                      enumerate(API_CASES)])
def test_api_refuses(tmp_path, monkeypatch, call, name):
    monkeypatch.chdir(tmp_path)
    with pytest.raises((ValueError, FileNotFoundError)) as exc:
        call()
    msg = str(exc.value)
    assert "\n" not in msg and _norm(name) in _norm(msg), msg


def test_catalogue_size():
    n = (len(CLI_CASES) + len(MODEL_EDITS) + len(CSV_CASES) + len(API_CASES))
    assert n >= 80


# ----------------------------------------------------------------- exit statuses
def test_failed_runs_give_the_documented_exit_status(capsys, monkeypatch):
    """A sweep whose runs failed keeps their rows and exits 3 (documented in --help)."""
    rows = [{"speed_nominal": 4.4, "run": -1, "error": "RuntimeError: boom"}]
    monkeypatch.setattr(batsweep, "simulate", lambda **kw: batsweep.SweepResult(
        rows=rows, trims={}, seed=0, monte_carlo=0))
    assert main(["bat-sweep", "--speeds", "4.4"]) == runner.EXIT_RUNS_FAILED
    assert "boom" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["bat-sweep", "--help"])
    assert re.search(r"3 some runs\s+failed", capsys.readouterr().out)


# ----------------------------------------------------------------- JSON
def _strict_json(text):
    def refuse(token):
        raise AssertionError(f"JSON holds {token}")
    return json.loads(text, parse_constant=refuse)


def test_json_writes_non_finite_numbers_as_null_with_a_warning():
    d = _strict_json(safejson.dumps({"a": {"b": float("nan")}, "c": [1.0, np.inf],
                                     "warnings": ["earlier"]}))
    assert d["a"]["b"] is None and d["c"] == [1.0, None]
    assert d["warnings"][0] == "earlier" and any("a.b" in w for w in d["warnings"])
    assert any("c[1]" in w for w in d["warnings"])


def test_sweep_of_one_run_says_its_std_needs_two(capsys):
    code = main(["bat-sweep", "--speeds", "4.7", "--monte-carlo", "1", "--samples", "16",
                 "--json"])
    d = _strict_json(capsys.readouterr().out)
    assert code == 0 and d["power_total"]["4.7"]["std"] is None
    assert d["power_total"]["4.7"]["mean"] is not None
    assert any("at least 2" in w for w in d["warnings"])
