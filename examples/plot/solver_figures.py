#!/usr/bin/python3
"""solver_figures.py: the figure of docs/solver.md from the CSV of build/benchmarks/solver_convergence.

  solver_convergence.png  primal and dual infeasibility of SqpSolver and of IPOPT + MUMPS on the
                          500-stage benchmark NLP (MsOcp), against the iteration (left) and against
                          wall-clock time (right).

Run by `cmake --build build --target solver_figures`, or:
    build/benchmarks/solver_convergence > conv.csv
    /usr/bin/python3 examples/plot/solver_figures.py --csv conv.csv --out docs/figures
(Debian's matplotlib is installed for /usr/bin/python3 only.)
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LABELS = {"proxima-sqp": "proxima SQP (CHOLMOD, controls eliminated)", "ipopt-mumps": "IPOPT 3.11 + MUMPS"}
STYLES = {"proxima-sqp": "-", "ipopt-mumps": "--"}
MARKERS = {"proxima-sqp": ".", "ipopt-mumps": "x"}
COLUMNS = ["solver", "iteration", "time_s", "objective", "inf_pr", "inf_du", "mu"]


def load(path):
    runs = {}
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames != COLUMNS:
            sys.exit(f"solver_figures: {path}: header {reader.fieldnames}, expected {COLUMNS}")
        for line, row in enumerate(reader, start=2):
            try:
                rec = {k: float(row[k]) for k in COLUMNS[1:]}
            except (TypeError, ValueError):
                sys.exit(f"solver_figures: {path}, line {line}: a field is not a number: {row}")
            runs.setdefault(row["solver"], []).append(rec)
    if "proxima-sqp" not in runs:
        sys.exit(f"solver_figures: {path}: no 'proxima-sqp' rows")
    return runs


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--csv", required=True, help="output of solver_convergence")
    ap.add_argument("--out", required=True, help="directory of the PNG")
    args = ap.parse_args()
    runs = load(args.csv)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    floor = 1e-16  # exact zeros drawn on the bottom edge of the log axis
    for name, recs in runs.items():
        style = STYLES.get(name, ":")
        marker = MARKERS.get(name, "+")
        label = LABELS.get(name, name)
        it = [r["iteration"] for r in recs]
        t = [max(r["time_s"], 1e-4) for r in recs]
        for key, colour, what in (("inf_pr", "tab:blue", "primal"), ("inf_du", "tab:red", "dual")):
            y = [max(r[key], floor) for r in recs]
            axes[0].semilogy(it, y, style, color=colour, marker=marker, ms=4, label=f"{what}, {label}")
            axes[1].loglog(t, y, style, color=colour, marker=marker, ms=4, label=f"{what}, {label}")
        total = recs[-1]["time_s"]
        axes[1].axvline(total, color="0.6", lw=0.8, ls=style)
        axes[1].annotate(f" {1e3 * total:.0f} ms", (total, 2.0), ha="left", va="center", fontsize=8, color="0.3")
    axes[0].set_xlabel("iteration")
    axes[1].set_xlabel("wall-clock time, set-up included (s)")
    for ax in axes:
        ax.set_ylabel("infeasibility (each solver's own measure)")
        ax.set_ylim(floor, 10)
        ax.grid(True, which="major", alpha=0.3)
    ticks = [0.05, 0.1, 0.2, 0.5, 1, 2, 5]
    axes[1].set_xticks(ticks)
    axes[1].set_xticklabels([f"{t:g}" for t in ticks])
    axes[1].minorticks_off()
    axes[0].legend(fontsize=7, loc="lower left")
    n = len(runs["proxima-sqp"]) - 1
    fig.suptitle(f"bench_solver's NLP (MsOcp, benchmarks/ms_ocp.hpp): SQP {n} iterations", fontsize=10)
    fig.tight_layout()
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "solver_convergence.png")
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
