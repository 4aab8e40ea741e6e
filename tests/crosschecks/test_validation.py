"""Validation against public data (flight_systems.crosschecks.validation): the metrics on
synthetic traces with closed-form answers, the reference readers' invariants, and the two
bundled cases' figures at the defaults held to what was measured (a few seconds)."""

import numpy as np
import pytest

from flight_systems.crosschecks import validation as V


def _traces(fx, fz, power=None, n=None):
    n = len(fz) if n is None else n
    return V.Traces(phase=np.arange(n) / n, fx=None if fx is None else np.asarray(fx, float),
                    fz=np.asarray(fz, float),
                    power=None if power is None else np.asarray(power, float))


PHASE = np.arange(200) / 200
REF = _traces(np.cos(2 * np.pi * PHASE), 1.0 + np.sin(2 * np.pi * PHASE),
              power=1.0 + 0.5 * np.cos(2 * np.pi * PHASE))


def test_identical_traces_give_zero_error_and_unit_ratios():
    m = V.trace_metrics(REF, REF)
    assert m["K"] == 0.0
    assert m["mean_force_ratio"] == pytest.approx(1.0, abs=1e-15)
    assert m["power_ratio"] == pytest.approx(1.0, abs=1e-15)
    assert m["correlation"] == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("s", [0.5, 0.8, 1.3])
def test_scaled_traces_give_k_equal_to_the_scale_error(s):
    model = _traces(s * REF.fx, s * REF.fz, power=s * REF.power)
    m = V.trace_metrics(model, REF)
    # K = sum <|s - 1||F|> / sum <|F|> = |s - 1| for any traces
    assert m["K"] == pytest.approx(abs(s - 1.0), rel=1e-12)
    assert m["mean_force_ratio"] == pytest.approx(s, rel=1e-12)
    assert m["power_ratio"] == pytest.approx(s, rel=1e-12)
    assert m["correlation_fx"] == pytest.approx(1.0, abs=1e-12)


def test_offset_and_phase_shift_closed_forms():
    # a constant 0.1 on F_z alone: K = 0.1 / (<|cos|> + <|1 + sin|>) = 0.1 / (2/pi + 1)
    model = _traces(REF.fx, REF.fz + 0.1, power=REF.power)
    assert V.trace_metrics(model, REF)["K"] == pytest.approx(0.1 / (2 / np.pi + 1), rel=1e-3)
    # a sinusoid delayed by a fraction d of the period: Pearson r = cos(2 pi d) exactly
    for d in (0.05, 0.125, 0.25):
        shifted = _traces(None, 1.0 + np.sin(2 * np.pi * (PHASE - d)))
        r = V.trace_metrics(shifted, _traces(None, REF.fz))["correlation_fz"]
        assert r == pytest.approx(np.cos(2 * np.pi * d), abs=1e-12)


def test_mean_part_of_k_closed_forms_and_bound():
    """K_mean: zero for equal means; the whole of K for a constant offset (the error never
    changes sign); |s − 1| |⟨F_z⟩| / scale for scaled traces (⟨F_x⟩ = 0 here); and never
    above K (the triangle inequality), here on random traces."""
    assert V.trace_metrics(REF, REF)["K_mean"] == 0.0
    offset = V.trace_metrics(_traces(REF.fx, REF.fz + 0.1, power=REF.power), REF)
    assert offset["K_mean"] == pytest.approx(offset["K"], rel=1e-12)
    scale = np.mean(np.abs(REF.fx)) + np.mean(np.abs(REF.fz))
    m = V.trace_metrics(_traces(0.7 * REF.fx, 0.7 * REF.fz, power=REF.power), REF)
    assert m["K_mean"] == pytest.approx(0.3 * np.mean(REF.fz) / scale, rel=1e-9)
    rng = np.random.default_rng(4)
    for _ in range(20):
        ref = _traces(rng.normal(size=50), rng.normal(0.3, 1.0, size=50))
        model = _traces(rng.normal(size=50), rng.normal(size=50))
        m = V.trace_metrics(model, ref)
        assert 0.0 <= m["K_mean"] <= m["K"] + 1e-15


def test_reference_without_horizontal_force_uses_vertical_only():
    ref = _traces(None, REF.fz)
    model = _traces(np.full(200, 5.0), 0.9 * REF.fz)     # its F_x is not compared
    m = V.trace_metrics(model, ref)
    assert m["K"] == pytest.approx(0.1, rel=1e-12) and m["correlation_fx"] is None
    assert m["power_ratio"] is None


def test_mismatched_or_non_finite_traces_are_refused():
    with pytest.raises(ValueError, match="same phases"):
        V.trace_metrics(_traces(None, np.ones(10)), _traces(None, np.ones(20)))
    bad = _traces(REF.fx, np.where(PHASE > 0.5, np.nan, REF.fz), power=REF.power)
    with pytest.raises(ValueError, match="non-finite"):
        V.trace_metrics(bad, REF)
    with pytest.raises(ValueError, match="all zero"):
        V.trace_metrics(_traces(None, np.zeros(8)), _traces(None, np.zeros(8)))


