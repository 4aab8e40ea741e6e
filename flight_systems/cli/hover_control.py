"""The CLI's ``hover-control`` subcommand: a discrete LQR per wingbeat holding the free hover
(:func:`flight_systems.control.hover.simulate`; wired into ``flight-systems`` by
:mod:`flight_systems.cli.main`)."""

from __future__ import annotations

import math

from ..util import safejson
from .aero_options import add_aero_option, with_aero
from .common import add_output_options, check_output_paths, new_figure, write_outputs


def add_hover_control(sub):
    p = sub.add_parser("hover-control", help="hold the trimmed free hover with a discrete LQR "
                       "per wingbeat on the wingbeat-to-wingbeat map (x, z, pitch free)")
    p.add_argument("--model", default="calypte_anna_free_hover",
                   help="bundled model name or path (default: calypte_anna_free_hover)")
    p.add_argument("--kinematics", metavar="FILE.toml",
                   help="kinematics TOML (default: the model's kinematics.toml, the trim "
                        "started at the model folder's stored trims.toml if any)")
    p.add_argument("--wingbeats", type=int, default=50, help="wingbeats flown by each loop")
    p.add_argument("--perturb-x", type=float, default=0.005, help="start offset in x [m]")
    p.add_argument("--perturb-z", type=float, default=0.0, help="start offset in z [m]")
    p.add_argument("--perturb-pitch", type=float, default=5.0,
                   help="start offset in pitch [deg], nose up")
    p.add_argument("--accuracy", type=float, default=1e-8, help="integrator rtol")
    add_aero_option(p)
    add_output_options(p, json_option=True)
    p.set_defaults(run=run_hover_control)


def run_hover_control(args):
    from ..control.hover import simulate

    check_output_paths(args)
    if not math.isfinite(args.perturb_pitch):
        raise ValueError(f"--perturb-pitch {args.perturb_pitch!r} is not allowed: give degrees")
    model = args.model
    if args.aero:
        from ..models.model import load_model
        model = with_aero(load_model(args.model), args.aero)
    r = simulate(model=model, kinematics=args.kinematics, wingbeats=args.wingbeats,
                 perturb_x=args.perturb_x, perturb_z=args.perturb_z,
                 perturb_pitch=math.radians(args.perturb_pitch), accuracy=args.accuracy)
    s = r.summary()

    def table():
        return {"time_s": r.time, "open_loop_position_error_m": r.open_position_error,
                "closed_loop_position_error_m": r.closed_position_error,
                "open_loop_pitch_error_rad": r.open_pitch_error,
                "closed_loop_pitch_error_rad": r.closed_pitch_error}

    def figure():
        import numpy as np

        fig, ax = new_figure(3, 1, title=f"{s['model']}: free hover, {s['wingbeats']} wingbeats "
                             f"from x + {1e3 * r.perturbation['x_m']:g} mm, pitch + "
                             f"{r.perturbation['pitch_deg']:g} deg", figsize=(8, 9))
        k = np.arange(r.wingbeats + 1)
        for start, label, style in ((r.open_start, "open loop", "--"),
                                    (r.closed_start, "closed loop (LQR)", "-")):
            ax[0].plot(k, 1e3 * start[:, 0], style, label=f"x, {label}")
            ax[0].plot(k, 1e3 * start[:, 1], style, label=f"z, {label}")
            ax[1].plot(k, np.degrees(start[:, 2] - r.wmap.z_trim[2]), style, label=label)
        ax[0].set_ylabel("position at wingbeat start [mm]")
        ax[1].set_ylabel("pitch − trim [deg]")
        for i, name in enumerate(("amplitude scale", "stroke bias [rad]", "pitch bias [rad]")):
            ax[2].step(k[:-1], r.modulation[:, i], where="post", label=name)
        ax[2].set_ylabel("modulation")
        ax[2].set_xlabel("wingbeat")
        for a in ax:
            a.legend(fontsize=9)
            a.grid(alpha=0.3)
        return fig

    write_outputs(args, table=table, figure=figure)
    if args.json:
        print(safejson.dumps(s, indent=2))
        return 0
    print(f"{s['model']}: {s['wingbeats']} wingbeats at {s['wingbeat_frequency_hz']:.6g} Hz "
          f"({s['solve_time_s']:.1f} s)")
    print(f"  open loop   final position error {1e3 * s['open_loop_final_error_m']:.3f} mm, "
          f"pitch {s['open_loop_final_pitch_error_deg']:.3f} deg")
    print(f"  closed loop max position error {1e3 * s['closed_loop_max_error_m']:.3f} mm, "
          f"final {1e3 * s['closed_loop_final_error_m']:.4f} mm, max pitch "
          f"{s['closed_loop_max_pitch_error_deg']:.3f} deg, final "
          f"{s['closed_loop_final_pitch_error_deg']:.4f} deg")
    mm, lim = s["max_modulation"], s["modulation_limits"]
    print("  max |modulation|  " + ", ".join(f"{k} {mm[k]:.4f} (limit {lim[k]:g})" for k in mm))
    P = s["power_w_per_kg"]
    print(f"  power, no / perfect storage  {P['no_storage']:.2f} / {P['perfect_storage']:.2f} W/kg")
    return 0
