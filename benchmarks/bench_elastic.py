"""Wall time of the elastic-storage stiffness sweep, serial vs. a process pool.

Run:  python benchmarks/bench_elastic.py [--points 30] [--samples 1000] [--workers 2]

Times ``flight_systems.elastic.simulate(points=N, samples=n)`` for
``load_model("anna_hummingbird")`` (the model's default blade elements per wing) once
with ``workers=1`` (serial) and once with ``workers=2`` (a ``forkserver`` process pool;
hence the ``if __name__ == "__main__":`` guard below, which the pool's child processes
rely on when they import this file). Prints both times and the speed-up, and checks
that the two sweeps give identical ``muscle_positive_power`` (max |difference|).

Target: a 30-point sweep at 1000 samples in under 30 s serial on this 2-core machine.
Exit status 0 when the target is met and the two sweeps agree.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

from flight_systems import elastic

TARGET_SERIAL_S = 30.0


def timed_sweep(points: int, samples: int, workers: int):
    t0 = time.perf_counter()
    res = elastic.simulate(model="anna_hummingbird", points=points, samples=samples,
                           workers=workers)
    return time.perf_counter() - t0, res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=30, help="stiffnesses in the sweep")
    ap.add_argument("--samples", type=int, default=1000, help="samples per wingbeat")
    ap.add_argument("--workers", type=int, default=2, help="processes for the parallel run")
    args = ap.parse_args(argv)

    print(f"elastic.simulate(points={args.points}, samples={args.samples}), "
          f"anna_hummingbird, {os.cpu_count()} CPUs visible")
    # Warm-up (imports, model loading, first-call caches) so the serial run is not
    # charged for them; the parallel run still pays for starting its worker processes.
    elastic.simulate(points=2, samples=args.samples)

    t_serial, serial = timed_sweep(args.points, args.samples, 1)
    t_par, par = timed_sweep(args.points, args.samples, args.workers)
    diff = float(np.max(np.abs(serial.muscle_positive_power - par.muscle_positive_power)))
    same = bool(np.array_equal(serial.muscle_positive_power, par.muscle_positive_power))

    print(f"serial   (workers=1)      : {t_serial:7.2f} s  "
          f"({1e3 * t_serial / args.points:.0f} ms per stiffness)")
    print(f"parallel (workers={args.workers})      : {t_par:7.2f} s")
    print(f"speed-up serial/parallel  : {t_serial / t_par:7.2f} x")
    print(f"max |P+_serial - P+_parallel| = {diff:.3e} W/kg  "
          f"({'identical' if same else 'NOT identical'})")
    print(f"optimal k = {serial.optimal_stiffness:.4e} N m/rad, resonant k = "
          f"{serial.resonant_stiffness:.4e} N m/rad "
          f"(ratio {serial.optimal_stiffness / serial.resonant_stiffness:.3f})")
    met = t_serial < TARGET_SERIAL_S
    print(f"target: under {TARGET_SERIAL_S:.0f} s serial on this 2-core machine -> "
          f"{'met' if met else 'NOT met'} ({t_serial:.2f} s)")
    return 0 if (met and same) else 1


if __name__ == "__main__":
    sys.exit(main())
