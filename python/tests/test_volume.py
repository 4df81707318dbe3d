"""dasray.Volume over numpy arrays: what is shared, what is copied (once), axis orders, and
lifetime."""
import gc
import weakref

import numpy as np
import pytest

import dasray
from conftest import psnr


def head(n=48):
    """The Shepp-Logan phantom as a plain C-contiguous int16 [z, y, x] array of our own."""
    return np.array(dasray.phantom("shepp-logan", n).array)


def test_c_contiguous_int16_is_not_copied_and_edits_show():
    arr = head()
    vol = dasray.Volume(arr, spacing=(1, 1, 1))
    assert not vol.copied
    assert vol.array is arr
    assert np.shares_memory(vol.array, arr)
    assert vol.shape == arr.shape and vol.dims == (48, 48, 48) and vol.dtype == np.int16
    before = dasray.render(vol, size=(48, 48), mode="das")
    assert vol.info()["cached_gradients"] and vol.info()["cached_macrocells"]
    arr[:, :, :24] = -1000  # cut away the patient's right half (x is LPS left, low x = right)
    after = dasray.render(vol, size=(48, 48), mode="das")
    assert not np.array_equal(before.rgb, after.rgb)
    # the same as a fresh volume of the edited voxels: no stale gradient table or macrocells
    fresh = dasray.render(dasray.Volume(arr.copy()), size=(48, 48), mode="das")
    assert np.array_equal(after.rgb, fresh.rgb)


def test_every_supported_dtype_and_order_is_used_in_place():
    for dtype in (np.uint8, np.int16, np.uint16, np.float32):
        c = np.zeros((4, 5, 6), dtype=dtype)
        assert dasray.Volume(c).array is c and not dasray.Volume(c).copied
        f = np.asfortranarray(c)
        v = dasray.Volume(f, axes="xyz")
        assert v.array is f and not v.copied and v.dims == (4, 5, 6)
        # the other memory order is still no copy: stored with the axes relabelled
        v = dasray.Volume(c, axes="xyz")
        assert v.array is c and not v.copied and v.dims == (4, 5, 6)


def test_non_contiguous_slice_copies_once():
    big = head(64)
    view = big[::2, ::2, ::2]
    vol = dasray.Volume(view)
    assert vol.copied
    assert not np.shares_memory(vol.array, big)
    assert vol.array.flags.c_contiguous and np.array_equal(vol.array, view)
    assert vol.array is vol.array  # the one copy, kept
    dasray.render(vol, size=(16, 16))
    assert vol.array is vol.array


def test_other_dtypes_are_copied_to_a_renderable_type():
    vol = dasray.Volume(np.ones((3, 4, 5), dtype=np.float64))
    assert vol.copied and vol.dtype == np.float32
    assert dasray.Volume(np.ones((3, 4, 5), dtype=np.int8)).dtype == np.int16
    big_endian = np.ones((3, 4, 5), dtype=">i2")
    vol = dasray.Volume(big_endian)
    assert vol.copied and vol.dtype == np.int16 and vol.array.dtype.byteorder in "=<"


def test_zyx_and_xyz_give_the_same_picture():
    zyx = head(48).astype(np.int16)
    spacing = (0.9, 1.1, 1.4)
    # The exact gradient table: the compact codes' rounding (< 1 degree) depends on which index
    # axis is which, and DAS steps follow it, so relabelled axes move a few pixels of DAS.
    ref = dasray.render(dasray.Volume(zyx, spacing=spacing), mode="das", view="left", size=(64, 64),
                        exact_gradients=True)
    xyz_c = np.ascontiguousarray(zyx.transpose())  # C-ordered [x, y, z]: stored relabelled
    xyz_f = zyx.transpose()                        # F-ordered [x, y, z]: the same memory as zyx
    for arr in (xyz_c, xyz_f):
        vol = dasray.Volume(arr, axes="xyz", spacing=spacing)
        assert not vol.copied and vol.spacing == spacing
        r = dasray.render(vol, mode="das", view="left", size=(64, 64), exact_gradients=True)
        assert psnr(ref.rgb, r.rgb) >= 45
        compact = dasray.render(vol, mode="das", view="left", size=(64, 64))
        assert psnr(ref.rgb, compact.rgb) >= 40
    crop = (0, 20, 0, 47, 5, 40)
    a = dasray.render(dasray.Volume(zyx, spacing=spacing), crop=crop, size=(48, 48))
    b = dasray.render(dasray.Volume(xyz_c, axes="xyz", spacing=spacing), crop=crop, size=(48, 48))
    assert psnr(a.rgb, b.rgb) >= 45


