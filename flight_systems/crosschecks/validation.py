"""Validation of the blade-element aerodynamics against public data, at the defaults.

Each case is data in ``flight_systems/crosschecks/cases/<case>/``: a ``model.toml`` and a
``kinematics.toml`` (the experiment's geometry and motion, every value with its source; no
``[aerodynamics]`` key but the air density, so the case runs at the library's defaults,
chosen by :meth:`~flight_systems.models.model.Model.with_regime_defaults`) and the reference
as CSV files whose header says where the numbers come from and their units. No coefficient
is fitted to a case. :data:`CASES`:

- ``wang2004_hover``: the two-dimensional hovering plate of Wang, Birch & Dickinson 2004
  (J. Exp. Biol. 207: 449-460): a flat plate on a straight stroke x = (A0/2) cos 2πft,
  A0/c = 2.8, pitching about mid-chord as α = π/2 + (π/4) sin 2πft, Re = 75; the lift and
  drag traces of their Fig. (as digitised by Li, Dong & Liu 2015 and stored in
  barbagroup/petibm-examples), given over 4 wingbeats normalised by the quasi-steady maxima
  1.2 and 1.4 × ½ρU_max²c. Hovering; time-resolved horizontal and vertical force; the
  stroke power P = −F_x ẋ follows from the drag trace and the prescribed motion (the
  reference has no pitching moment, so the pitch joint's power is not compared).
- ``yeo2011_forward``: the rigid flapping wing pair of Yeo, Atkins & Shyy 2011 (AIAA
  2011-1201) in a 2.9 m/s stream, 3.3 Hz, zero incidence, no pitching (advance ratio 2.7,
  reduced frequency 0.15): the lift formed from nine digitised pressure-tap traces (stored
  in camUrban/PteraSoftware) as L = 2 cos φ Σ p_i A_i. Forward flight; vertical force only
  (no horizontal force, no power).

Metrics (:func:`trace_metrics`), over one wingbeat sampled at the same phases in the model
and the reference, with ⟨·⟩ the average over the wingbeat:

- K = (⟨|F_x − F_x,ref|⟩ + ⟨|F_z − F_z,ref|⟩) / (⟨|F_x,ref|⟩ + ⟨|F_z,ref|⟩), the
  issue's trace error, summed over the components the reference has (only F_z for a
  reference without a horizontal force: then K = ⟨|ΔF_z|⟩ / ⟨|F_z,ref|⟩);
- K_mean = (|⟨F_x⟩ − ⟨F_x,ref⟩| + |⟨F_z⟩ − ⟨F_z,ref⟩|) / (⟨|F_x,ref|⟩ + ⟨|F_z,ref|⟩), the
  part of K the cycle-mean error alone forces: ⟨|d|⟩ ≥ |⟨d⟩| (the triangle inequality), so
  K ≥ K_mean whatever the traces' shapes, and a model whose mean force is zero has
  K ≥ |⟨F_z,ref⟩| / ⟨|F_z,ref|⟩ on a lift-only reference;
- mean-force ratio ⟨F_z⟩ / ⟨F_z,ref⟩ (vertical force, z up);
- power ratio ⟨P⟩ / ⟨P_ref⟩ (the power the wing puts into the air), when the reference
  has one;
- correlation: Pearson's r of the model's trace against the reference's, per component
  (``correlation_fx``, ``correlation_fz``) and of the components stacked end to end
  (``correlation``: the same traces K compares).

:func:`validate` runs each case at the defaults and with each term switched off
(:data:`TERM_SWITCHES`, through :meth:`~flight_systems.models.model.Model.with_aerodynamics`)
and says which of the issue's targets (:data:`TARGETS`) the defaults meet. A user drops in a
case by adding a folder with a ``case.toml`` (see the two bundled ones) and a reference
loader in :data:`REFERENCE_LOADERS`; :func:`run_case` and :func:`case_traces` take any
folder.
"""

from __future__ import annotations

import csv
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..util.units import quantity
from ..util.validation import require_int_at_least

