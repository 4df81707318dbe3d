#!/usr/bin/python3
"""dasray against VTK's CPU ray caster on the same volume, views, image size, transfer
function and sample distance, in one run; prints both medians and their ratio.

  bench/peers/vtk_compare.sh VOLUME [--dasray build/release/dasray] [--out DIR]

VOLUME is any file dasray reads (e.g. the Cranium CT resampled to 256^3 with
`dasray convert Cranium.inv3 --resample 256,256,256 -o cranium256.nrrd`). dasray converts it
to raw for VTK, renders it with `dasray bench` (12 views, median of 3 repeats each after a
warm-up, quality against its fixed-step-0.1 reference), then VTK 9's
vtkFixedPointVolumeRayCastMapper renders the same 12 views with 2 threads, shading on, the
ct-bone transfer function's points and the same sample distance in mm. Run it under
/usr/bin/python3 (Debian's python3-vtk9 and numpy); vtk_compare.sh installs them and xvfb.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

# dasray's ct-bone preset (src/composite/presets.cpp): value, r, g, b, opacity per voxel.
CT_BONE = [(150, 0.80, 0.55, 0.45, 0.00), (300, 0.90, 0.75, 0.60, 0.06),
           (700, 0.95, 0.90, 0.80, 0.35), (1500, 1.00, 1.00, 0.95, 0.80)]
AZIMUTHS = [30.0 * i for i in range(12)]
ELEVATION = 15.0
SIZE = 512
STEP_VOXELS = 0.5


def run_dasray_bench(dasray, volume, out_dir):
    spec = {
        "description": "bench/peers/vtk_compare.py: the VTK comparison views",
        "repeats": 3, "warmup": 1, "width": SIZE, "height": SIZE,
        "datasets": [{"name": "volume", "path": os.path.abspath(volume), "preset": "ct-bone"}],
        "views": [{"name": f"az{int(a)}", "azimuth": a, "elevation": ELEVATION} for a in AZIMUTHS],
        "reference": {"mode": "fixed", "step": 0.1, "filter": "trilinear", "early_termination": False},
        "configs": [{"name": "fixed-0.5", "mode": "fixed", "step": STEP_VOXELS},
                    {"name": "das", "mode": "das"}],
    }
    spec_path = os.path.join(out_dir, "vtk_compare_spec.json")
    with open(spec_path, "w") as f:
        json.dump(spec, f, indent=1)
    subprocess.run([dasray, "bench", "--spec", spec_path, "--out", os.path.join(out_dir, "dasray")], check=True)
    with open(os.path.join(out_dir, "dasray", "results.json")) as f:
        return json.load(f)


def vtk_frame_times(raw_path, meta, out_dir):
    import numpy as np
    import vtk
    from vtk.util import numpy_support

    dims, spacing = meta["dims"], meta["spacing"]
    dtype = {"int16": np.int16, "uint16": np.uint16, "uint8": np.uint8, "float32": np.float32}[meta["type"]]
    voxels = np.fromfile(raw_path, dtype=dtype)
    image = vtk.vtkImageData()
    image.SetDimensions(*dims)
    image.SetSpacing(*spacing)
    image.GetPointData().SetScalars(numpy_support.numpy_to_vtk(voxels, deep=True))

    voxel_mm = min(spacing)
    opacity, color = vtk.vtkPiecewiseFunction(), vtk.vtkColorTransferFunction()
    for value, r, g, b, a in CT_BONE:
        opacity.AddPoint(value, a)
        color.AddRGBPoint(value, r, g, b)
    prop = vtk.vtkVolumeProperty()
    prop.SetScalarOpacity(opacity)
    prop.SetColor(color)
    prop.SetScalarOpacityUnitDistance(voxel_mm)  # dasray's opacities are per voxel
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOn()
    prop.SetAmbient(0.25)
    prop.SetDiffuse(0.70)
    prop.SetSpecular(0.30)
    prop.SetSpecularPower(24.0)

    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputData(image)
    mapper.SetSampleDistance(STEP_VOXELS * voxel_mm)
    mapper.SetImageSampleDistance(1.0)
    mapper.SetAutoAdjustSampleDistances(0)
    mapper.SetNumberOfThreads(2)
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    # Index space -> patient LPS: the sidecar's direction columns and origin, as dasray reads
    # them, so that both renderers see the face from the anterior camera.
    direction = meta.get("direction", [[1, 0, 0], [0, 1, 0], [0, 0, 1]])  # columns
    origin = meta.get("origin", [0, 0, 0])
    world = vtk.vtkMatrix4x4()
    for i in range(3):
        for j in range(3):
            world.SetElement(i, j, direction[j][i])
        world.SetElement(i, 3, origin[i])
    volume.SetUserMatrix(world)

    renderer = vtk.vtkRenderer()
    renderer.AddVolume(volume)
    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetSize(SIZE, SIZE)
    window.AddRenderer(renderer)

    local = [0.5 * (d - 1) * s for d, s in zip(dims, spacing)]
    centre = [origin[i] + sum(direction[j][i] * local[j] for j in range(3)) for i in range(3)]
    times = []
    for azimuth in AZIMUTHS:
        camera = renderer.GetActiveCamera()
        # dasray's azimuth 0 is the anterior view: the camera on -y (LPS), superior (+z) up.
        camera.SetFocalPoint(*centre)
        camera.SetPosition(centre[0], centre[1] - 1000.0, centre[2])
        camera.SetViewUp(0, 0, 1)
        renderer.ResetCamera()
        camera.Azimuth(-azimuth)
        camera.Elevation(ELEVATION)
        camera.OrthogonalizeViewUp()
        renderer.ResetCameraClippingRange()
        window.Render()  # warm-up for this view
        if azimuth == AZIMUTHS[0]:  # keep one picture, to see that VTK drew the same head
            grab = vtk.vtkWindowToImageFilter()
            grab.SetInput(window)
            grab.Update()
            png = vtk.vtkPNGWriter()
            png.SetFileName(os.path.join(out_dir, "vtk_az0.png"))
            png.SetInputConnection(grab.GetOutputPort())
            png.Write()
        samples = []
        for _ in range(3):
            t0 = time.perf_counter()
            window.Render()
            samples.append(1000.0 * (time.perf_counter() - t0))
        times.append(statistics.median(samples))
    return times


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("volume")
    ap.add_argument("--dasray", default="build/release/dasray")
    ap.add_argument("--out", default=None, help="folder for the results (default: a temporary one)")
    args = ap.parse_args()
    out_dir = args.out or tempfile.mkdtemp(prefix="dasray-vtk-")
    os.makedirs(out_dir, exist_ok=True)

    raw_path = os.path.join(out_dir, "volume.raw")
    subprocess.run([args.dasray, "convert", args.volume, "-o", raw_path], check=True, stdout=subprocess.DEVNULL)
    with open(raw_path + ".json") as f:
        meta = json.load(f)

    results = run_dasray_bench(args.dasray, args.volume, out_dir)
    ours = {}
    for record in results["runs"] if isinstance(results, dict) else results:
        if record.get("config") in ("fixed-0.5", "das"):
            ours.setdefault(record["config"], []).append(record)
    vtk_times = vtk_frame_times(raw_path, meta, out_dir)
    vtk_median = statistics.median(vtk_times)

    report = {"volume": args.volume, "dims": meta["dims"], "spacing": meta["spacing"], "size": SIZE,
              "views": len(AZIMUTHS), "load_average": os.getloadavg(),
              "vtk": {"median_ms": vtk_median, "min_ms": min(vtk_times), "max_ms": max(vtk_times)}}
    print(f"volume {args.volume} {meta['dims']} spacing {meta['spacing']}, {SIZE}x{SIZE}, {len(AZIMUTHS)} views")
    print(f"VTK vtkFixedPointVolumeRayCastMapper, 2 threads, shaded, sample distance {STEP_VOXELS} voxel: "
          f"median {vtk_median:.1f} ms/frame (min {min(vtk_times):.1f}, max {max(vtk_times):.1f})")
    for name, records in ours.items():
        frame = statistics.median(r["times_ms"]["total"]["median"] if isinstance(r["times_ms"]["total"], dict)
                                  else r["times_ms"]["total"] for r in records)
        psnr = min(r["psnr"] for r in records)
        ssim = min(r["ssim"] for r in records)
        report[name] = {"median_ms": frame, "worst_psnr": psnr, "worst_ssim": ssim, "speedup_vs_vtk": vtk_median / frame}
        print(f"dasray {name}: median {frame:.1f} ms/frame, worst view PSNR {psnr:.2f} dB, SSIM {ssim:.4f} "
              f"-> {vtk_median / frame:.2f}x VTK's frame rate")
    with open(os.path.join(out_dir, "vtk_compare.json"), "w") as f:
        json.dump(report, f, indent=1)
    print(f"results: {out_dir}/vtk_compare.json")


if __name__ == "__main__":
    sys.exit(main())