def test_geometry_properties_round_trip():
    d = np.array([[0, 1, 0], [-1, 0, 0], [0, 0, 1]], dtype=float)
    vol = dasray.Volume(np.zeros((2, 3, 4), np.uint8), spacing=(0.5, 0.7, 2.0), origin=(10, -5, 3), direction=d)
    assert vol.spacing == (0.5, 0.7, 2.0) and vol.origin == (10, -5, 3)
    assert np.array_equal(vol.direction, d)
    info = vol.info()
    assert info["space"] == "LPS" and info["dims"] == (4, 3, 2) and info["axes"] == "zyx"
    swapped = dasray.Volume(np.zeros((4, 3, 2), np.uint8), axes="xyz", spacing=(0.5, 0.7, 2.0), direction=d)
    assert swapped.spacing == (0.5, 0.7, 2.0) and np.array_equal(swapped.direction, d)


def test_volume_outlives_the_dropped_array():
    arr = head(40)
    expected = dasray.render(dasray.Volume(arr.copy()), size=(32, 32)).rgb
    ref = weakref.ref(arr)
    vol = dasray.Volume(arr)
    del arr
    gc.collect()
    assert ref() is not None  # the volume keeps it
    np.asarray(vol.array)[...]  # still readable
    assert np.array_equal(dasray.render(vol, size=(32, 32)).rgb, expected)
    del vol
    gc.collect()
    assert ref() is None  # and lets it go with the volume


def test_read_volume_array_is_a_read_only_view_that_outlives_the_volume():
    vol = dasray.phantom("shepp-logan", 32)
    arr = vol.array
    assert arr.shape == (32, 32, 32) and not arr.flags.writeable
    total = int(arr.astype(np.int64).sum())
    del vol
    gc.collect()
    assert int(arr.astype(np.int64).sum()) == total


def test_bad_arrays_raise_value_error():
    with pytest.raises(ValueError, match="expected 3"):
        dasray.Volume(np.zeros((3, 3), np.uint8))
    with pytest.raises(ValueError, match="axes 'yxz'"):
        dasray.Volume(np.zeros((3, 3, 3), np.uint8), axes="yxz")
    with pytest.raises(ValueError, match="NaN or infinite"):
        dasray.Volume(np.full((3, 3, 3), np.nan, np.float32))
    with pytest.raises(ValueError, match="spacing"):
        dasray.Volume(np.zeros((3, 3, 3), np.uint8), spacing=(1, 0, 1))
    with pytest.raises(ValueError, match="orthonormal"):
        dasray.Volume(np.zeros((3, 3, 3), np.uint8), direction=np.ones((3, 3)))
    with pytest.raises(ValueError, match="dtype"):
        dasray.Volume(np.zeros((3, 3, 3), np.complex64))


def test_read_sets_or_corrects_the_orientation_of_a_raw_file(tmp_path):
    """A raw file has no orientation: orientation= sets it and flip= reverses axes, as the CLI's
    --orientation / --flip do; the voxels stay as they are, only the patient frame moves."""
    arr = head(24)
    raw = tmp_path / "head.raw"
    arr.tofile(raw)
    layout = dict(dims=(24, 24, 24), type="int16")
    plain = dasray.read(raw, **layout)
    assert plain.orientation == "LPS" and np.array_equal(plain.direction, np.eye(3))
    ras = dasray.read(raw, orientation="RAS", **layout)
    assert ras.orientation == "RAS"
    assert np.allclose(ras.direction, np.diag([-1.0, -1.0, 1.0]))
    assert np.array_equal(ras.array, plain.array)
    flipped = dasray.read(raw, flip=("x", "z"), **layout)
    assert np.allclose(flipped.direction, np.diag([-1.0, 1.0, -1.0])) and flipped.orientation == "RPI"
    # The same picture as a Volume given that direction by hand, with the box centre kept.
    by_hand = dasray.Volume(arr, direction=np.diag([-1.0, 1.0, -1.0]), origin=flipped.origin)
    assert np.array_equal(dasray.render(flipped, size=(32, 32)).rgb, dasray.render(by_hand, size=(32, 32)).rgb)
    assert not np.array_equal(dasray.render(flipped, size=(32, 32)).rgb, dasray.render(plain, size=(32, 32)).rgb)
    with pytest.raises(ValueError, match="XYZ"):
        dasray.read(raw, orientation="XYZ", **layout)