#: The bundled cases' folder.
CASES_DIRECTORY = Path(__file__).resolve().parent / "cases"
#: The bundled cases, in report order.
CASES = ("wang2004_hover", "yeo2011_forward")
#: Row name → the ``[aerodynamics]`` keys set on the case's model (``{}``: the defaults).
#: Each "off" row switches one term off and leaves the others at their defaults.
TERM_SWITCHES = {
    "defaults": {},
    "rotational off": {"rotational": False},
    "added mass off": {"added_mass": False},
    "Wagner lag off": {"circulation_lag": "none"},
    "induced flow off": {"induced": "none"},
}
#: The issue's targets for the defaults: K at most, |mean-force ratio − 1| and
#: |power ratio − 1| at most.
TARGETS = {"K": 0.25, "mean_vertical_force": 0.10, "power": 0.15}
#: Pascal per inch of water (the pressure unit of the Yeo et al. 2011 traces).
PA_PER_INCH_WATER = 248.84


@dataclass(frozen=True)
class Traces:
    """One wingbeat at the phases ``phase`` = t/T in [0, 1) (n,): horizontal force ``fx``
    (along the stroke or the flight direction, None when not known), vertical force ``fz``
    (z up), power ``power`` the wing puts into the air (None when not known), all in
    ``unit`` (newtons, or a coefficient: what the case's reference gives)."""

    phase: np.ndarray
    fx: np.ndarray | None
    fz: np.ndarray
    power: np.ndarray | None = None
    unit: str = "N"


def _pearson(a: np.ndarray, b: np.ndarray) -> float | None:
    """Pearson's r; None when either trace is constant (r undefined)."""
    a = a - a.mean()
    b = b - b.mean()
    den = float(np.sqrt(np.sum(a * a) * np.sum(b * b)))
    return float(np.sum(a * b) / den) if den > 0.0 else None


def _ratio(mean: float, mean_reference: float, reference: np.ndarray) -> float | None:
    """mean / mean_reference; None when the reference's mean is zero to rounding (below
    1e-12 of its mean magnitude): the ratio is then undefined."""
    if abs(mean_reference) <= 1e-12 * float(np.mean(np.abs(reference))):
        return None
    return mean / mean_reference


def trace_metrics(model: Traces, reference: Traces) -> dict:
    """K, the mean-force and power ratios and the correlations of ``model`` against
    ``reference`` (module docstring), both sampled at the same phases.

    Returns {"K", "K_mean", "mean_force_ratio", "power_ratio" (None without a reference power),
    "correlation", "correlation_fx" (None without a reference F_x), "correlation_fz",
    "mean_fz", "mean_fz_reference", "mean_power", "mean_power_reference"}; a ratio over a
    zero reference mean, or r of a constant trace, is None (undefined, never NaN)."""
    if model.phase.shape != reference.phase.shape or not np.allclose(model.phase,
                                                                       reference.phase):
        raise ValueError("the model's and the reference's traces must be sampled at the same "
                         f"phases: got {model.phase.size} and {reference.phase.size} samples")
    pairs = [(model.fz, reference.fz)]
    if reference.fx is not None:
        if model.fx is None:
            raise ValueError("the reference has a horizontal force and the model none")
        pairs.insert(0, (model.fx, reference.fx))
    for m, r in pairs:
        if not (np.all(np.isfinite(m)) and np.all(np.isfinite(r))):
            raise ValueError("a trace holds a non-finite value: check the case's data")
    error = sum(float(np.mean(np.abs(m - r))) for m, r in pairs)
    scale = sum(float(np.mean(np.abs(r))) for _, r in pairs)
    if scale <= 0.0:
        raise ValueError("the reference's forces are all zero: K is undefined")
    mean_fz, mean_fz_ref = float(np.mean(model.fz)), float(np.mean(reference.fz))
    mean_error = sum(abs(float(np.mean(m)) - float(np.mean(r))) for m, r in pairs)
    out = {"K": error / scale, "K_mean": mean_error / scale,
           "mean_force_ratio": _ratio(mean_fz, mean_fz_ref, reference.fz),
           "power_ratio": None, "mean_power": None, "mean_power_reference": None,
           "correlation": _pearson(np.concatenate([m for m, _ in pairs]),
                                   np.concatenate([r for _, r in pairs])),
           "correlation_fx": (_pearson(model.fx, reference.fx) if reference.fx is not None
                              else None),
           "correlation_fz": _pearson(model.fz, reference.fz),
           "mean_fz": mean_fz, "mean_fz_reference": mean_fz_ref}
    if reference.power is not None:
        if model.power is None:
            raise ValueError("the reference has a power and the model none")
        p, p_ref = float(np.mean(model.power)), float(np.mean(reference.power))
        out.update(power_ratio=_ratio(p, p_ref, reference.power), mean_power=p,
                   mean_power_reference=p_ref)
    return out


