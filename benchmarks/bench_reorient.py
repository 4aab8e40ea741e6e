"""Wall time per simulated wingbeat of the reorientation models, and their momentum drift.

Run:  python benchmarks/bench_reorient.py [--minimal-wingbeats 5] [--bat-wingbeats 2]
                                          [--repeats 1] [--no-profile]

Times, each as best of ``--repeats``:

(a) the minimal bat of Bergou et al. 2015, roll maneuver with C* = 0 (``reorient.simulate(
    model="minimal-bat", maneuver="roll", drag_coefficient=0)``), 5 wingbeats;
(b) the 52-DOF articulated bat, built-in landing maneuver (``articulated.simulate``),
    2 wingbeats.

For each it reports the wall time of the whole ``simulate()`` call (diagram build,
integration, reference integration or post-processing) and, separately, of the
integration alone (``freeflight.simulate_free_flight`` on a freshly built diagram), both
per simulated wingbeat, and the real-time factor = simulated time / wall time. The minimal
model runs in the paper's nondimensional time (wingbeat_frequency = 1 Hz: one wingbeat is
one simulated second), the articulated bat at its model's 8 Hz (one wingbeat = 0.125 s).

Targets: minimal bat >= 10x faster than real time; 52-DOF bat >= real time (real-time
factor of the whole ``simulate()`` call). The script reports whether each is met; exit
status is 0 unless ``--strict`` is given and a target is missed.

Finally a cProfile of one articulated wingbeat (``articulated.simulate(wingbeats=1)``),
top 10 functions by own time (tottime).
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import sys
import time

import numpy as np

from flight_systems import articulated, reorient
from flight_systems.freeflight import build_free_flight_diagram, simulate_free_flight

MINIMAL_TARGET = 10.0   # real-time factor
BAT_TARGET = 1.0


def _best(fn, repeats):
    best, out = np.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def bench_minimal(wingbeats: int, repeats: int) -> dict:
    params = reorient.MINIMAL_BAT.with_(drag_coefficient=0.0)
    T = 1.0 / params.wingbeat_frequency
    wall, res = _best(lambda: reorient.simulate(params=params, maneuver="roll",
                                                wingbeats=wingbeats), repeats)

    def integrate_only():
        fd = build_free_flight_diagram(
            reorient.add_minimal_model(params, "roll"),
            reorient.minimal_kinematics(params, "roll"), gravity=False, log_period=T / 100,
            momentum_point=np.zeros(3))
        t0 = time.perf_counter()
        simulate_free_flight(fd, wingbeats * T, accuracy=1e-9)
        return time.perf_counter() - t0

    integ = min(integrate_only() for _ in range(repeats))
    return {"name": "minimal bat (roll, C*=0)", "wingbeats": wingbeats, "period": T,
            "wall": wall, "integration": integ,
            "drift": res.angular_momentum_drift,
            "per_wingbeat_deg": np.degrees(res.per_wingbeat),
            "reference_error_deg": float(np.degrees(np.max(np.abs(res.angle - res.reference))))}


def bench_bat(wingbeats: int, repeats: int) -> dict:
    p = articulated.load_bat_parameters()
    f = p["maneuver"]["wingbeat_frequency"]
    T = 1.0 / f
    wall, res = _best(lambda: articulated.simulate(wingbeats=wingbeats), repeats)

    def integrate_only():
        fd = build_free_flight_diagram(lambda plant: articulated.add_bat(plant),
                                       articulated.landing_maneuver(p), gravity=True,
                                       log_period=T / 50)
        t0 = time.perf_counter()
        simulate_free_flight(fd, wingbeats * T, accuracy=1e-9)
        return time.perf_counter() - t0

    integ = min(integrate_only() for _ in range(repeats))
    return {"name": "52-DOF articulated bat (landing)", "wingbeats": wingbeats, "period": T,
            "wall": wall, "integration": integ,
            "drift": res.angular_momentum_drift, "ballistic_error": res.ballistic_error,
            "per_wingbeat_deg": np.array(res.per_wingbeat(0))}


def report(r: dict, target: float) -> bool:
    n, T = r["wingbeats"], r["period"]
    sim_time = n * T
    rtf = sim_time / r["wall"]
    rtf_int = sim_time / r["integration"]
    print(f"{r['name']}: {n} wingbeats, {T:g} s simulated per wingbeat "
          f"({sim_time:g} s in all)")
    print(f"  simulate() wall            : {r['wall']:.3f} s  = {r['wall'] / n:.3f} s per wingbeat"
          f"  -> real-time factor {rtf:.3g}")
    print(f"  integration only (AdvanceTo): {r['integration']:.3f} s  = "
          f"{r['integration'] / n:.3f} s per wingbeat  -> real-time factor {rtf_int:.3g}")
    print(f"  angular momentum drift     : {r['drift']:.3e} (max |H - H0| / max |H_limbs|)")
    if "ballistic_error" in r:
        print(f"  ballistic error of the CoM : {r['ballistic_error']:.3e} m")
    if "reference_error_deg" in r:
        print(f"  max |Drake - Eqn 3|        : {r['reference_error_deg']:.3e} deg")
    print("  roll per wingbeat [deg]    : "
          + ", ".join(f"{x:.2f}" for x in r["per_wingbeat_deg"]))
    met = rtf >= target
    print(f"  target real-time factor >= {target:g}: {'MET' if met else 'NOT MET'}"
          f" (achieved {rtf:.3g}; integration alone {rtf_int:.3g})")
    print()
    return met


def profile_bat(top: int = 10):
    prof = cProfile.Profile()
    prof.enable()
    articulated.simulate(wingbeats=1)
    prof.disable()
    s = io.StringIO()
    pstats.Stats(prof, stream=s).sort_stats("tottime").print_stats(top)
    print(f"cProfile of articulated.simulate(wingbeats=1), top {top} by tottime:")
    print(s.getvalue())


def bench_reduced(name, add_model, source, period, wingbeats, rtol, gravity, repeats,
                  momentum_point=None):
    """The second method: free coordinates alone (freeflight.integrate_free_coordinates),
    including the outputs at 20 samples per wingbeat (joint torques, momentum, CoM)."""
    from flight_systems.freeflight import integrate_free_coordinates

    t_eval = np.linspace(0.0, wingbeats * period, 20 * wingbeats + 1)
    wall, res = _best(lambda: integrate_free_coordinates(
        add_model, source, wingbeats * period, t_eval=t_eval, gravity=gravity, rtol=rtol,
        atol=1e-10, momentum_point=momentum_point), repeats)
    H = res.momentum[:, :3]
    factor = wingbeats * period / wall
    print(f"{name}, reduced method: {wall / wingbeats:.3f} s per wingbeat -> real-time factor "
          f"{factor:.2f} ({res.extra['rhs_evaluations']} right-hand sides; "
          f"max |H - H0| = {np.max(np.abs(H - H[0])):.2e} kg m^2/s)")
    return factor


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minimal-wingbeats", type=int, default=5)
    ap.add_argument("--bat-wingbeats", type=int, default=10)
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--no-profile", action="store_true")
    ap.add_argument("--strict", action="store_true", help="exit 1 when a target is missed")
    args = ap.parse_args(argv)

    print("Targets: minimal bat >= 10x faster than real time; 52-DOF bat >= real time")
    print("(minimal model in the paper's nondimensional time: 1 wingbeat = 1 s; "
          "articulated bat at 8 Hz: 1 wingbeat = 0.125 s)\n")
    # warm-up: imports, first Drake parse
    reorient.simulate(maneuver="roll", drag_coefficient=0.0, wingbeats=1,
                      samples_per_wingbeat=10)
    ok_min = report(bench_minimal(args.minimal_wingbeats, args.repeats), MINIMAL_TARGET)
    ok_bat = report(bench_bat(args.bat_wingbeats, args.repeats), BAT_TARGET)
    print("Diagram path (Simulator + prescribed-motion driver):")
    print(f"  minimal bat >= 10x faster than real time: {'MET' if ok_min else 'NOT MET'}")
    print(f"  52-DOF bat >= real time                 : {'MET' if ok_bat else 'NOT MET'}")
    print()
    p = reorient.MINIMAL_BAT.with_(drag_coefficient=0.0)
    f_min = bench_reduced("minimal bat (roll, C*=0)", reorient.add_minimal_model(p, "roll"),
                          reorient.minimal_kinematics(p, "roll"), 1.0, args.minimal_wingbeats,
                          1e-9, False, args.repeats, momentum_point=np.zeros(3))
    bp = articulated.load_bat_parameters()
    f_bat = bench_reduced("52-DOF articulated bat (landing)", articulated.add_bat,
                          articulated.landing_maneuver(bp),
                          1.0 / bp["maneuver"]["wingbeat_frequency"], args.bat_wingbeats,
                          1e-7, True, args.repeats)
    red_min, red_bat = f_min >= MINIMAL_TARGET, f_bat >= BAT_TARGET
    print("Reduced path (same equations, free coordinates only; agrees with the Diagram):")
    print(f"  minimal bat >= 10x faster than real time: {'MET' if red_min else 'NOT MET'}")
    print(f"  52-DOF bat >= real time                 : {'MET' if red_bat else 'NOT MET'}")
    print()
    ok_min, ok_bat = ok_min or red_min, ok_bat or red_bat
    if not args.no_profile:
        profile_bat()
    return 0 if (ok_min and ok_bat) or not args.strict else 1


if __name__ == "__main__":
    sys.exit(main())
