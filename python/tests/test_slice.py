"""dasray.reslice: the same pixels as `dasray slice`, voxel planes exactly, radiological sides."""
import os
import subprocess

import numpy as np
import pytest

import dasray


def marked(n=24):
    """Zeros with one bright voxel column on the patient's left (high x in LPS) and superior."""
    arr = np.zeros((n, n, n), np.int16)  # [z, y, x]
    arr[n - 4, 8:12, n - 4] = 1000
    return arr


def test_axial_index_is_the_voxel_plane_exactly():
    arr = (np.arange(24 * 24 * 24, dtype=np.int16) % 977).reshape(24, 24, 24)
    vol = dasray.Volume(arr, spacing=(1.0, 1.0, 2.0))
    s = dasray.reslice(vol, "axial", index=7)
    assert s.values.shape == (24, 24) and s.pixel_mm == 1.0
    # Axial from the feet: image right = +L = +x, image down = +P = +y: rows are y, columns x.
    assert np.array_equal(s.values, arr[7].astype(np.float32))
    assert s.position_mm == pytest.approx(14.0)


def test_left_marker_is_on_the_image_right_in_axial_and_coronal():
    vol = dasray.Volume(marked())
    for plane in ("axial", "coronal"):
        s = dasray.reslice(vol, plane, index=20 if plane == "axial" else 9)
        columns = np.nonzero(np.nan_to_num(s.values) > 500)[1]
        assert columns.size and columns.min() > s.values.shape[1] // 2, plane


def test_slab_mip_is_the_max_of_its_planes():
    rng = np.random.default_rng(7)
    arr = rng.integers(0, 1000, (20, 16, 16)).astype(np.int16)
    vol = dasray.Volume(arr)
    s = dasray.reslice(vol, "axial", position=10.0, slab=4.0, slab_mode="mip")
    assert s.slab_planes == 5
    assert np.array_equal(s.values, arr[8:13].max(axis=0).astype(np.float32))


def test_grey_equals_the_cli_png(tmp_path):
    cli = os.environ.get("DASRAY_CLI")
    if not cli:
        pytest.skip("DASRAY_CLI not set (ctest sets it)")
    png = tmp_path / "axial.png"
    subprocess.run([cli, "slice", "--phantom", "shepp-logan", "--phantom-size", "48", "--plane", "axial",
                    "--index", "20", "--window", "400", "--level", "40", "-o", str(png)], check=True,
                   capture_output=True)
    from PIL import Image  # python3-pil, a dependency of matplotlib
    cli_grey = np.asarray(Image.open(png).convert("L"))
    ours = dasray.reslice(dasray.phantom("shepp-logan", 48), "axial", index=20).grey(400, 40)
    assert np.array_equal(ours, cli_grey)


def test_bad_values_raise_value_error():
    vol = dasray.Volume(marked())
    with pytest.raises(ValueError, match="plane"):
        dasray.reslice(vol, "diagonal")
    with pytest.raises(ValueError, match="not both"):
        dasray.reslice(vol, position=1.0, index=2)
    with pytest.raises(ValueError, match="index"):
        dasray.reslice(vol, index=99)
    with pytest.raises(ValueError, match="oblique"):
        dasray.reslice(vol, "axial", normal=(0, 0, 1))