# ------------------------------------------------------------------ reading the references
def _read_csv(path: Path) -> tuple:
    """(header names, float array) of a CSV file whose first lines may be '#' comments."""
    if not path.is_file():
        raise FileNotFoundError(f"reference file {str(path)!r} does not exist")
    with path.open(encoding="utf-8") as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))
                if r]
    header, body = rows[0], rows[1:]
    try:
        data = np.array([[float(x) for x in r] for r in body])
    except ValueError as exc:
        raise ValueError(f"reference file {str(path)!r}: {exc}") from None
    if data.ndim != 2 or data.shape[1] != len(header):
        raise ValueError(f"reference file {str(path)!r}: every row must have "
                         f"{len(header)} numbers ({', '.join(header)})")
    return header, data


def phase_average(t_over_T, values, phase, cycles, gap: float = 0.02) -> np.ndarray:
    """The trace (t_over_T, values) averaged over the wingbeats ``cycles`` (e.g. range(1, 4):
    t/T from 1 to 4), each linearly interpolated at ``phase`` (n,) in [0, 1). A digitised
    trace may stop up to ``gap`` wingbeats short of either end: its end value is held."""
    order = np.argsort(t_over_T, kind="stable")
    t, v = np.asarray(t_over_T, float)[order], np.asarray(values, float)[order]
    cycles = list(cycles)
    if not cycles or t[0] > cycles[0] + phase[0] + gap or t[-1] < cycles[-1] + phase[-1] - gap:
        raise ValueError(f"the reference spans t/T = {t[0]:g} to {t[-1]:g}: it does not "
                         f"cover wingbeats {cycles}")
    return np.mean([np.interp(k + phase, t, v) for k in cycles], axis=0)


def wang2004_reference(folder: Path, phase: np.ndarray, case: dict) -> Traces:
    """Wang et al. 2004's lift and drag (``reference_lift.csv``, ``reference_drag.csv``) as
    force coefficients C = F / (½ρU_max² S) at ``phase``, averaged over the wingbeats
    ``case["reference"]["cycles"]`` (the first, a start-up from rest, left out).

    The files give lift/1.2 and drag/1.4 (the quasi-steady maxima: Wang et al. 2004's
    normalisation). Drag opposes the motion: with x = (A0/2) cos 2πft the plate moves
    towards −x in the first half of each wingbeat, so F_x = +D there and −D in the second.
    Near a reversal the digitised times scatter by a few thousandths of a wingbeat; a point
    within ``reversal_window`` of one is given to the half-stroke its drag's sign says
    (the drag turns negative just before each reversal and jumps positive after it).
    Power: P = −F_x ẋ = F_x U_max sin 2πft, as C_P = P / (½ρU_max³ S)."""
    ref = case["reference"]
    lift_scale, drag_scale = float(ref["lift_scale"]), float(ref["drag_scale"])
    window = float(ref["reversal_window"])
    cycles = range(int(ref["cycles"][0]), int(ref["cycles"][1]))
    _, lift = _read_csv(folder / ref["lift_file"])
    _, drag = _read_csv(folder / ref["drag_file"])
    t, d = drag[:, 0], drag[:, 1] * drag_scale
    half = np.floor(2.0 * t)                         # index of the half-stroke by time
    near = np.abs(2.0 * t - np.round(2.0 * t)) < 2.0 * window
    reversal = np.round(2.0 * t)
    half = np.where(near, np.where(d < 0.0, reversal - 1.0, reversal), half)
    fx_raw = np.where(half % 2 == 0, d, -d)
    fx = phase_average(t, fx_raw, phase, cycles)
    fz = phase_average(lift[:, 0], lift[:, 1] * lift_scale, phase, cycles)
    return Traces(phase=phase, fx=fx, fz=fz, power=fx * np.sin(2.0 * np.pi * phase),
                  unit="coefficient")


