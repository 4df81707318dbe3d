#!/usr/bin/env python3
"""The issue-13 verdict table from a `dasray bench` results.json: per dataset and view, PSNR,
SSIM, samples per ray and total ms of the adaptive-sampling configs against fixed-0.5, and the
issue's targets (the adaptive config at PSNR >= fixed-0.5 - 0.2 dB with <= 0.5x its samples
and <= 0.7x its time). Usage: adaptive_verdict.py RESULTS.json [CONFIG ...]"""
import json
import sys

CONFIGS = ["fixed-0.5", "fixed-0.5-no-skip", "fixed-0.5-preint", "fixed-0.5-preint-no-skip", "fixed-1",
           "fixed-1-preint", "das", "das-no-skip", "das-bounded", "das-bounded-no-skip", "das-bounded-preint",
           "das-bounded-preint-no-skip", "das-bounded-preint-d2-4", "das-bounded-preint-d1-0.25"]
ADAPTIVE = ["das", "das-bounded", "das-bounded-preint", "das-bounded-preint-d2-4", "das-bounded-preint-d1-0.25"]


def main():
    results = json.load(open(sys.argv[1]))
    configs = sys.argv[2:] or CONFIGS
    runs = {}
    for r in results["runs"]:
        if not r.get("reference"):
            runs[(r["dataset"], r["view"], r["config"])] = r
    views = sorted({(d, v) for d, v, _ in runs}, key=lambda x: (x[0], x[1]))
    print("| dataset / view | config | PSNR dB | SSIM | samples/ray | ms | ms without preprocessing | vs fixed-0.5: ΔPSNR | samples | time | target |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for d, v in views:
        base = runs.get((d, v, "fixed-0.5"))
        for c in configs:
            r = runs.get((d, v, c))
            if r is None:
                continue
            ms = r["times_ms"]["total"]
            march = ms - r["times_ms"]["preprocess"]
            row = (f"| {d} / {v} | `{c}` | {r['psnr']:.1f} | {r['ssim']:.4f} | {r['samples_per_ray']:.1f} | {ms:.0f} |"
                   f" {march:.0f} |")
            if base and c != "fixed-0.5":
                dp = r["psnr"] - base["psnr"]
                sr = r["samples_per_ray"] / base["samples_per_ray"]
                tr = ms / base["times_ms"]["total"]
                met = ""
                if c in ADAPTIVE:
                    met = "**met**" if dp >= -0.2 and sr <= 0.5 and tr <= 0.7 else "not met"
                row += f" {dp:+.1f} | {sr:.2f}× | {tr:.2f}× | {met} |"
            else:
                row += " | | | |"
            print(row)


if __name__ == "__main__":
    main()
