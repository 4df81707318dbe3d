"""Transfer functions, metrics with the CLI's names, phantoms, and the per-volume caches."""
import json
import math

import numpy as np
import pytest

import dasray
from conftest import read_png


def test_transfer_function_points_presets_and_json(tmp_path):
    tf = dasray.TransferFunction([(0, (0, 0, 0), 0.0), (100, (1, 0.5, 0.25), 0.5)], name="ramp")
    assert tf.name == "ramp" and len(tf.points) == 2
    r, g, b, a = tf(50)
    assert (r, g, b, a) == pytest.approx((0.5, 0.25, 0.125, 0.25))
    assert tf.first_opaque_value == 0  # opacity rises from the first point on
    path = tmp_path / "ramp.json"
    tf.save(path)
    assert json.loads(path.read_text())["points"][1] == {"value": 100, "color": [1, 0.5, 0.25], "opacity": 0.5}
    back = dasray.TransferFunction.load(str(path))
    assert back.name == "ramp" and back.points == tf.points
    assert set(dasray.TransferFunction.preset_names()) >= {"ct-bone", "ct-soft", "ct-angio", "ct-lung", "gray"}
    vol = dasray.phantom("shepp-logan", 32)
    bone = dasray.TransferFunction.preset("ct-bone", vol)
    assert np.array_equal(dasray.render(vol, bone, size=(24, 24)).rgb,
                          dasray.render(vol, preset="ct-bone", size=(24, 24)).rgb)
    window = dasray.TransferFunction.window(level=40, width=400)
    assert np.array_equal(dasray.render(vol, window, size=(24, 24)).rgb,
                          dasray.render(vol, window=400, level=40, size=(24, 24)).rgb)


def test_compare_and_metrics_match_the_cli(cli, tmp_path):
    vol = dasray.phantom("shepp-logan", 48)
    a = dasray.render(vol, size=(64, 64), mode="das")
    b = dasray.render(vol, size=(64, 64), mode="das", d1=1.0, d2=4.0)
    a.save(tmp_path / "a.png")
    b.save(tmp_path / "b.png")
    assert np.array_equal(read_png(tmp_path / "a.png"), a.rgb)
    result = cli("compare", tmp_path / "a.png", tmp_path / "b.png", "--json")
    assert result.returncode == 0, result.stderr
    expected = json.loads(result.stdout)
    ours = dasray.compare(a.rgb, b.rgb)
    # JSON has no inf/nan: the CLI writes null and names the kind under "nonfinite"; Python
    # returns the float itself.
    nonfinite = expected.pop("nonfinite", {})
    assert list(ours) == list(expected) == dasray.metric_names()
    for name, value in expected.items():
        if value is None:
            assert nonfinite.get(name) in ("nan", "inf", "-inf"), name
            assert str(ours[name]) == nonfinite[name], name
        else:
            assert ours[name] == pytest.approx(value, rel=1e-9, abs=1e-12), name
    result = cli("metrics", tmp_path / "b.png", "--json")
    expected = json.loads(result.stdout)
    assert dasray.metrics(b.rgb) == pytest.approx(expected, rel=1e-9)
    assert dasray.compare(a.rgb, a.rgb, metrics="psnr,ssim")["psnr"] == float("inf")
    with pytest.raises(ValueError, match="unknown metric 'sharp'"):
        dasray.compare(a.rgb, b.rgb, metrics="sharp")
    with pytest.raises(ValueError, match="same size"):
        dasray.compare(a.rgb, b.rgb[:10])
    # float renders go through the same luma
    assert dasray.compare(a.premultiplied, a.rgb, metrics="psnr")["psnr"] > 50


def test_phantoms():
    head = dasray.phantom("shepp-logan", 32)
    assert head.dims == (32, 32, 32) and head.dtype == np.int16
    assert head.value_range[0] <= -900 and head.value_range[1] >= 300
    ml = dasray.phantom("marschner-lobb", 17)
    assert ml.dtype == np.float32 and 0 <= ml.value_range[0] and ml.value_range[1] <= 1


def test_cached_tables_give_the_same_image_as_fresh_ones():
    vol = dasray.phantom("shepp-logan", 48)
    assert not vol.info()["cached_gradients"]
    dasray.render(vol, mode="das", size=(48, 48))
    assert vol.info()["cached_gradients"] and vol.info()["cached_macrocells"]
    again = dasray.render(vol, mode="das", view="left", size=(48, 48))
    fresh = dasray.render(dasray.phantom("shepp-logan", 48), mode="das", view="left", size=(48, 48))
    assert np.array_equal(again.rgb, fresh.rgb)
    vol.modified()
    assert not vol.info()["cached_gradients"]


def test_bounded_das_and_cubic_keep_their_parts_on_the_volume():
    vol = dasray.phantom("shepp-logan", 40)
    assert not vol.info()["cached_das_bounds"] and not vol.info()["cached_cubic"]
    bounded = dasray.render(vol, mode="das", das_rule="bounded", size=(40, 40))
    cubic = dasray.render(vol, filter="cubic", size=(40, 40))
    assert vol.info()["cached_das_bounds"] and vol.info()["cached_cubic"]
    # the kept parts give the pictures a fresh volume gives
    fresh = dasray.phantom("shepp-logan", 40)
    assert np.array_equal(dasray.render(vol, mode="das", das_rule="bounded", size=(40, 40)).rgb, bounded.rgb)
    assert np.array_equal(dasray.render(fresh, mode="das", das_rule="bounded", size=(40, 40)).rgb, bounded.rgb)
    assert np.array_equal(dasray.render(fresh, filter="cubic", size=(40, 40)).rgb, cubic.rgb)
    vol.modified()
    assert not vol.info()["cached_das_bounds"] and not vol.info()["cached_cubic"]
