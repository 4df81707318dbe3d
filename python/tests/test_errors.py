"""Library errors arrive as OSError / ValueError / MemoryError with the library's message."""
import pytest

import dasray


def test_missing_file_is_os_error(tmp_path, cli):
    missing = tmp_path / "nope.nrrd"
    result = cli("info", missing)
    with pytest.raises(OSError) as caught:
        dasray.read(missing)
    assert str(caught.value) == result.stderr.strip().removeprefix("dasray: ")
    assert "nope.nrrd" in str(caught.value)


def test_malformed_file_is_os_error(tmp_path):
    bad = tmp_path / "bad.nrrd"
    bad.write_bytes(b"NRRD0004\ntype: short\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n\n" + bytes(10))
    with pytest.raises(OSError, match="bad.nrrd"):
        dasray.read(bad)


def test_bad_reader_option_is_value_error(tmp_path):
    raw = tmp_path / "v.raw"
    raw.write_bytes(bytes(8))
    with pytest.raises(ValueError, match="needs both --dims X,Y,Z and --type"):
        dasray.read(raw, type="uint8")
    with pytest.raises(ValueError, match="unknown option 'colour'"):
        dasray.read(raw, colour=1)
    vol = dasray.read(raw, dims=(2, 2, 2), type="uint8")
    assert vol.dims == (2, 2, 2)


def test_memory_guard_is_memory_error(tmp_path):
    raw = tmp_path / "huge.raw"
    raw.write_bytes(bytes(8))
    with pytest.raises(MemoryError, match="MiB available"):
        dasray.read(raw, dims=(1 << 20, 1 << 20, 1 << 10), type="float32")


def test_bad_render_arguments_are_value_errors():
    vol = dasray.phantom("sphere", 8)
    with pytest.raises(ValueError, match="--view: sideways not in"):
        dasray.render(vol, view="sideways")
    with pytest.raises(ValueError, match="--preset|preset"):
        dasray.render(vol, preset="ct-nothing")
    with pytest.raises(OSError, match="missing.json"):
        dasray.render(vol, tf="missing.json")
    with pytest.raises(ValueError, match="size"):
        dasray.render(vol, size=(0, 4))
    with pytest.raises(ValueError):
        dasray.phantom("teapot", 8)
    with pytest.raises(ValueError, match="unsorted|sorted"):
        dasray.TransferFunction([(10, (1, 1, 1), 0.5), (0, (1, 1, 1), 0.5)])