def test_phase_average_recovers_a_periodic_trace_from_uneven_samples():
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0.0, 4.0, 3000))
    f = lambda x: np.sin(2 * np.pi * x) + 0.3 * np.cos(4 * np.pi * x)   # noqa: E731
    avg = V.phase_average(t, f(t), PHASE, range(1, 4))
    assert np.max(np.abs(avg - f(PHASE))) < 2e-3       # linear interpolation's error
    with pytest.raises(ValueError, match="does not cover"):
        V.phase_average(t[t < 2.5], f(t[t < 2.5]), PHASE, range(1, 4))


def test_wang_drag_sign_rule_rebuilds_a_continuous_horizontal_force(tmp_path):
    """A synthetic horizontal force written as drag (sign flipped every half-stroke), with
    the times near each reversal jittered as a digitiser does, comes back unchanged."""
    rng = np.random.default_rng(7)
    t = np.sort(np.concatenate([np.linspace(0, 4, 400), rng.uniform(0, 4, 100)]))
    # a force whose drag is negative just before and positive just after each reversal
    fx = np.sin(2 * np.pi * t) + 0.4 * np.cos(2 * np.pi * t)
    sign = np.where(np.floor(2 * t) % 2 == 0, 1.0, -1.0)
    drag = fx * sign
    jitter = np.where(np.abs(2 * t - np.round(2 * t)) < 0.01, rng.uniform(-0.004, 0.004, t.size),
                      0.0)
    lift = np.column_stack([t, np.ones_like(t)])
    for name, data in (("lift.csv", lift), ("drag.csv", np.column_stack([t + jitter, drag]))):
        np.savetxt(tmp_path / name, data, delimiter=",", header="t,v", comments="# x\n")
    case = {"reference": {"lift_file": "lift.csv", "drag_file": "drag.csv", "lift_scale": 1.0,
                          "drag_scale": 1.0, "cycles": [1, 4], "reversal_window": 0.01}}
    out = V.wang2004_reference(tmp_path, PHASE, case)
    assert np.max(np.abs(out.fx - (np.sin(2 * np.pi * PHASE) + 0.4 * np.cos(2 * np.pi * PHASE)))) \
        < 0.03
    assert out.power == pytest.approx(out.fx * np.sin(2 * np.pi * PHASE))


def test_bundled_references_hold_their_invariants():
    case = V.read_case(V.CASES_DIRECTORY / "wang2004_hover")
    ref = V.wang2004_reference(case["folder"], PHASE, case)
    # drag opposes the motion: at mid-downstroke (t/T = 1/4, moving towards -x) F_x > 0
    assert ref.fx[50] > 0.5 and ref.fx[150] < -0.5
    assert ref.fz.mean() > 0.0 and ref.power.mean() > 0.0
    # Yeo et al.: the nine tap areas tile the planform (two digitisations agree to 0.2 %)
    import tomllib
    from flight_systems.models.model import load_model
    folder = V.CASES_DIRECTORY / "yeo2011_forward"
    taps = tomllib.loads((folder / "taps.toml").read_text())["taps"]
    area = sum(t["area"]["value"] for t in taps.values())
    wing = load_model(folder).lifting_surfaces()[0]
    assert area == pytest.approx(float(np.sum(wing.chord_length * wing.width)), rel=2e-3)


def test_model_stroke_power_is_the_joints_aerodynamic_power():
    """-F_x x' of the plate (model_traces) equals the stroke joint's tau_aero q' from the
    driver's inverse dynamics (a second computation of the same power)."""
    from flight_systems.wingbeat.pipeline import simulate
    case = V.read_case(V.CASES_DIRECTORY / "wang2004_hover")
    r = simulate(model=V.CASES_DIRECTORY / "wang2004_hover", samples=40)
    tr = V.model_traces(r, case)
    j = r.joint_names.index("stroke")
    p = r.torque_parts["aerodynamic"][:, j] * r.v[:, j]
    u = np.max(np.abs(r.v[:, j]))
    from flight_systems.models.model import load_model
    m = load_model(V.CASES_DIRECTORY / "wang2004_hover")
    q = 0.5 * m.aero_settings().air_density * u ** 3 * 0.05 * 0.5
    assert tr.power == pytest.approx(p / q, rel=1e-9, abs=1e-12)


def test_bad_case_folders_name_the_problem(tmp_path):
    with pytest.raises(FileNotFoundError, match="no case.toml"):
        V.read_case(tmp_path)
    (tmp_path / "case.toml").write_text('[reference]\nloader = "mine"\n')
    with pytest.raises(ValueError, match="loader = 'mine' is not allowed"):
        V.read_case(tmp_path)
    with pytest.raises(FileNotFoundError, match="not a bundled case"):
        V.validate(cases=["nonesuch"])


