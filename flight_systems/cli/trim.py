"""The CLI's ``trim`` subcommand: the periodic wingbeat of a free body
(:func:`flight_systems.wingbeat.trim.trim_wingbeat`; wired into ``flight-systems`` by
:mod:`flight_systems.cli.main`)."""

from __future__ import annotations

import math

from .aero_options import add_aero_option, with_aero
from .common import denoise, log, print_json


def _names(option: str, text: str) -> tuple:
    names = tuple(s.strip() for s in text.split(",") if s.strip())
    if not names:
        raise ValueError(f"{option} {text!r} is not allowed: give comma-separated names")
    return names


def _guess(text: str) -> dict:
    """NAME=VALUE,... (frequency in Hz, angles in degrees, rates in SI)."""
    from ..kinematics.parameters import canonical, is_angle

    out = {}
    for item in _names("--guess", text):
        name, sep, value = item.partition("=")
        try:
            v = float(value)
        except ValueError:
            v = math.nan
        if not sep or not math.isfinite(v):
            raise ValueError(f"--guess {item!r} is not allowed: give NAME=NUMBER")
        name = name.strip()
        out[name] = math.radians(v) if not name.startswith("v_") and is_angle(
            canonical(name)) else v
    return out


def add_trim(sub):
    p = sub.add_parser("trim", help="the periodic wingbeat of a free body: solve kinematic "
                       "parameters so that the body returns to its state after one wingbeat")
    p.add_argument("--model", default="calypte_anna_free_hover",
                   help="bundled model name or path (default: calypte_anna_free_hover)")
    p.add_argument("--kinematics", metavar="FILE.toml",
                   help="kinematics TOML (default: the model's kinematics.toml)")
    p.add_argument("--solve", default="frequency,pitch_shift,pitch_phase",
                   help="parameters to solve for, as many as free coordinates: frequency, "
                        "body_pitch, pitch_shift, pitch_phase, pitch_amplitude, "
                        "stroke_amplitude or <joint>.<field> of the kinematics file")
    p.add_argument("--free", default="x,z,pitch",
                   help="free coordinates of the body, in the world frame W: x forward (the "
                        "flight direction; the Brown group's horizontal 'y'), y lateral (to "
                        "the left), z up; roll, pitch (nose up), yaw about the body's axes "
                        "(default x,z,pitch: the sagittal plane, the peer's 'y,z,pitch')")
    p.add_argument("--speed", type=float, default=0.0,
                   help="forward flight speed U along +x [m/s]; reached by continuation from "
                        "the hover trim (see --speed-step)")
    p.add_argument("--speed-step", type=float, default=0.25, metavar="DU",
                   help="speed step of the continuation from hover [m/s] (default 0.25; halved "
                        "on failure down to min(0.02, DU)); 0: solve at --speed directly from "
                        "the guess")
    p.add_argument("--minimize", metavar="NAME",
                   help="one of --solve to make as small as periodicity allows (--solve then "
                        "names one parameter more than the free coordinates)")
    p.add_argument("--guess", help="initial guesses NAME=VALUE,... (Hz, degrees; v_<free>: "
                   "initial rates in m/s or rad/s)")
    p.add_argument("--no-stored-start", dest="stored_start", action="store_false",
                   help="start from the kinematics file's values even when the model's folder "
                        "stores a trimmed solution of this problem (trims.toml, the default "
                        "start without --guess)")
    p.add_argument("--tolerance", type=float, default=1e-9,
                   help="largest periodicity residual accepted (dimensionless)")
    p.add_argument("--samples", type=int, default=400, help="samples per wingbeat for power")
    p.add_argument("--time-budget", type=float, default=None, metavar="SECONDS",
                   help="wall-clock budget of the solve [s] (default 300 for one trim, 1800 "
                        "for a continuation in speed); spent, the trim stops and says so")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_aero_option(p)
    p.set_defaults(run=run_trim)


