#!/usr/bin/python3
"""Makes a test label map from the real head CT and renders the pictures docs/LABELS.md shows.

The label map is written here, never committed: label 1 "bone" (the largest connected piece >= 250 HU) and label 2 a
12 mm sphere "lesion" in the left hemisphere, as
  - head-labels.nrrd: uint8 on the CT's own grid, with an ITK-SNAP label description file;
  - head-labels-ai.nii.gz: what an AI segmentation tool writes: NIfTI on its own 1.5 mm
    isotropic grid with a RAS affine (nearest resampling), with a 3D Slicer colour table.
dasray samples either by world position. Needs the built CLI (build/release/dasray),
../shared/data, Debian's python3-numpy, python3-nibabel and python3-pil.

    /usr/bin/python3 scripts/label-pictures.py [--data ../shared/data] [--out docs/images/labels]
"""
import argparse
import pathlib
import subprocess
import sys
import tempfile

import nibabel
import numpy as np
import scipy.ndimage
from PIL import Image, ImageDraw

ROOT = pathlib.Path(__file__).resolve().parent.parent
CT = "ct_head_invesalius_0051"
SPACING = (0.9570312, 0.9570312, 1.5)  # ct0051.nhdr: directions (s,0,0) (0,-s,0) (0,0,1.5), origin 0
LESION_INDEX = (155, 100, 72)           # voxel (i, j, k) of the lesion's centre: brain, patient's left
LESION_RADIUS_MM = 12.0

ITKSNAP = """################################################
# ITK-SnAP Label Description File
# IDX   -R-  -G-  -B-  -A--  VIS MSH  LABEL
################################################
    0     0    0    0        0  0  0    "Clear Label"
    1   241  214  145     0.30  1  1    "Bone"
    2   230   40   40        1  1  1    "Lesion"
"""
SLICER_CTBL = """# Color table file head-labels-ai.ctbl
# 3 values
0 background 0 0 0 0
1 bone 241 214 145 77
2 lesion 230 40 40 255
"""
# Translucent soft tissue and skin, so the labels show inside.
SOFT_TF = """{"name": "translucent-soft", "points": [
  {"value": -1024, "color": [0, 0, 0], "opacity": 0},
  {"value": -400, "color": [0.55, 0.35, 0.25], "opacity": 0},
  {"value": -100, "color": [0.85, 0.65, 0.55], "opacity": 0.012},
  {"value": 200, "color": [0.9, 0.8, 0.75], "opacity": 0.012},
  {"value": 3000, "color": [0.9, 0.8, 0.75], "opacity": 0.012}]}
"""


def read_ct(data):
    slices = [np.fromfile(data / CT / "slices" / ("ct0051.%03d" % k), dtype="<i2").reshape(256, 256) for k in range(108)]
    return np.stack(slices).transpose(2, 1, 0)  # (i, j, k), i fastest in the files


def labels_on_ct_grid(ct):
    labels = np.zeros(ct.shape, np.uint8)
    # Bone: the largest connected piece above 250 HU (the skull and face, not the head holder).
    pieces, count = scipy.ndimage.label(ct >= 250)
    sizes = np.bincount(pieces.ravel())
    sizes[0] = 0
    labels[pieces == sizes.argmax()] = 1
    i, j, k = np.meshgrid(*[np.arange(n) for n in ct.shape], indexing="ij")
    c = LESION_INDEX
    d2 = ((i - c[0]) * SPACING[0]) ** 2 + ((j - c[1]) * SPACING[1]) ** 2 + ((k - c[2]) * SPACING[2]) ** 2
    labels[d2 <= LESION_RADIUS_MM ** 2] = 2
    return labels


def write_nrrd(path, labels):
    header = ("NRRD0004\n# test label map made by scripts/label-pictures.py from ct0051\ntype: uchar\ndimension: 3\n"
              "sizes: %d %d %d\nspace: left-posterior-superior\n"
              "space directions: (%r,0,0) (0,%r,0) (0,0,%r)\nspace origin: (0,0,0)\nencoding: raw\n\n"
              % (labels.shape + (SPACING[0], -SPACING[1], SPACING[2])))
    with open(path, "wb") as f:
        f.write(header.encode())
        f.write(labels.transpose(2, 1, 0).tobytes())


def write_ai_nifti(path, labels):
    """The labels resampled (nearest) onto a 1.5 mm RAS grid covering the CT, as NIfTI."""
    ct_lps_from_index = np.diag([SPACING[0], -SPACING[1], SPACING[2]])
    extent = np.array(labels.shape) - 1
    corners = np.array([[a, b, c] for a in (0, extent[0]) for b in (0, extent[1]) for c in (0, extent[2])])
    lps = corners @ ct_lps_from_index.T
    ras = lps * [-1, -1, 1]
    lo, hi = ras.min(0), ras.max(0)
    step = 1.5
    shape = np.floor((hi - lo) / step).astype(int) + 1
    ii, jj, kk = np.meshgrid(*[np.arange(n) for n in shape], indexing="ij")
    ras_pts = np.stack([lo[0] + ii * step, lo[1] + jj * step, lo[2] + kk * step], -1)
    lps_pts = ras_pts * [-1, -1, 1]
    index = np.rint(lps_pts / [SPACING[0], -SPACING[1], SPACING[2]]).astype(int)
    inside = np.all((index >= 0) & (index < labels.shape), axis=-1)
    out = np.zeros(shape, np.uint8)
    idx = index[inside]
    out[inside] = labels[idx[:, 0], idx[:, 1], idx[:, 2]]
    affine = np.diag([step, step, step, 1.0])
    affine[:3, 3] = lo
    img = nibabel.Nifti1Image(out, affine)
    img.set_qform(affine, code=1)
    img.set_sform(affine, code=1)
    nibabel.save(img, str(path))
    return shape


