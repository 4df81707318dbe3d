"""nibabel's [x, y, z] arrays and RAS+ affines: from_nibabel renders what dasray.read renders."""
import numpy as np
import pytest

import dasray
from conftest import psnr, shared_scan

nibabel = pytest.importorskip("nibabel", reason="python3-nibabel is not installed")


@pytest.fixture(scope="module")
def ch2():
    path = shared_scan("mri_head_colin27_ch2/ch2.nii.gz")
    return path, nibabel.load(str(path))


@pytest.mark.parametrize("view", ["anterior", "left"])
def test_from_nibabel_renders_as_dasray_read(ch2, view):
    path, img = ch2
    ours = dasray.read(path)
    theirs = dasray.Volume.from_nibabel(img)
    assert theirs.axes == "xyz" and theirs.dims == ours.dims
    assert np.allclose(theirs.spacing, ours.spacing) and np.allclose(theirs.origin, ours.origin, atol=1e-3)
    assert np.allclose(theirs.direction, ours.direction, atol=1e-6)
    a = dasray.render(ours, view=view, size=(128, 128))
    b = dasray.render(theirs, view=view, size=(128, 128))
    assert a.rgb.any()
    assert psnr(a.rgb, b.rgb) >= 60


def test_a_ras_lps_mistake_would_fail(ch2):
    """The check above can fail: taking nibabel's RAS affine as LPS mirrors the left view."""
    path, img = ch2
    ours = dasray.read(path)
    affine = np.asarray(img.affine, dtype=float)
    spacing = np.linalg.norm(affine[:3, :3], axis=0)
    wrong = dasray.Volume(np.asanyarray(img.dataobj), axes="xyz", spacing=tuple(spacing),
                          origin=tuple(affine[:3, 3]), direction=affine[:3, :3] / spacing)
    a = dasray.render(ours, view="left", size=(128, 128))
    b = dasray.render(wrong, view="left", size=(128, 128))
    assert psnr(a.rgb, b.rgb) < 30


def test_nibabel_array_is_used_in_place(ch2):
    _, img = ch2
    data = np.asanyarray(img.dataobj)
    vol = dasray.Volume.from_nibabel(nibabel.Nifti1Image(data, img.affine))
    assert vol.copied == (data.dtype not in (np.uint8, np.int16, np.uint16, np.float32)
                          or not (data.flags.f_contiguous or data.flags.c_contiguous))
    if not vol.copied:
        assert np.shares_memory(vol.array, data)
