"""dasray.render equals `dasray render` of the same volume and options, pixel for pixel, and
reports the same stats keys and validation messages."""
import json

import numpy as np
import pytest

import dasray
from conftest import read_png, shared_scan

# (keyword arguments, the same as flags)
CASES = [
    ({}, []),
    ({"mode": "das", "view": "left", "size": (96, 80)}, ["--mode", "das", "--view", "left", "--size", "96x80"]),
    ({"mode": "mip", "azimuth": 30.0, "elevation": 15.5, "zoom": 1.3, "no_jitter": True},
     ["--mode", "mip", "--azimuth", "30", "--elevation", "15.5", "--zoom", "1.3", "--no-jitter"]),
    ({"mode": "iso", "iso": 300, "preset": "ct-soft", "crop": (4, 50, 0, 63, 10, 40), "threads": 1},
     ["--mode", "iso", "--iso", "300", "--preset", "ct-soft", "--crop", "4,50,0,63,10,40", "--threads", "1"]),
    ({"mode": "fixed", "clip": (0, -1, 0, 5.5), "step": 0.25, "no_shading": True, "window": 400, "level": 40},
     ["--clip", "0,-1,0,5.5", "--step", "0.25", "--no-shading", "--window", "400", "--level", "40"]),
    ({"mode": "das", "d1": 0.3, "d2": 1.5, "epsilon": 0.02, "step_gradient": "trilinear", "view": "superior",
      "shade_on_the_fly": True, "no_skip_empty": True},
     ["--mode", "das", "--d1", "0.3", "--d2", "1.5", "--epsilon", "0.02", "--step-gradient", "trilinear",
      "--view", "superior", "--shade-on-the-fly", "--no-skip-empty"]),
]


@pytest.mark.parametrize("keywords,flags", CASES)
def test_phantom_render_equals_cli_png(cli, tmp_path, keywords, flags):
    out = tmp_path / "cli.png"
    size = [] if "size" in keywords else ["--size", "72x64"]
    result = cli("render", "--phantom", "shepp-logan", "--phantom-size", 64, *size, *flags, "-o", out)
    assert result.returncode == 0, result.stderr
    options = {"size": (72, 64), **keywords}
    rendering = dasray.render(dasray.phantom("shepp-logan", 64), **options)
    expected = read_png(out)
    assert rendering.rgb.shape == expected.shape
    assert np.array_equal(rendering.rgb, expected)
    assert rendering.rgb.any(), "the render is black"


def test_real_ct_render_equals_cli_png(cli, tmp_path):
    scan = shared_scan("ct_head_invesalius_0051/ct0051.nhdr")
    out = tmp_path / "cli.png"
    result = cli("render", scan, "--mode", "das", "--view", "left", "--size", "160x128", "-o", out, "--json")
    assert result.returncode == 0, result.stderr
    rendering = dasray.render(dasray.read(scan), mode="das", view="left", size=(160, 128))
    assert np.array_equal(rendering.rgb, read_png(out))
    cli_stats = json.loads(result.stdout)
    assert set(rendering.stats) == set(cli_stats)
    assert set(rendering.stats["times_ms"]) == set(cli_stats["times_ms"])
    for key in ("rays", "samples", "terminated_early", "transfer_function", "dims", "mode"):
        assert rendering.stats[key] == cli_stats[key], key


def test_tf_file_and_object_match_cli(cli, tmp_path):
    tf = dasray.TransferFunction([(-200, (0.9, 0.6, 0.5), 0.0), (100, (0.9, 0.6, 0.5), 0.1),
                                  (900, (1, 1, 1), 0.6)], name="test")
    path = tmp_path / "tf.json"
    tf.save(path)
    out = tmp_path / "cli.png"
    result = cli("render", "--phantom", "shepp-logan", "--phantom-size", 48, "--size", "64x64", "--tf", path,
                 "-o", out)
    assert result.returncode == 0, result.stderr
    vol = dasray.phantom("shepp-logan", 48)
    by_object = dasray.render(vol, tf, size=(64, 64))
    by_path = dasray.render(vol, str(path), size=(64, 64))
    assert np.array_equal(by_object.rgb, read_png(out))
    assert np.array_equal(by_path.rgb, by_object.rgb)


@pytest.mark.parametrize("keywords,flags", [
    ({"d1": 0}, ["--d1", "0"]),
    ({"mode": "nope"}, ["--mode", "nope"]),
    ({"size": "12by4"}, ["--size", "12by4"]),
    ({"crop": (1, 2, 3)}, ["--crop", "1,2,3"]),
    ({"view": "superior", "elevation": 10}, ["--view", "superior", "--elevation", "10"]),
    ({"elevation": 95}, ["--elevation", "95"]),
    ({"threads": -1}, ["--threads", "-1"]),
])
def test_validation_messages_are_the_cli_messages(cli, keywords, flags):
    result = cli("render", "--phantom", "sphere", "--phantom-size", 8, *flags)
    assert result.returncode == 2
    message = result.stderr.strip().removeprefix("dasray: ").removesuffix(" (see --help)")
    with pytest.raises(ValueError) as caught:
        dasray.render(dasray.phantom("sphere", 8), **keywords)
    assert str(caught.value) == message


def test_every_cli_render_option_is_a_keyword():
    keywords = dasray.render_options()
    for name in ("mode", "d1", "d2", "d_material", "shade_on_the_fly", "enhance", "fuzzy_iterations", "distance",
                 "distance_k", "epsilon", "max_iterations", "step_gradient", "filter", "preset", "tf", "window",
                 "level", "view", "azimuth", "elevation", "zoom", "ortho", "crop", "clip", "size", "step",
                 "threads", "iso", "termination_opacity", "no_jitter", "no_early_termination", "no_skip_empty",
                 "no_shading", "preintegrate", "das_rule", "das_tolerance"):
        assert name in keywords, name
    with pytest.raises(ValueError, match="unknown option 'colour'"):
        dasray.render(dasray.phantom("sphere", 8), colour="red")
    with pytest.raises(ValueError, match="no_jitter: expected True or False"):
        dasray.render(dasray.phantom("sphere", 8), no_jitter=1)


def test_rendering_outputs():
    r = dasray.render(dasray.phantom("shepp-logan", 48), mode="iso", iso=300, size=(40, 30))
    assert r.rgba.shape == (30, 40, 4) and r.rgba.dtype == np.uint8
    assert r.premultiplied.shape == (30, 40, 4) and r.premultiplied.dtype == np.float32
    # straight alpha: colour times alpha gives back the premultiplied colour (to rounding)
    a = r.premultiplied[..., 3:]
    assert np.allclose(r.rgba[..., :3] / 255.0 * a, r.premultiplied[..., :3], atol=1 / 255.0)
    over_black = np.clip(r.premultiplied[..., :3], 0, 1) * 255
    assert np.abs(r.rgb - over_black).max() <= 0.5 + 1e-3
    assert r.depth is not None and r.depth.shape == (30, 40)
    hit = r.premultiplied[..., 3] > 0
    assert np.isfinite(r.depth[hit]).all() and np.isinf(r.depth[~hit]).all()
    assert dasray.render(dasray.phantom("shepp-logan", 48), size=(8, 8)).depth is None
    png = r._repr_png_()
    assert png.startswith(b"\x89PNG\r\n\x1a\n")