def run(cli, args):
    result = subprocess.run([str(cli)] + [str(a) for a in args], capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit("dasray " + " ".join(map(str, args)) + " failed:\n" + result.stdout + result.stderr)
    return result.stderr


def captioned(path, text):
    img = Image.open(path).convert("RGB")
    draw = ImageDraw.Draw(img)
    draw.rectangle([0, 0, img.width, 16], fill=(0, 0, 0))
    draw.text((4, 2), text, fill=(255, 255, 255))
    return img


def sheet(tiles, columns, out):
    w = max(t.width for t in tiles)
    h = max(t.height for t in tiles)
    rows = (len(tiles) + columns - 1) // columns
    canvas = Image.new("RGB", (w * columns, h * rows))
    for n, t in enumerate(tiles):
        canvas.paste(t, ((n % columns) * w, (n // columns) * h))
    canvas.save(out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default=str(ROOT.parent / "shared" / "data"))
    ap.add_argument("--out", default=str(ROOT / "docs" / "images" / "labels"))
    ap.add_argument("--cli", default=str(ROOT / "build" / "release" / "dasray"))
    ap.add_argument("--size", default="384x384")
    args = ap.parse_args()
    data, out = pathlib.Path(args.data), pathlib.Path(args.out)
    if not (data / CT).is_dir():
        sys.exit("label-pictures: %s not found (the shared real scans)" % (data / CT))
    out.mkdir(parents=True, exist_ok=True)
    scan = data / CT / "ct0051.nhdr"
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        labels = labels_on_ct_grid(read_ct(data))
        write_nrrd(tmp / "head-labels.nrrd", labels)
        (tmp / "head-labels.txt").write_text(ITKSNAP)
        ai_shape = write_ai_nifti(tmp / "head-labels-ai.nii.gz", labels)
        (tmp / "head-labels-ai.ctbl").write_text(SLICER_CTBL)
        (tmp / "soft.json").write_text(SOFT_TF)
        print("labels: bone %d voxels, lesion %d voxels; AI grid %s" % ((labels == 1).sum(), (labels == 2).sum(), ai_shape))
        common = ["--size", args.size]
        snap = ["--label-colors", tmp / "head-labels.txt"]
        shots = [
            ("fused, anterior", snap + ["--labels", tmp / "head-labels.nrrd", "--tf", tmp / "soft.json"]),
            ("fused, from the left", snap + ["--labels", tmp / "head-labels.nrrd", "--tf", tmp / "soft.json", "--azimuth", 90]),
            ("labels only, anterior-left", snap + ["--labels", tmp / "head-labels.nrrd", "--labels-only", "--azimuth", 40,
                                            "--elevation", 20]),
            ("AI NIfTI (1.5 mm RAS grid), fused", ["--labels", tmp / "head-labels-ai.nii.gz", "--tf", tmp / "soft.json",
                                                  "--label-colors", tmp / "head-labels-ai.ctbl", "--azimuth", 40,
                                                  "--elevation", 20]),
        ]
        tiles = []
        for n, (caption, extra) in enumerate(shots):
            png = out / ("render-%d.png" % n)
            print(run(args.cli, ["render", scan, "-o", png] + common + extra).strip())
            tiles.append(captioned(png, caption))
        sheet(tiles, 2, out / "labels-3d.png")
        for png in out.glob("render-*.png"):
            png.unlink()
        # Slices through the lesion: the CT-grid labels and the AI NIfTI's, overlaid.
        slice_tiles = []
        for n, (caption, extra) in enumerate([
                ("axial k=72, labels.nrrd", ["--plane", "axial", "--index", LESION_INDEX[2], "--labels",
                                             tmp / "head-labels.nrrd", "--label-colors", tmp / "head-labels.txt"]),
                ("axial k=72, AI NIfTI", ["--plane", "axial", "--index", LESION_INDEX[2], "--labels",
                                          tmp / "head-labels-ai.nii.gz", "--label-colors", tmp / "head-labels-ai.ctbl"]),
                ("coronal through the lesion", ["--plane", "coronal", "--position", LESION_INDEX[1] * -SPACING[1],
                                                "--labels", tmp / "head-labels.nrrd", "--label-colors",
                                                tmp / "head-labels.txt"])]):
            png = out / ("slice-%d.png" % n)
            run(args.cli, ["slice", scan, "-o", png, "--window", 80, "--level", 40] + extra)
            slice_tiles.append(captioned(png, caption))
        sheet(slice_tiles, 3, out / "labels-slices.png")
        for png in out.glob("slice-*.png"):
            png.unlink()
    print("wrote", out / "labels-3d.png", "and", out / "labels-slices.png")


if __name__ == "__main__":
    main()
