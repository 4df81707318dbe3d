#!/usr/bin/env python3
"""The six radiological views of a real head CT in one matplotlib figure.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/six_views.py [SCAN] [-o six_views.png]

SCAN defaults to Debian's invesalius-examples Cranium.inv3, else the shared scans' head CT
(../shared/data/ct_head_invesalius_0051/ct0051.nhdr beside the checkout).
"""
import argparse
import pathlib
import sys
import time

import matplotlib

matplotlib.use("Agg")  # headless: no display needed
import matplotlib.pyplot as plt  # noqa: E402

import dasray  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
CANDIDATES = [pathlib.Path("/usr/share/doc/invesalius-examples/examples/Cranium.inv3"),
              ROOT.parent / "shared" / "data" / "ct_head_invesalius_0051" / "ct0051.nhdr"]

# What each view puts on the image's left and top (docs/PYTHON.md, `dasray render --help`).
LAYOUT = {"anterior": ("R", "S"), "posterior": ("L", "S"), "left": ("A", "S"),
          "right": ("P", "S"), "superior": ("L", "A"), "inferior": ("R", "A")}


def find_scan(given):
    if given:
        return pathlib.Path(given)
    for path in CANDIDATES:
        if path.exists():
            return path
    sys.exit("no head CT found: install invesalius-examples or pass a scan path")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scan", nargs="?")
    parser.add_argument("-o", "--output", default="six_views.png")
    parser.add_argument("--size", type=int, default=384, help="pixels per view (square)")
    parser.add_argument("--preset", default="ct-bone")
    args = parser.parse_args()

    scan = find_scan(args.scan)
    start = time.perf_counter()
    volume = dasray.read(scan)
    print(f"{scan.name}: {volume} read in {time.perf_counter() - start:.1f} s")

    figure, axes = plt.subplots(2, 3, figsize=(12, 8.4), facecolor="black")
    for ax, view in zip(axes.flat, dasray.views):
        image = dasray.render(volume, mode="das", preset=args.preset, view=view, size=(args.size, args.size))
        print(f"  {view:9s} {image.stats['times_ms']['total']:7.1f} ms  "
              f"{image.stats['samples_per_ray']:.1f} samples/ray")
        ax.imshow(image.rgb)
        left, top = LAYOUT[view]
        ax.set_title(view, color="white")
        ax.text(0.02, 0.5, left, color="yellow", transform=ax.transAxes, va="center", fontsize=12)
        ax.text(0.5, 0.97, top, color="yellow", transform=ax.transAxes, ha="center", va="top", fontsize=12)
        ax.axis("off")
    figure.suptitle(f"{scan.name}: ray-casting DAS, {args.preset}", color="white")
    figure.tight_layout()
    figure.savefig(args.output, dpi=100, facecolor="black")
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
