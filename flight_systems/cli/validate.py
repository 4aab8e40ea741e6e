"""``flight-systems validate [--check NAME ...] [--json]``: the independent cross-checks
(:mod:`flight_systems.crosschecks.checks`) that this machine can run, with their figures,
and the comparison with public data (``--check public``,
:mod:`flight_systems.crosschecks.validation`)."""

from __future__ import annotations

import logging

from .common import print_json
from ..crosschecks.checks import CHECKS, UVLM_TARGETS, run

log = logging.getLogger("flight_systems")


def add_validate(sub):
    p = sub.add_parser("validate", help="cross-checks against MuJoCo, PteraSoftware and OpenSim "
                                        "(where installed) and public data, with their figures")
    p.add_argument("--check", action="append", choices=list(CHECKS), metavar="NAME",
                   help=f"run only this check ({', '.join(CHECKS)}); repeatable")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.epilog = (f"exit status: 0 at least one check ran; {EXIT_NOTHING_CHECKED} every check "
                "was skipped (nothing checked)")
    p.set_defaults(run=run_validate)


def _print_mujoco(res):
    print("MuJoCo mj_inverse vs the driver's inertial torques (one wingbeat, body held)")
    for name, r in res.items():
        print(f"  {name:24s} max relative error {r['max_relative_error']:.2e}  "
              f"(peak {r['peak_torque_n_m']:.3g} N m, {r['joints']} joints, "
              f"{r['samples']} samples)")


def _print_uvlm(res):
    ref = res["reference"]
    print("PteraSoftware UVLM vs the blade-element model (flapping, pitching wing pair, "
          "last wingbeat)")
    print(f"  UVLM: mean lift {ref['mean_lift_n']:.4f} N, mean thrust "
          f"{ref['mean_thrust_n']:+.4f} N, {ref['seconds']:.1f} s")
    print(f"  {'model':26s} {'lift N':>8s} {'err':>7s} {'thrust N':>9s} {'err':>7s} "
          f"{'r_lift':>7s} {'r_thr':>7s} {'cost x':>7s}")
    for r in res["models"]:
        print(f"  {r['model']:26s} {r['mean_lift_n']:8.4f} {r['lift_error']:+7.1%} "
              f"{r['mean_thrust_n']:+9.4f} {r['thrust_error']:+7.1%} "
              f"{r['lift_correlation']:7.3f} {r['thrust_correlation']:7.3f} "
              f"{r['cost_ratio']:7.0f}")
    verdict = "met" if res["targets_met"] else "NOT met"
    print(f"  best: {res['best']}; targets (means within {UVLM_TARGETS['mean_error']:.0%}, "
          f"correlation >= {UVLM_TARGETS['correlation']}): {verdict}")


def _print_public(res):
    print("Blade-element model at its defaults vs public data (one wingbeat; K, mean vertical "
          "force and power ratios, Pearson r)")
    t = res["targets"]
    for name, c in res["cases"].items():
        g = c["regime"]
        print(f"  {name} ({c['unit']}; J = {g['advance_ratio']:.2f}, "
              f"k = {g['reduced_frequency']:.2f}): {c['reference_source']}")
        print(f"    {'variant':18s} {'K':>6s} {'K_mean':>7s} {'mean Fz':>8s} {'power':>6s} "
              f"{'r':>6s}")
        def fmt(v, width):
            return "-".rjust(width) if v is None else f"{v:{width}.3f}"
        for r in c["rows"]:
            print(f"    {r['variant']:18s} {fmt(r['K'], 6)} {fmt(r['K_mean'], 7)} "
                  f"{fmt(r['mean_force_ratio'], 8)} "
                  f"{fmt(r['power_ratio'], 6)} {fmt(r['correlation'], 6)}")
        met = ", ".join(f"{k} {'met' if v else 'NOT met'}" for k, v in c["targets_met"].items()
                        if v is not None)
        print("    (K_mean: the part of K the mean force's error alone forces, K >= K_mean)")
        print(f"    defaults against the targets (K <= {t['K']}, mean force within "
              f"{t['mean_vertical_force']:.0%}, power within {t['power']:.0%}): {met}")


#: the exit status of a ``validate`` that checked nothing (every check skipped)
EXIT_NOTHING_CHECKED = 1


def run_validate(args):
    res = run(args.check)
    code = EXIT_NOTHING_CHECKED if all("skipped" in r for r in res.values()) else 0
    if code:
        log.error("error: nothing was checked: every check was skipped (see the reasons "
                  "on standard output)")
    if args.json:
        print_json(res)
        return code
    for name, r in res.items():
        if "skipped" in r:
            print(f"{name}: skipped ({r['skipped']})")
        elif name == "mujoco":
            _print_mujoco(r)
        elif name == "opensim":
            from ..crosschecks.opensim_muscle import report_lines
            print("\n".join(report_lines(r)))
        elif name == "public":
            _print_public(r)
        else:
            _print_uvlm(r)
    return code
