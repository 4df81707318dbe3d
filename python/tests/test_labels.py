"""Label maps from Python: a sphere label drawn alone and inside a translucent scan, a Slicer
colour table, and the errors a bad request gives."""
import numpy as np
import pytest

import dasray


def sphere_labels(n=40, centre=(20, 16, 24), radius=7, label=2):
    z, y, x = np.mgrid[0:n, 0:n, 0:n]
    cz, cy, cx = centre
    return np.where((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2 <= radius ** 2, label, 0).astype(np.int64)


def test_label_alone_is_its_colour_and_fused_shows_through_the_scan(tmp_path):
    scan = np.zeros((40, 40, 40), np.int16)
    labels = sphere_labels()
    table = tmp_path / "seg.ctbl"
    table.write_text("# Color table file seg.ctbl\n0 background 0 0 0 0\n2 lesion 20 60 255 255\n")
    r = dasray.render(scan, labels=labels, label_colors=table, labels_only=True, size=(64, 64), ortho=True)
    rgb = r.rgb.astype(int)
    blue = (rgb[..., 2] > rgb[..., 0] + 60) & (rgb[..., 2] > rgb[..., 1] + 40)
    assert blue.sum() > 60
    assert rgb[0, 0].sum() == 0
    # The disc lies right of the image centre: +x is the patient's left, on the image right
    # in the default anterior view.
    cols = np.nonzero(blue)[1]
    assert cols.mean() > 32
    # Inside a faint anatomy: the label still shows, dimmed; without labels it does not.
    scan[:] = 100
    tf = dasray.TransferFunction([(0, (0.8, 0.8, 0.8), 0.0), (50, (0.8, 0.8, 0.8), 0.01), (100, (0.8, 0.8, 0.8), 0.01)])
    fused = dasray.render(scan, tf, labels=labels, label_colors=table, size=(64, 64), ortho=True).rgb.astype(int)
    plain = dasray.render(scan, tf, size=(64, 64), ortho=True).rgb.astype(int)
    ys, xs = np.nonzero(blue)
    cy, cx = int(ys.mean()), int(xs.mean())
    assert fused[cy, cx, 2] > plain[cy, cx, 2] + 40
    assert abs(int(plain[cy, cx, 0]) - int(plain[cy, cx, 2])) <= 1


def test_bad_label_requests_raise_with_the_message(tmp_path):
    scan = np.zeros((20, 20, 20), np.int16)
    with pytest.raises(ValueError, match="labels_only needs labels"):
        dasray.render(scan, labels_only=True, size=(16, 16))
    with pytest.raises(ValueError, match="0..65535"):
        dasray.render(scan, labels=np.full((20, 20, 20), 0.5), size=(16, 16))
    bad = tmp_path / "bad.txt"
    bad.write_text("1 tissue 128\n")
    with pytest.raises(OSError, match="bad.txt:1"):
        dasray.render(scan, labels=sphere_labels(20, (10, 10, 10), 4), label_colors=bad, size=(16, 16))
    with pytest.raises(Exception, match="fixed"):
        dasray.render(scan, labels=sphere_labels(20, (10, 10, 10), 4), mode="mip", size=(16, 16))


def test_the_label_scene_is_kept_on_the_labels_volume(tmp_path):
    """A labels Volume keeps the scene a render built (resampling and per-label smoothing cost
    far more than the render): the same scan, styles and smoothing reuse it and give the same
    picture as a fresh build; a change of any of them, or of the label voxels, rebuilds it."""
    scan = dasray.Volume(np.zeros((40, 40, 40), np.int16))
    array = sphere_labels().astype(np.uint16)
    labels = dasray.Volume(array)
    table = tmp_path / "seg.ctbl"
    table.write_text("0 background 0 0 0 0\n2 lesion 20 60 255 255\n")
    look = dict(labels_only=True, size=(48, 48), ortho=True)
    assert not labels.info()["cached_label_scene"]
    first = dasray.render(scan, labels=labels, label_colors=table, **look).rgb
    assert labels.info()["cached_label_scene"] and labels.info()["label_scenes_built"] == 1
    again = dasray.render(scan, labels=labels, label_colors=table, view="left", **look).rgb
    assert labels.info()["label_scenes_built"] == 1
    fresh = dasray.render(scan, labels=dasray.Volume(array.copy()), label_colors=table, view="left", **look).rgb
    assert np.array_equal(again, fresh)
    # New styles, a new smoothing, another scan: each builds once more.
    table.write_text("0 background 0 0 0 0\n2 lesion 255 40 20 255\n")
    red = dasray.render(scan, labels=labels, label_colors=table, **look).rgb
    assert labels.info()["label_scenes_built"] == 2 and not np.array_equal(red, first)
    dasray.render(scan, labels=labels, label_colors=table, label_smoothing=0.5, **look)
    assert labels.info()["label_scenes_built"] == 3
    dasray.render(dasray.Volume(np.zeros((40, 40, 40), np.int16)), labels=labels, label_colors=table,
                  label_smoothing=0.5, **look)
    assert labels.info()["label_scenes_built"] == 4
    # Label voxels edited in place (the Volume wraps the array): the next render sees them.
    array[:] = 0
    assert dasray.render(scan, labels=labels, label_colors=table, label_smoothing=0.5, **look).rgb.sum() == 0
    assert labels.info()["label_scenes_built"] == 5
    labels.modified()
    assert not labels.info()["cached_label_scene"]
