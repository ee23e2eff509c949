#!/usr/bin/python3
"""plot_rod.py — tip error vs. solve time per variant from rod_sweep's CSV, plus the measured
convergence orders, and (optionally) the O(n) fit of Google Benchmark's Newton-iteration times.

usage: /usr/bin/python3 tools/bench/rod/plot_rod.py SWEEP.csv OUT.png [BENCH.json]
  SWEEP.csv  from build/bench/rod_sweep
  BENCH.json from build/bench/bench_rod --benchmark_out=BENCH.json --benchmark_out_format=json
Uses Debian's python3-matplotlib (run with /usr/bin/python3)."""
import csv
import json
import math
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def fit_slope(xs, ys):
    lx = [math.log(x) for x in xs]
    ly = [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    sxx = sum((a - mx) ** 2 for a in lx)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sxx


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    rows = defaultdict(list)  # (benchmark, variant) -> [(n, err, ms, converged)]
    with open(sys.argv[1]) as f:
        for r in csv.DictReader(f):
            rows[(r["benchmark"], r["variant"])].append(
                (int(r["elements"]), float(r["tip_error_over_L"]), float(r["solve_ms"]), r["converged"] == "1"))
    benches = sorted({b for b, _ in rows}, key=lambda b: (b.split("_")[0], b))
    variants = ["paper", "leftlog", "midpoint"]
    colors = {"paper": "tab:red", "leftlog": "tab:orange", "midpoint": "tab:blue"}
    cols = 4
    nrow = math.ceil(len(benches) / cols)
    fig, axes = plt.subplots(nrow, cols, figsize=(4.2 * cols, 3.6 * nrow), squeeze=False)
    print("order table (slope of log error vs log n over the converged points with n >= 16):")
    print(f"{'benchmark':<16} " + " ".join(f"{v:>18}" for v in variants))
    for k, b in enumerate(benches):
        ax = axes[k // cols][k % cols]
        line = f"{b:<16} "
        for v in variants:
            pts = sorted(rows.get((b, v), []))
            ok = [(n, e, ms) for n, e, ms, c in pts if c and e > 0 and not math.isnan(e)]
            failed = [n for n, e, ms, c in pts if not c]
            if ok:
                ax.loglog([p[2] for p in ok], [p[1] for p in ok], "o-", color=colors[v], label=v, ms=4)
                for n, e, ms in ok:
                    if n in (8, 64, 512):
                        ax.annotate(str(n), (ms, e), fontsize=7, color=colors[v], xytext=(3, 3),
                                    textcoords="offset points")
            fit = [(n, e) for n, e, _ in ok if n >= 16 and e > 1e-11]
            order = fit_slope([n for n, _ in fit], [e for _, e in fit]) if len(fit) >= 2 else float("nan")
            note = f"{-order:5.2f}" if not math.isnan(order) else "  -  "
            if failed:
                note += f" (fails n<={max(failed)})"
            line += f"{note:>18} "
        print(line)
        ax.set_title(b, fontsize=10)
        ax.set_xlabel("solve time [ms]")
        ax.set_ylabel("tip error / L")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    for k in range(len(benches), nrow * cols):
        axes[k // cols][k % cols].axis("off")
    fig.suptitle("cathlab rod: tip error vs solve time (n = 4..512 elements), per strain variant")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    print(f"wrote {sys.argv[2]}")
    if len(sys.argv) > 3:
        with open(sys.argv[3]) as f:
            data = json.load(f)
        # CPU time (the machine is shared: wall time includes waiting); the median of
        # repetitions when the run has aggregates
        per = defaultdict(dict)
        for bm in data["benchmarks"]:
            name = bm["name"]
            if not name.startswith("BM_NewtonIteration/"):
                continue
            if bm.get("run_type") == "aggregate" and bm.get("aggregate_name") != "median":
                continue
            _, n, v = name.split("/")[:3]
            v = v.split("_")[0]
            t_ns = bm["cpu_time"] * {"ns": 1, "us": 1e3, "ms": 1e6}[bm["time_unit"]]
            label = bm.get("label") or v
            if bm.get("run_type") == "aggregate" or int(n) not in per[label]:
                per[label][int(n)] = t_ns
        for label, d in sorted(per.items()):
            pts = sorted(d.items())
            slope = fit_slope([p[0] for p in pts], [p[1] for p in pts])
            figs = ", ".join(f"n={n}: {t / 1e3:.1f} us ({t / n:.0f} ns/elem)" for n, t in pts)
            print(f"newton iteration [{label}] cpu: {figs}; fitted exponent {slope:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
