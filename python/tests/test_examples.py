"""The example script and notebook run and write their figures."""
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

from conftest import CRANIUM, SHARED_DATA, SOURCE_DIR, read_png

EXAMPLES = SOURCE_DIR / "examples" / "python"
HEAD_CT = SHARED_DATA / "ct_head_invesalius_0051" / "ct0051.nhdr"


def environment():
    env = dict(os.environ)
    env["MPLBACKEND"] = "Agg"
    # absolute, since the notebook's kernel starts in the notebook's folder
    import dasray
    env["PYTHONPATH"] = os.pathsep.join([str(pathlib.Path(dasray.__file__).resolve().parents[1])] +
                                        [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    return env


def test_six_views_script(tmp_path):
    pytest.importorskip("matplotlib", reason="python3-matplotlib is not installed")
    scan = CRANIUM if CRANIUM.exists() else HEAD_CT
    if not scan.exists():
        pytest.skip(f"no head CT: neither {CRANIUM} nor {HEAD_CT}")
    out = tmp_path / "six_views.png"
    # a smaller figure than the default keeps the test short; the default is the same code
    result = subprocess.run([sys.executable, EXAMPLES / "six_views.py", scan, "-o", out, "--size", "160"],
                            capture_output=True, text=True, timeout=500, env=environment())
    assert result.returncode == 0, result.stderr
    pixels = read_png(out)
    assert pixels.shape[0] > 400 and pixels.shape[1] > 600
    assert pixels[..., :3].max() > 200  # bone is bright, not a black figure
    for view in ("anterior", "posterior", "left", "right", "superior", "inferior"):
        assert view in result.stdout


def test_notebook_runs_headless(tmp_path):
    pytest.importorskip("nbconvert", reason="python3-nbconvert is not installed")
    pytest.importorskip("ipykernel", reason="python3-ipykernel is not installed")
    jupyter = shutil.which("jupyter-nbconvert") or shutil.which("jupyter")
    command = ([jupyter] if jupyter.endswith("nbconvert") else [jupyter, "nbconvert"]) if jupyter else \
        [sys.executable, "-m", "nbconvert"]
    env = environment()
    env["DASRAY_EXAMPLE_OUT"] = str(tmp_path)
    env["DASRAY_SHARED_DATA"] = str(SHARED_DATA)
    result = subprocess.run(command + ["--to", "notebook", "--execute", "--ExecutePreprocessor.timeout=400",
                                       "--output-dir", str(tmp_path), str(EXAMPLES / "six_views.ipynb")],
                            capture_output=True, text=True, timeout=500, env=env)
    assert result.returncode == 0, result.stderr[-3000:]
    for name in ("notebook_six_views.png", "notebook_tf_tweak.png"):
        assert read_png(tmp_path / name)[..., :3].max() > 200, name
    executed = (tmp_path / "six_views.ipynb").read_text()
    assert "image/png" in executed  # the Rendering displayed itself
