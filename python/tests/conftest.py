"""Shared fixtures: the CLI binary, the real scans (tests skip with a message when absent),
and PNG reading for the CLI comparisons."""
import os
import pathlib
import subprocess

import numpy as np
import pytest

import dasray

SOURCE_DIR = pathlib.Path(os.environ.get("DASRAY_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
SHARED_DATA = pathlib.Path(os.environ.get("DASRAY_SHARED_DATA", SOURCE_DIR.parent / "shared" / "data"))
CLI = os.environ.get("DASRAY_CLI", str(SOURCE_DIR / "build" / "release" / "dasray"))
CRANIUM = pathlib.Path("/usr/share/doc/invesalius-examples/examples/Cranium.inv3")


def shared_scan(relative):
    """Path of a real scan under ../shared/data, or skip the test saying which is missing."""
    path = SHARED_DATA / relative
    if not path.exists():
        pytest.skip(f"real scan {relative} not found under {SHARED_DATA}")
    return path


def read_png(path):
    """Pixels of a PNG as a uint8 array (PIL, a dependency of matplotlib)."""
    from PIL import Image
    with Image.open(path) as image:
        return np.asarray(image).copy()


def run_cli(*args):
    """Runs `dasray ARGS...`; returns the completed process (stdout/stderr as text)."""
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=300)


def psnr(a, b):
    """PSNR in dB of the luma of two uint8 RGB images, through the library's metric."""
    return dasray.compare(a, b, metrics="psnr")["psnr"]


@pytest.fixture(scope="session")
def cli():
    if not pathlib.Path(CLI).exists():
        pytest.skip(f"the dasray CLI is not built at {CLI}")
    return run_cli
