"""Every speed benchmark in one run: each ratio against its reference, with the load.

Run:  python benchmarks/run_all.py [--quick] [--before REV] [--markdown]

Runs ``bench_hover``, ``bench_elastic``, ``bench_startup``, ``bench_reorient`` and
``bench_bat_speed`` in this interpreter (start-up in fresh ones), then ``bench_sweep``'s
1-worker/2-worker pairs, each in a fresh interpreter (its median is the table's figure;
every pair is printed), and prints one table:
the library's time, its reference's, their ratio and the target. With ``--before REV``
(e.g. ``--before 09befe6``, main before issue 12) it also runs ``bench_bat_speed`` on a
temporary ``git worktree`` of REV (removed afterwards), alternating with this checkout in
fresh interpreters, and reports the per-speed speed-up, the bat's trim having no
hand-written reference. ``--markdown`` prints the table as the
README's. ``--quick`` uses fewer repeats and wingbeats (a smoke run, not for the README).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from benchutil import load_average  # noqa: E402


def _bat_json(tree: Path, repeats: int) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    out = subprocess.run([sys.executable, str(HERE / "bench_bat_speed.py"), "--json",
                          "--repeats", str(repeats)],
                         cwd=tree, env=env, check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def bat_now_and_before(rev: str, rounds: int, repeats: int):
    """bench_bat_speed on this checkout and on a temporary worktree of ``rev``, alternately
    in fresh interpreters ``rounds`` times; the best per-speed time of each side."""
    root = Path(subprocess.run(["git", "rev-parse", "--show-toplevel"], cwd=HERE, check=True,
                               capture_output=True, text=True).stdout.strip())
    with tempfile.TemporaryDirectory(prefix="fs-bench-before-") as tmp:
        tree = Path(tmp) / "tree"
        subprocess.run(["git", "worktree", "add", "--detach", "-q", str(tree), rev], cwd=root,
                       check=True)
        try:
            now = old = None
            for _ in range(rounds):
                a, b = _bat_json(root, repeats), _bat_json(tree, repeats)
                now = a if now is None or a["per_speed_s"] < now["per_speed_s"] else now
                old = b if old is None or b["per_speed_s"] < old["per_speed_s"] else old
            return now, old
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=root,
                           check=False)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--before", metavar="REV", help="also time the bat on this revision")
    ap.add_argument("--markdown", action="store_true")
    args = ap.parse_args(argv)
    import bench_bat_speed
    import bench_elastic
    import bench_hover
    import bench_reorient
    import bench_startup
    import bench_sweep

    print(f"start: {load_average()}")
    table = []   # (what, library, reference, ratio, target, met)
    for r in bench_hover.measure(repeats=3 if args.quick else 7):
        table.append((r["what"], f"{r['library_s'] * 1e3:.1f} ms",
                      f"{r['reference_s'] * 1e3:.1f} ms ({r['reference']})", r["ratio"],
                      r["target"], r["met"]))
    last = r
    table.append(("hover cost per element-sample, max over 250–4000 / at 1000", "", "",
                  last["flat_cost"], "<= 1.25", last["flat_cost"] <= 1.25))
    table.append(("hover peak traced memory, 1000 samples", f"{last['memory_mib']:.1f} MiB",
                  "", float("nan"), "<= 64 MiB", last["memory_mib"] <= 64))
    print()
    for r in bench_elastic.measure(repeats=2 if args.quick else 3):
        table.append((r["what"], f"{r['library_s'] * 1e3:.0f} ms",
                      f"{r['reference_s'] * 1e3:.0f} ms ({r['reference']})", r["ratio"],
                      r["target"], r["met"]))
    print()
    for r in bench_startup.measure(repeats=3 if args.quick else 7):
        table.append((r["what"], f"{r['library_s'] * 1e3:.0f} ms",
                      f"{r['reference_s'] * 1e3:.0f} ms ({r['reference']})", r["ratio"],
                      r["target"] + f" ({r['note']})", r["met"]))
    print()
    n = 3 if args.quick else 10
    for r in bench_reorient.measure(n, n, reduced=not args.quick,
                                    repeats=1 if args.quick else 3):
        table.append((r["what"] + " (free coordinates)", f"{r['library_s'] * 1e6:.0f} us",
                      f"{r['reference_s'] * 1e6:.0f} us (its Drake calls alone)", r["ratio"],
                      "", None))
        table.append((r["what"].replace("one derivative", f"real-time factor, {n} wingbeats"),
                      f"{r['real_time_factor']:.2f}x", f"whole-plant Diagram "
                      f"{r['plant_path_real_time_factor']:.2f}x", r["speedup_over_plant_path"],
                      f">= {r['target_real_time']:g}x, drift {r['drift']:.0e} < 1e-6",
                      r["met_real_time"] and r["drift_ok"]))
    print()
    if args.before:
        now, old = bat_now_and_before(args.before, 1 if args.quick else 2,
                                      1 if args.quick else 2)
    else:
        now, old = bench_bat_speed.measure(repeats=1 if args.quick else 2), None
    print(f"bat at {now['speed']} m/s: trim {now['trim_s']:.2f} s + analysis "
          f"{now['analysis_s']:.2f} s = {now['per_speed_s']:.2f} s; "
          f"{now['wing_load_evaluations_per_analysis']} wing-load evaluations per analysis")
    if old is not None:
        ratio = old["per_speed_s"] / now["per_speed_s"]
        print(f"  before ({args.before}, alternating runs): trim {old['trim_s']:.2f} s + "
              f"analysis {old['analysis_s']:.2f} s = {old['per_speed_s']:.2f} s; "
              f"{old['wing_load_evaluations_per_analysis']} wing-load evaluations per analysis")
        table.append((f"bat trim + 10-wingbeat analysis at {now['speed']} m/s",
                      f"{now['per_speed_s']:.2f} s", f"{old['per_speed_s']:.2f} s (before, "
                      f"{args.before})", now["per_speed_s"] / old["per_speed_s"],
                      "<= 0.5 (2x faster)", ratio >= 2.0))
    print()
    for later in (False, True):
        pairs = bench_sweep.fresh_pairs(
            (2 if args.quick else 5) if not later else (1 if args.quick else 3), later=later)
        eff = sorted(p["efficiency"] for p in pairs)
        mid = statistics.median(eff)
        t1, t2 = (statistics.median(p[k] for p in pairs) for k in ("t1", "t2"))
        what = "a later sweep of the process" if later else "the process's first sweep"
        table.append((f"bat sweep, 2 workers vs 1 (4 speeds x 21 runs), {what}, median of "
                      f"{len(pairs)} pairs", f"{t2:.2f} s", f"{t1:.2f} s (1 worker)", t1 / t2,
                      f">= 80 % efficiency (median {100 * mid:.0f} %, pairs "
                      f"{', '.join(f'{100 * e:.0f}' for e in eff)} %)", mid >= 0.8))
    print(f"\nend: {load_average()}\n")
    width = max(len(t[0]) for t in table)
    for what, lib, ref, ratio, target, met in table:
        flag = "" if met is None else ("MET" if met else "NOT MET")
        rs = "" if ratio != ratio else f"{ratio:.2f}"
        print(f"{what:<{width}}  {lib:>12}  {ref:<44} {rs:>6}  {target} {flag}")
    if args.markdown:
        print("\n| benchmark | library | reference | ratio | target | |\n|---|---|---|---|---|---|")
        for what, lib, ref, ratio, target, met in table:
            rs = "" if ratio != ratio else f"{ratio:.2f}"
            flag = "" if met is None else ("met" if met else "**not met**")
            print(f"| {what} | {lib} | {ref} | {rs} | {target} | {flag} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
