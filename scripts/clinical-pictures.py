#!/usr/bin/python3
"""Renders the pictures docs/PRESETS.md shows: slices (axial, coronal, sagittal, a slab MIP),
MinIP/AIP projections and a contact sheet of every built-in clinical preset on a suitable real
scan. Needs the built CLI (build/release/dasray), ../shared/data and Debian's python3-pil.

    /usr/bin/python3 scripts/clinical-pictures.py [--data ../shared/data] [--out docs/images/clinical]
"""
import argparse
import pathlib
import subprocess
import sys
import tempfile

from PIL import Image, ImageDraw

ROOT = pathlib.Path(__file__).resolve().parent.parent

# Which scan each preset is shown on: the head CT is the only one in HU; MR presets on the
# Colin27 T1; MR-Angio on the rotational angiogram (bright contrast-filled vessels).
CT = "ct_head_invesalius_0051/ct0051.nhdr"
MR = "mri_head_colin27_ch2/ch2.nii.gz"
ANGIO = "scivis_aneurism/derived/aneurism.nhdr"


def scan_for(preset):
    if preset == "MR-Angio":
        return ANGIO
    return MR if preset.startswith("MR-") else CT


def run(cli, args):
    result = subprocess.run([str(cli)] + args, capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit("dasray " + " ".join(args) + " failed:\n" + result.stdout + result.stderr)
    return result.stdout


def labelled(path, text):
    img = Image.open(path).convert("RGB")
    draw = ImageDraw.Draw(img)
    draw.rectangle([0, 0, 8 * len(text) + 8, 16], fill=(0, 0, 0))
    draw.text((4, 2), text, fill=(255, 255, 255))
    return img


def sheet(images, columns, out):
    w = max(i.width for i in images)
    h = max(i.height for i in images)
    rows = (len(images) + columns - 1) // columns
    canvas = Image.new("RGB", (columns * w, rows * h), (40, 40, 40))
    for n, img in enumerate(images):
        canvas.paste(img, ((n % columns) * w, (n // columns) * h))
    canvas.save(out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default=str(ROOT.parent / "shared" / "data"))
    ap.add_argument("--out", default=str(ROOT / "docs" / "images" / "clinical"))
    ap.add_argument("--cli", default=str(ROOT / "build" / "release" / "dasray"))
    a = ap.parse_args()
    data, sheets = pathlib.Path(a.data), pathlib.Path(a.out)
    sheets.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tiles:  # single pictures; only the sheets are kept
        make_sheets(a.cli, data, pathlib.Path(tiles), sheets)
    print("wrote", sheets)


def make_sheets(cli, data, out, sheets):
    ct = str(data / CT)

    # Slices of the head CT, brain window (W80 L40) and bone window (W2000 L500).
    slices = []
    for plane, extra, name in [("axial", [], "axial"), ("coronal", [], "coronal"), ("sagittal", [], "sagittal"),
                               ("axial", ["--slab", "10", "--slab-mode", "mip"], "axial 10 mm slab MIP")]:
        for window, level in [(80, 40), (2000, 500)]:
            png = out / f"slice_{name.replace(' ', '_')}_w{window}.png"
            run(cli, ["slice", ct, "--plane", plane, "--window", str(window), "--level", str(level), "-o", str(png)] + extra)
            slices.append(labelled(png, f"{name} W{window} L{level}"))
    # Orientation on a real chest CT: the liver (patient's right) must be on the image left.
    chest = str(data / "ct_chest_lidc2/LIDC2.mha")
    for extra, name in [([], "chest coronal"), (["--slab", "20", "--slab-mode", "mean"], "chest coronal 20 mm mean")]:
        png = out / f"slice_{name.replace(' ', '_')}.png"
        run(cli, ["slice", chest, "--plane", "coronal", "-o", str(png)] + extra)
        slices.append(labelled(png, name))
    sheet(slices, 2, sheets / "slices.png")

    # Projections: MIP and AIP of the head CT, anterior view (a MinIP of the whole head is black: air).
    proj = []
    for mode, window, level in [("mip", 2000, 1000), ("aip", 1000, -500)]:
        png = out / f"projection_{mode}.png"
        run(cli, ["render", ct, "--mode", mode, "--window", str(window), "--level", str(level), "--size", "384x384",
                    "--ortho", "-o", str(png)])
        proj.append(labelled(png, f"{mode} W{window} L{level}"))
    # MinIP of the middle 60 voxels only (a slab-like crop): the air spaces stand out.
    png = out / "projection_minip_cropped.png"
    run(cli, ["render", ct, "--mode", "minip", "--window", "1200", "--level", "-400", "--size", "384x384", "--ortho",
                "--crop", "0,255,60,200,0,107", "-o", str(png)])
    proj.append(labelled(png, "minip, cropped to y 60..200"))
    sheet(proj, 3, sheets / "projections.png")

    # Every built-in clinical preset.
    listing = run(cli, ["presets"])
    names = [line.split()[0] for line in listing.splitlines() if line.startswith("  ") and not line.startswith("   ")]
    names = [n for n in names if n[0].isupper()]
    tiles = []
    for name in names:
        png = out / f"preset_{name}.png"
        run(cli, ["render", str(data / scan_for(name)), "--preset", name, "--size", "320x320", "-o", str(png)])
        tiles.append(labelled(png, name + " / " + scan_for(name).split("/")[0]))
    sheet(tiles, 5, sheets / "presets.png")
    

if __name__ == "__main__":
    main()
