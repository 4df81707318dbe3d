#!/usr/bin/python3
"""Plots for `dasray bench`: reads results.json, writes plots/times.png (time per stage per
config, stacked like the paper's Table 1) and plots/pareto.png (PSNR against render time, the
fixed-step configs joined as the baseline curve).

Run with Debian's interpreter, which has matplotlib (apt-get install python3-matplotlib):
    /usr/bin/python3 plot_results.py OUT/results.json [PLOT_DIR]
PLOT_DIR defaults to plots/ beside results.json. `dasray bench` runs this itself.
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

STAGES = [("preprocessing", "#8c8c8c"), ("sampling", "#1f77b4"), ("drawing", "#ff7f0e")]


def panels(results):
    """(dataset, view, [runs without the reference]) in the order the bench ran them."""
    order, groups = [], {}
    for run in results["runs"]:
        if run.get("reference"):
            continue
        key = (run["dataset"], run["view"])
        if key not in groups:
            order.append(key)
            groups[key] = []
        groups[key].append(run)
    return [(d, v, groups[(d, v)]) for d, v in order]


def stage_ms(run):
    t = run["times_ms"]
    return {"preprocessing": t["preprocess"] + run.get("gradient_table_ms", 0.0),
            "sampling": t["sampling"], "drawing": t["drawing"]}


def grid(n):
    cols = min(n, 2)
    return math.ceil(n / cols), cols


def plot_times(results, path):
    items = panels(results)
    rows, cols = grid(len(items))
    fig, axes = plt.subplots(rows, cols, figsize=(6.2 * cols, 0.28 * max(len(r) for _, _, r in items) * rows + 1.2 * rows),
                             squeeze=False)
    for ax, (dataset, view, runs) in zip(axes.flat, items):
        names = [r["config"] for r in runs]
        left = [0.0] * len(runs)
        for stage, colour in STAGES:
            widths = [stage_ms(r)[stage] for r in runs]
            ax.barh(names, widths, left=left, color=colour, label=stage)
            left = [a + b for a, b in zip(left, widths)]
        ax.invert_yaxis()
        ax.set_title(f"{dataset} / {view}", fontsize=10)
        ax.set_xlabel("ms (median)")
        ax.tick_params(axis="y", labelsize=8)
    for ax in list(axes.flat)[len(items):]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=8, loc="lower right")
    fig.suptitle(f"Time per stage, {results['width']}x{results['height']} (DAS preprocessing includes the gradient table)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def psnr(run):
    v = run.get("psnr")
    return v if isinstance(v, (int, float)) else None


def plot_pareto(results, path):
    items = panels(results)
    rows, cols = grid(len(items))
    fig, axes = plt.subplots(rows, cols, figsize=(6.2 * cols, 4.2 * rows), squeeze=False)
    for ax, (dataset, view, runs) in zip(axes.flat, items):
        fixed = sorted((r for r in runs if r["mode"] == "fixed" and set(r["settings"]) <= {"mode", "step"}
                        and psnr(r) is not None), key=lambda r: r["times_ms"]["total"])
        ax.plot([r["times_ms"]["total"] for r in fixed], [psnr(r) for r in fixed], "-o", color="#1f77b4",
                label="fixed step (baseline)")
        for r in runs:
            if psnr(r) is None:
                continue
            das = r["mode"].startswith("das")
            if not das and r in fixed:
                ax.annotate(r["config"], (r["times_ms"]["total"], psnr(r)), fontsize=7, xytext=(3, -9),
                            textcoords="offset points")
                continue
            ax.plot(r["times_ms"]["total"], psnr(r), "s" if das else "^", color="#d62728" if das else "#7f7f7f")
            ax.annotate(r["config"], (r["times_ms"]["total"], psnr(r)), fontsize=7, xytext=(3, 3),
                        textcoords="offset points")
        ax.set_xscale("log")
        ax.set_xlabel("render time, ms (median, log scale)")
        ax.set_ylabel("PSNR vs reference, dB")
        ax.set_title(f"{dataset} / {view}", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    for ax in list(axes.flat)[len(items):]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=8, loc="lower right")
    fig.suptitle("Quality against time: up and left is better (red squares: DAS)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def main(argv):
    if len(argv) not in (2, 3):
        sys.exit("usage: plot_results.py RESULTS.json [PLOT_DIR]")
    with open(argv[1]) as f:
        results = json.load(f)
    out = argv[2] if len(argv) == 3 else os.path.join(os.path.dirname(os.path.abspath(argv[1])), "plots")
    os.makedirs(out, exist_ok=True)
    if not panels(results):
        sys.exit("plot_results.py: no runs in " + argv[1])
    plot_times(results, os.path.join(out, "times.png"))
    plot_pareto(results, os.path.join(out, "pareto.png"))


if __name__ == "__main__":
    main(sys.argv)