def run_trim(args):
    from ..wingbeat.trim import trim_wingbeat
    from ..wingbeat.trim_speeds import trim_speeds

    step = args.speed_step
    if not (math.isfinite(step) and step >= 0):
        raise ValueError(f"--speed-step {step!r} is not allowed: give a speed step >= 0 m/s")
    free = _names("--free", args.free)
    if "y" in free and "x" not in free:   # not an alias: a note on stderr, the run goes on
        log.warning("note: --free y is the lateral coordinate here (x is forward, z up; "
                    "the Brown group's horizontal 'y' is our x)")
    model = args.model
    if args.aero:
        from ..models.model import load_model
        model = with_aero(load_model(args.model), args.aero)
    common = dict(model=model, kinematics=args.kinematics,
                  solve=_names("--solve", args.solve), free=free,
                  initial_guess=_guess(args.guess) if args.guess else None,
                  tolerance=args.tolerance, samples=args.samples,
                  stored_start=args.stored_start)
    if args.time_budget is not None:
        common["time_budget"] = args.time_budget
    if args.speed > 0 and step > 0 and args.minimize is None:
        def progress(r):   # one line per speed reached, on stderr (stdout stays the answer)
            log.info("periodic at %g m/s, %.6g Hz (%.1f s)", r.speed, r.wingbeat_frequency_hz,
                     r.solve_time_s)

        result = trim_speeds(speed=args.speed, step=step, min_step=min(0.02, step),
                             on_speed=progress, **common)[-1]
    else:
        result = trim_wingbeat(speed=args.speed, minimize=args.minimize, **common)
    s = result.summary()
    if args.json:
        print_json({**s, "units": trim_units(s)})
        return 0
    print(format_trim(s))
    return 0


def _solved_unit(name: str) -> str:
    """The unit of a solved parameter as :meth:`TrimResult.summary` gives it: Hz, deg for
    an angle, else the kinematics file's SI unit of that field."""
    from ..kinematics.parameters import canonical, is_angle

    if canonical(name) == "frequency":
        return "Hz"
    return "deg" if is_angle(name) else "SI"


def trim_units(s: dict) -> dict:
    """The units of ``trim --json``'s keys whose names carry none."""
    rates = {k: ("m/s" if k in ("x", "y", "z") else "rad/s") for k in s["initial_velocity"]}
    return {"solved": {k: _solved_unit(k) for k in s["solved"]},
            "initial_velocity": rates, "periodicity_error": "-",
            "mean_force_per_weight": "-", "iterations": "integrations",
            "lag_periodicity": "-"}


def format_trim(s: dict) -> str:
    """The ``trim`` table: every row with its unit, round-off (|x| ≤ 1e-12 of the row's
    largest) printed as 0."""
    lines = [f"{s['model']}: periodic at {s['wingbeat_frequency_hz']:.6g} Hz, free "
             f"{','.join(s['free'])}, {s['speed_m_per_s']:g} m/s ({s['solve_time_s']:.1f} s, "
             f"{s['iterations']} integration{'' if s['iterations'] == 1 else 's'})"]
    for k, v in s["solved"].items():
        unit = _solved_unit(k)
        lines.append(f"  {k.replace('_', ' ') + ' [' + unit + ']':32s} {v:.8g}")
    for k, v in s["initial_velocity"].items():
        unit = "m/s" if k in ("x", "y", "z") else "rad/s"
        lines.append(f"  {'initial rate of ' + k + ' [' + unit + ']':32s} {v:+.4g}")
    F = dict(zip("xyz", denoise([s["mean_force_per_weight"][c] for c in "xyz"])))
    lines.append(f"  {'periodicity error [-]':32s} {s['periodicity_error']:.2e}")
    if s.get("lag_periodicity") is not None:   # a Wagner lag: its start's last move
        lines.append(f"  {'lag start settled to [-]':32s} {s['lag_periodicity']:.2e}")
    lines.append(f"  {'mean force / weight [-]':32s} x {F['x']:+.2e}  y {F['y']:+.2e}  "
                 f"z {F['z']:.9f}")
    P = s["power_w_per_kg"]
    lines.append(f"  {'power, no / perfect storage':32s} {P['no_storage']:.2f} / "
                 f"{P['perfect_storage']:.2f} W/kg (per-joint net {P['per_joint_net']:.2f} W/kg)")
    e = s["body_excursion"]
    lines.append(f"  {'body excursion':32s} x {e['x_mm']:.3f} mm, z {e['z_mm']:.3f} mm, "
                 f"pitch {e['pitch_deg']:.3f} deg")
    return "\n".join(lines)