def yeo2011_reference(folder: Path, phase: np.ndarray, case: dict) -> Traces:
    """Yeo et al. 2011's lift [N] at ``phase``: L = 2 cos φ(t) Σ_i 248.84 p_i(t) A_i over the
    nine taps (``reference_pressures.csv`` [inAq], ``taps.toml``), φ the case's flap angle
    (its ``kinematics.toml``), as the PteraSoftware validation study forms it. No
    horizontal force or power."""
    from ..kinematics.fileformat import load_kinematics

    ref = case["reference"]
    header, p = _read_csv(folder / ref["pressure_file"])
    taps = tomllib.loads((folder / ref["taps_file"]).read_text(encoding="utf-8"))["taps"]
    force = np.zeros(p.shape[0])
    for name, tap in taps.items():
        col = f"{name}_inAq"
        if col not in header:
            raise ValueError(f"{ref['pressure_file']} has no column {col!r} for tap {name!r}")
        area = quantity("area", tap["area"], "area", where=f"taps.toml [taps.{name}] ")
        force += PA_PER_INCH_WATER * p[:, header.index(col)] * area
    kin = load_kinematics(folder / "kinematics.toml", (ref["flap_joint"],))
    f = 1.0 / float(kin.period)
    flap = kin.evaluate(p[:, 0] / f)[0][:, 0]
    lift = 2.0 * np.cos(flap) * force
    t = p[:, 0]
    # one periodic wingbeat: close it at t/T = 1 to interpolate at any phase
    lift_at = np.interp(phase, np.append(t, 1.0), np.append(lift, lift[0]))
    return Traces(phase=phase, fx=None, fz=lift_at, power=None, unit="N")


#: case.toml ``[reference] loader`` → function(folder, phase, case) → :class:`Traces`.
REFERENCE_LOADERS = {"wang2004": wang2004_reference, "yeo2011": yeo2011_reference}


# ------------------------------------------------------------------ the model's side
def read_case(folder) -> dict:
    """A case folder's ``case.toml`` (with ``folder`` added as a Path)."""
    folder = Path(folder)
    path = folder / "case.toml"
    if not path.is_file():
        raise FileNotFoundError(f"case folder {str(folder)!r} has no case.toml")
    case = tomllib.loads(path.read_text(encoding="utf-8"))
    loader = case.get("reference", {}).get("loader")
    if loader not in REFERENCE_LOADERS:
        raise ValueError(f"{str(path)!r}: [reference] loader = {loader!r} is not allowed: "
                         f"choose from {', '.join(REFERENCE_LOADERS)}")
    case["folder"] = folder
    return case


def model_traces(result, case: dict) -> Traces:
    """The model's :class:`Traces` of a :class:`~flight_systems.wingbeat.pipeline.WingbeatResult`
    in the case's units: newtons (``normalise = "none"``) or coefficients over ½ρU_max²S
    (``"max_stroke_speed"``: U_max the largest |rate| of the ``stroke_joint`` (a prismatic
    joint) over the wingbeat, S the wings' planform area, ρ the model's air density). The
    power is the stroke joint's aerodynamic power −F_x ẋ (its τ_aero q̇) when the case
    names a stroke joint."""
    spec = case["model_traces"]
    F = result.aerodynamic_force
    fx, fz = F[:, 0], F[:, 2]
    power = None
    scale, power_scale = 1.0, 1.0
    stroke = spec.get("stroke_joint")
    if stroke is not None:
        xdot = result.v[:, result.joint_names.index(stroke)]
        power = -fx * xdot
    if spec.get("normalise", "none") == "max_stroke_speed":
        from ..models.model import load_model
        model = load_model(case["folder"])
        rho = model.aero_settings().air_density
        area = sum(float(np.sum(s.chord_length * s.width)) for s in model.lifting_surfaces())
        u = float(np.max(np.abs(result.v[:, result.joint_names.index(stroke)])))
        scale, power_scale = 0.5 * rho * u * u * area, 0.5 * rho * u ** 3 * area
    phase = (result.time - result.time[0]) * result.frequency
    return Traces(phase=phase, fx=fx / scale if spec.get("horizontal", True) else None,
                  fz=fz / scale, power=None if power is None else power / power_scale,
                  unit="N" if scale == 1.0 else "coefficient")