# The figures measured at the defaults (and each term off) on 2026-12-22; they move only if
# the blade-element model, its defaults or the data change. The integrator plays no part
# (held body, batch path, the Wagner lag's periodic state in closed form), so +-0.005
# absolute catches any change of half a per cent and stays above the CPU-to-CPU spread.
MEASURED = {
    "wang2004_hover": {
        "defaults": dict(K=0.253, K_mean=0.096, mean_force_ratio=0.841, power_ratio=0.812,
                         correlation=0.940),
        "rotational off": dict(K=0.345, mean_force_ratio=0.841, correlation=0.917),
        "added mass off": dict(K=0.443, correlation=0.774),
        "Wagner lag off": dict(K=0.353, mean_force_ratio=1.469, power_ratio=0.868),
        "induced flow off": dict(K=0.272, power_ratio=0.767),
    },
    "yeo2011_forward": {
        "defaults": dict(K=0.395, K_mean=0.368, correlation=0.987),
        "Wagner lag off": dict(K=0.371, correlation=0.997),
    },
}
TOLERANCE = 0.005


@pytest.fixture(scope="module")
def measured():
    return V.validate()


def test_bundled_cases_reproduce_the_measured_figures(measured):
    res = measured
    for case, rows in MEASURED.items():
        got = {r["variant"]: r for r in res["cases"][case]["rows"]}
        for variant, figures in rows.items():
            for key, value in figures.items():
                assert got[variant][key] == pytest.approx(value, abs=TOLERANCE), \
                    (case, variant, key)
    # the targets, honestly: the defaults miss them on both cases (README)
    wang = res["cases"]["wang2004_hover"]["targets_met"]
    assert wang == {"K": False, "mean_vertical_force": False, "power": False}
    assert res["cases"]["yeo2011_forward"]["targets_met"]["power"] is None


def test_wang_case_with_only_the_translational_force_is_the_quasi_steady_closed_form():
    """With every unsteady term and the induced flow off, the plate's force coefficients are
    the default curves at Wang et al.'s angle of attack: alpha = pi - theta while the plate
    moves towards -x (first half-stroke), theta after, theta = pi/2 + (pi/4) sin 2 pi f t;
    C_z = (U/U_max)^2 1.6 sin 2 alpha, C_x = (U/U_max)^2 (1.135 - 1.05 cos 2 alpha) against
    the motion (Fan et al. 2022's flat plate). This pins the case folder's geometry, signs
    and kinematics to the paper's formulas, independently of the reference data."""
    keys = dict(rotational=False, added_mass=False, circulation_lag="none", induced="none")
    _, m = V.case_traces(V.CASES_DIRECTORY / "wang2004_hover", keys=keys, samples=64)
    w = 2 * np.pi * m.phase
    theta = np.pi / 2 + np.pi / 4 * np.sin(w)
    xdot = -np.sin(w)                               # U / U_max
    alpha = np.where(xdot < 0, np.pi - theta, theta)
    cz = xdot ** 2 * 1.6 * np.sin(2 * alpha)
    cx = xdot ** 2 * (1.135 - 1.05 * np.cos(2 * alpha)) * -np.sign(xdot)
    assert m.fz == pytest.approx(cz, abs=1e-9)
    assert m.fx == pytest.approx(cx, abs=1e-9)


def test_undefined_figures_are_none_not_nan_and_samples_are_checked():
    flat = _traces(None, np.ones(16))
    zero_mean = _traces(None, np.sin(2 * np.pi * np.arange(16) / 16))
    m = V.trace_metrics(flat, zero_mean)
    assert m["mean_force_ratio"] is None            # reference mean 0 (to rounding): no ratio
    assert m["correlation"] is None and m["correlation_fz"] is None   # a constant trace
    assert V.targets_met({"K": 0.1, "mean_force_ratio": None})["mean_vertical_force"] is None
    with pytest.raises(ValueError, match="samples"):
        V.case_traces(V.CASES_DIRECTORY / "wang2004_hover", samples=2)


def test_validate_command_prints_the_public_data_table(measured, capsys, monkeypatch):
    """``flight-systems validate --check public`` (the table; --json: finite numbers, the
    undefined ones null). The figures are the fixture's, so the cases run once."""
    import json
    from flight_systems.cli.main import main
    monkeypatch.setattr(V, "validate", lambda: measured)
    assert main(["validate", "--check", "public"]) == 0
    out = capsys.readouterr().out
    assert "wang2004_hover" in out and "yeo2011_forward" in out and "NOT met" in out
    assert main(["validate", "--check", "public", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    # JSON cannot carry NaN: the writer turns a non-finite number into null and names it in
    # the record's warnings, so no warnings means every number was finite
    assert "warnings" not in record, record.get("warnings")
    data = record["public"]
    assert data["cases"]["yeo2011_forward"]["rows"][0]["power_ratio"] is None
