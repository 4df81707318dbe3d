#!/usr/bin/python3
"""Renders every shared scan with no options (composite, MIP, das-iso), prints the first-picture
figures the tests check (docs/FIRST_PICTURE.md) as a Markdown table, and writes a contact sheet.

    /usr/bin/python3 scripts/first_picture_sheet.py [--data ../shared/data] [--out build/first-picture]

Needs python3-pil. Figures: span = the foreground's bounding box over the frame's larger side;
brightness = mean luminance of the foreground (pixels with luminance >= 10); saturated = share of
the foreground at luminance >= 254.
"""
import argparse
import os
import subprocess
import sys

from PIL import Image, ImageDraw

SCANS = [  # (label, path under the data folder)
    ("cranium (CT, HU)", "ct_head_invesalius_0051/ct0051.nhdr"),
    ("cthead (CT numbers)", "ct_head_stanford_cthead/cthead.nhdr"),
    ("headsq (CT 64^3)", "ct_head_vtk_headsq/slices/quarter.nhdr"),
    ("LIDC2 (CT 8-bit)", "ct_chest_lidc2/LIDC2.mha"),
    ("tooth (CT 8-bit)", "ct_tooth/tooth.nrrd"),
    ("HeadMRVolume (MR)", "mri_head_vtk_headmrvolume/HeadMRVolume.mhd"),
    ("colin27 ch2 (MR T1)", "mri_head_colin27_ch2/ch2.nii.gz"),
    ("DICOM MR brain", "dicom_mr_brain_tcia_vsseg/series"),
    ("DICOM MR forearm", "dicom_mr_forearm_tcia_cptac_sar"),
    ("aneurism", "scivis_aneurism/derived/aneurism.nhdr"),
    ("engine", "scivis_engine/derived/engine.nhdr"),
    ("bonsai", "scivis_bonsai/derived/bonsai.nhdr"),
    ("neghip", "scivis_neghip/derived/neghip.nhdr"),
]
MODES = ["fixed", "mip", "das-iso"]
FOREGROUND, SATURATED = 10, 254


def figures(path):
    image = Image.open(path).convert("L")
    w, h = image.size
    px = image.load()
    xs, ys, total, saturated, n = [], [], 0, 0, 0
    for y in range(h):
        for x in range(w):
            v = px[x, y]
            if v >= FOREGROUND:
                n += 1
                total += v
                saturated += v >= SATURATED
                xs.append(x)
                ys.append(y)
    if n == 0:
        return 0.0, 0.0, 0.0
    span = max(max(xs) - min(xs) + 1, max(ys) - min(ys) + 1) / max(w, h)
    return span, total / n, 100.0 * saturated / n


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    parser = argparse.ArgumentParser()
    parser.add_argument("--data", default=os.path.join(root, "..", "shared", "data"))
    parser.add_argument("--out", default=os.path.join(root, "build", "first-picture"))
    parser.add_argument("--dasray", default=os.path.join(root, "build", "release", "dasray"))
    parser.add_argument("--size", default="256x256")
    args = parser.parse_args()
    if not os.path.isdir(args.data):
        print(f"{args.data}: not found, nothing to render", file=sys.stderr)
        return 0
    os.makedirs(args.out, exist_ok=True)
    rows, tiles = [], []
    print("| scan | mode | default (stderr) | span | brightness | saturated % |")
    print("|---|---|---|---|---|---|")
    for label, rel in SCANS:
        path = os.path.join(args.data, rel)
        if not os.path.exists(path):
            print(f"| {label} | - | missing: {rel} | | | |")
            continue
        row = []
        for mode in MODES:
            out = os.path.join(args.out, f"{rel.split('/')[0]}_{mode}.png")
            r = subprocess.run([args.dasray, "render", path, "--mode", mode, "--size", args.size, "-o", out],
                               capture_output=True, text=True)
            notes = [line.removeprefix("dasray: ") for line in r.stderr.splitlines()]
            if r.returncode != 0:
                print(f"| {label} | {mode} | FAILED {r.returncode}: {' '.join(notes)} | | | |")
                row.append(None)
                continue
            span, bright, sat = figures(out)
            print(f"| {label} | {mode} | {'; '.join(notes)} | {100 * span:.0f} % | {bright:.0f} | {sat:.1f} |")
            row.append(out)
        tiles.append((label, row))
    # The sheet: one row per scan, one column per mode.
    cell = int(args.size.split("x")[0])
    sheet = Image.new("RGB", (cell * len(MODES), (cell + 16) * len(tiles)), "black")
    draw = ImageDraw.Draw(sheet)
    for r, (label, row) in enumerate(tiles):
        for c, out in enumerate(row):
            if out:
                sheet.paste(Image.open(out).convert("RGB").resize((cell, cell)), (c * cell, r * (cell + 16) + 16))
            draw.text((c * cell + 4, r * (cell + 16) + 2), f"{label} - {MODES[c]}", fill="yellow")
    sheet_path = os.path.join(args.out, "contact_sheet.png")
    sheet.save(sheet_path)
    print(f"\ncontact sheet: {sheet_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