def case_traces(folder, *, keys: dict | None = None, samples: int | None = None) -> tuple:
    """(reference, model) :class:`Traces` of one case folder, the model at the defaults with
    the ``[aerodynamics]`` ``keys`` set (None or {}: the defaults), over one wingbeat of
    ``samples`` (default: the case's) at the same phases."""
    from ..models.model import load_model
    from ..wingbeat.pipeline import simulate

    case = read_case(folder)
    n = require_int_at_least("samples", samples if samples is not None
                             else case["model_traces"]["samples"], 4)
    model = load_model(case["folder"])
    if keys:
        model = model.with_aerodynamics(source="validation term switch", **keys)
    reference = REFERENCE_LOADERS[case["reference"]["loader"]](case["folder"],
                                                               np.arange(n) / n, case)
    return reference, model_traces(simulate(model=model, samples=n), case)


def run_case(folder, *, switches: dict | None = None, samples: int | None = None) -> dict:
    """One case (a folder with ``case.toml``, ``model.toml``, ``kinematics.toml`` and its
    reference) at the defaults and with each term of ``switches`` (default
    :data:`TERM_SWITCHES`) switched off: {"case", "description", "reference_source",
    "unit", "samples", "regime" (the advance ratio, reduced frequency and the induced
    model and lag the defaults choose), "rows": [{"variant", metrics…}]}."""
    from ..models.model import load_model
    from ..wingbeat.pipeline import kinematics_and_experiment

    case = read_case(folder)
    n = require_int_at_least("samples", samples if samples is not None
                             else case["model_traces"]["samples"], 4)
    model = load_model(case["folder"])
    kin, experiment = kinematics_and_experiment(model)
    f = 1.0 / float(kin.period)
    regime = model.flight_regime(kin, f, np.arange(n) / (n * f),
                                 float(experiment.get("speed", 0.0)))
    rows, unit = [], None
    for variant, keys in (TERM_SWITCHES if switches is None else switches).items():
        reference, traces = case_traces(case["folder"], keys=keys, samples=n)
        unit = reference.unit
        rows.append({"variant": variant, **trace_metrics(traces, reference)})
    return {"case": model.name, "description": case["case"]["description"],
            "reference_source": case["case"]["reference_source"],
            "unit": unit, "samples": n, "regime": regime, "rows": rows}


def targets_met(row: dict) -> dict:
    """{target: True/False/None} of one row against :data:`TARGETS` (None: the reference
    lacks that quantity)."""
    p, f = row.get("power_ratio"), row["mean_force_ratio"]
    return {"K": row["K"] <= TARGETS["K"],
            "mean_vertical_force": None if f is None else bool(abs(f - 1.0)
                                                               <= TARGETS["mean_vertical_force"]),
            "power": None if p is None else bool(abs(p - 1.0) <= TARGETS["power"])}


def validate(*, cases=CASES, samples: int | None = None) -> dict:
    """Every case of ``cases`` (bundled names or folders) at the defaults and with each
    term off: {"cases": {name: :func:`run_case`'s result, with "targets_met" of the
    defaults row}, "targets": :data:`TARGETS`}."""
    out = {}
    for c in cases:
        folder = Path(c) if (isinstance(c, Path) or "/" in str(c)) else CASES_DIRECTORY / c
        if not folder.is_dir():
            raise FileNotFoundError(f"case = {str(c)!r} is not a bundled case ({', '.join(CASES)})"
                                    " or a case folder")
        res = run_case(folder, samples=samples)
        res["targets_met"] = targets_met(res["rows"][0])
        out[res["case"]] = res
    return {"cases": out, "targets": dict(TARGETS)}
