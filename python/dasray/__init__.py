"""dasray: CPU volume ray casting (ray-casting DAS) for CT and MRI, from numpy.

    import dasray
    vol = dasray.read("head.nrrd")                  # or dasray.Volume(array, spacing=...)
    img = dasray.render(vol, preset="ct-bone", view="left", size=(512, 512))
    img.rgba                                         # H x W x 4 uint8, straight alpha

Every keyword of `render` is an option of `dasray render` with '-' written '_', with the same
default and the same check (the CLI's own option parser validates it). Conventions, and what
is copied when: docs/PYTHON.md.
"""

import json as _json
import os as _os
import struct as _struct
import zlib as _zlib

import numpy as _np

from . import _dasray
from ._dasray import Rendering, TransferFunction, Volume, compare, metric_names, metrics, phantom

__all__ = ["Volume", "Rendering", "TransferFunction", "read", "render", "phantom", "compare", "metrics",
           "metric_names", "render_options", "views", "reslice", "Slice"]

# The six radiological views of `dasray render --view`.
views = ("anterior", "posterior", "left", "right", "superior", "inferior")

# Options of `dasray render` that make no sense on an in-memory volume: the input and its
# loading (dasray.read takes those) and the outputs (the Rendering is the output).
_READER_OPTIONS = ("dims", "type", "spacing", "endian", "header-bytes", "series", "allow-irregular-spacing",
                   "resample", "orientation", "flip")
_REPEATABLE = {"flip"}  # flip=("x", "z") is --flip=x --flip=z, in order
_NOT_RENDER_OPTIONS = set(_READER_OPTIONS) | {"phantom", "phantom-size", "output", "float-output", "json",
                                              "help"}
_OPTIONS = {name: (is_flag, description) for name, is_flag, description in _dasray._render_options()
            if name not in _NOT_RENDER_OPTIONS}
_FLAGS = {name: is_flag for name, (is_flag, _) in _OPTIONS.items()}


def render_options():
    """{keyword: description} for every keyword `render` takes (the options of `dasray render`)."""
    return {name.replace("-", "_"): description for name, (_, description) in _OPTIONS.items()}


def _text(value, keyword):
    """One command-line value: numbers exactly (repr round-trips), sequences comma-separated."""
    if isinstance(value, (bool, _np.bool_)):
        raise ValueError(f"{keyword}: expected a value, not {value!r}")
    if isinstance(value, _np.generic):
        value = value.item()
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (int, str)):
        return str(value)
    if isinstance(value, _os.PathLike):
        return _os.fspath(value)
    try:
        items = list(value)
    except TypeError:
        raise ValueError(f"{keyword}: unsupported value {value!r}") from None
    return ",".join(_text(item, keyword) for item in items)


def _arguments(options, known):
    """Keyword arguments as `dasray` flags, refusing names the command does not have."""
    args = []
    for keyword, value in options.items():
        name = keyword.replace("_", "-")
        if name not in known:
            raise ValueError(f"unknown option {keyword!r}; expected one of: " +
                             ", ".join(sorted(k.replace("-", "_") for k in known)))
        if value is None:
            continue
        if known[name]:  # a flag
            if not isinstance(value, (bool, _np.bool_)):
                raise ValueError(f"{keyword}: expected True or False, not {value!r}")
            if value:
                args.append("--" + name)
            continue
        if name in _REPEATABLE and not isinstance(value, str):
            args.extend(f"--{name}={_text(item, keyword)}" for item in value)
            continue
        args.append(f"--{name}={_text(value, keyword)}")  # '=' keeps a negative number a value
    return args


def read(path, **reader_options):
    """Reads a volume file or DICOM folder as `dasray render` does (every format it reads).

    reader_options are its volume flags: dims=(x, y, z), type="int16", spacing=(x, y, z) and
    endian, header_bytes for a raw file; series, allow_irregular_spacing for DICOM;
    resample=(x, y, z); orientation="RAS" (a three-letter code: where the x, y, z index axes
    point, for a file whose header has none or a wrong one) and flip="x" or flip=("x", "z")
    (reverse index axes in the patient frame, in order), as the CLI's --orientation / --flip. Returns a Volume that owns its voxels (`.array` is a read-only
    [z, y, x] view). Raises OSError for a missing or malformed file, ValueError for bad options.
    """
    known = {name: name == "allow-irregular-spacing" for name in _READER_OPTIONS}
    return _dasray._read(_arguments(reader_options, known) + ["--", _os.fspath(path)])


def render(volume, tf=None, labels=None, label_colors=None, labels_only=False, label_smoothing=1.0, **options):
    """Renders `volume` (a Volume, or a 3-D numpy array taken as [z, y, x]) to a Rendering.

    tf: None (the CLI's choice: `preset`, `window`/`level`, else ct-bone for HU data and gray
    otherwise), a TransferFunction, or the path of a transfer-function JSON file.
    options: every option of `dasray render` with '_' for '-', e.g. mode="das", view="left",
    size=(512, 512) or "512x512", crop=(x0, x1, y0, y1, z0, z1) in voxel indices, clip=(nx,
    ny, nz, d) in LPS mm, threads=0, no_jitter=True. Same defaults, same checks (ValueError
    with the CLI's message). The GIL is released while rendering; Ctrl-C stops the render
    within a tile and raises KeyboardInterrupt.
    labels: a label map (a Volume, or an integer [z, y, x] array on the volume's grid) drawn as
    smooth per-label surfaces inside the scan (fixed mode; docs/LABELS.md); label_colors: an
    ITK-SNAP label description or Slicer .ctbl file (default palette without); labels_only:
    the labels alone; label_smoothing: the indicator's Gaussian sigma in voxels.
    """
    if not isinstance(volume, Volume):
        volume = Volume(_np.asanyarray(volume))
    if labels is not None and not isinstance(labels, Volume):
        array = _np.asanyarray(labels)
        if array.dtype not in (_np.uint8, _np.uint16, _np.int16):
            if array.size and (array.min() < 0 or array.max() > 65535 or not _np.all(array == _np.round(array))):
                raise ValueError("labels: expected integer labels 0..65535")
            array = array.astype(_np.uint16)
        labels = Volume(array, axes=volume.axes, spacing=volume.spacing, origin=volume.origin,
                        direction=volume.direction)
    size = options.get("size")
    if size is not None and not isinstance(size, str):
        try:
            width, height = size
        except (TypeError, ValueError):
            raise ValueError(f"size: expected (width, height) or 'WIDTHxHEIGHT', not {size!r}") from None
        options["size"] = f"{_text(width, 'size')}x{_text(height, 'size')}"
    tf_object = None
    if isinstance(tf, TransferFunction):
        tf_object = tf
    elif tf is not None:
        if "tf" in options:
            raise ValueError("tf given twice")
        options["tf"] = tf
    colors = None if label_colors is None else _os.fspath(label_colors)
    return _dasray._render(volume, _arguments(options, _FLAGS), tf_object, labels, colors, bool(labels_only),
                           float(label_smoothing))


class Slice:
    """A slice (MPR) or thick slab of a volume, as `dasray slice` samples it.

    values: float32 [rows, columns], the scan's units (HU for CT), NaN outside the volume;
    row 0 is the image top. position_mm: where the plane sits along its axis (S for axial, P
    for coronal, L for sagittal, the normal for oblique). pixel_mm: the square pixel's size.
    origin, right, down, normal: pixel (0, 0)'s world position and the image axes, LPS mm.
    """

    def __init__(self, fields):
        self.__dict__.update(fields)

    def grey(self, window, level):
        """uint8 [rows, columns]: clamp((v - (level - window/2)) / window, 0, 1) * 255, NaN -> 0,
        the pixels of `dasray slice --window W --level L`'s PNG."""
        return _dasray._window_level(self.values, float(window), float(level))

    def __repr__(self):
        rows, columns = self.values.shape
        return (f"<dasray.Slice {columns}x{rows} at {self.position_mm:.2f} mm, {self.pixel_mm:.3f} mm pixels, "
                f"{self.slab_planes} plane{'s' if self.slab_planes != 1 else ''}>")


def reslice(volume, plane="axial", position=None, index=None, normal=None, pixel=0.0, slab=0.0, slab_mode="mip",
            filter="trilinear"):
    """A Slice of `volume` (a Volume, or a 3-D [z, y, x] array) in patient orientation with the
    radiological conventions of `dasray slice`: axial seen from the feet and coronal from the
    front (the patient's right on the image left), sagittal from the patient's left.

    plane: "axial", "coronal", "sagittal" or "oblique" (with normal=(nx, ny, nz) in LPS);
    position: mm along the plane's axis, or index: the voxel plane K along the volume axis
    nearest the normal (default: the volume's centre); pixel: mm (0: the finest in-plane
    spacing); slab: mm of a thick slab projected with slab_mode "mip", "minip" or "mean";
    filter: "trilinear" or "nearest". Raises ValueError with the CLI's message for bad values.
    """
    if not isinstance(volume, Volume):
        volume = Volume(_np.asanyarray(volume))
    return Slice(_dasray._reslice(volume, plane, position, index, normal, float(pixel), float(slab), slab_mode, filter))


# --- Pythonic extras on the compiled classes -------------------------------------------------

def _from_nibabel(img):
    """A Volume over a nibabel image's voxels ([x, y, z], usually F-ordered: no copy when they
    are already in memory as uint8/int16/uint16/float32). The RAS+ affine becomes LPS: the
    first two world axes change sign. A scaled image (scl_slope) arrives as nibabel's floats."""
    affine = _np.asarray(img.affine, dtype=float)
    lps = _np.diag([-1.0, -1.0, 1.0, 1.0]) @ affine
    columns = lps[:3, :3]
    spacing = _np.linalg.norm(columns, axis=0)
    if not _np.all(spacing > 0):
        raise ValueError("nibabel image: its affine has a zero-length axis")
    data = _np.asanyarray(img.dataobj)
    if data.ndim == 4 and data.shape[3] == 1:
        data = data[..., 0]
    return Volume(data, axes="xyz", spacing=tuple(spacing), origin=tuple(lps[:3, 3]), direction=columns / spacing)


def _volume_repr(self):
    return (f"dasray.Volume(shape={self.shape}, axes={self.axes!r}, dtype={self.dtype}, "
            f"spacing={tuple(round(s, 4) for s in self.spacing)} mm, space='LPS'"
            f"{', copied' if self.copied else ''})")


def _png_bytes(rgb):
    """PNG of an H x W x 3 uint8 array (no filter, zlib level 6)."""
    height, width, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(height))

    def chunk(kind, data):
        return (_struct.pack(">I", len(data)) + kind + data +
                _struct.pack(">I", _zlib.crc32(kind + data) & 0xFFFFFFFF))

    header = _struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", _zlib.compress(raw, 6)) +
            chunk(b"IEND", b""))


def _rendering_save(self, path):
    """Writes the PNG `dasray render -o` writes: RGB composited over black."""
    with open(path, "wb") as out:
        out.write(_png_bytes(_np.ascontiguousarray(self.rgb)))


def _rendering_repr(self):
    s = self.stats
    return (f"dasray.Rendering({self.width}x{self.height}, mode={s['mode']!r}, tf={s['transfer_function']!r}, "
            f"{s['samples_per_ray']:.1f} samples/ray, {s['times_ms']['total']:.1f} ms)")


def _tf_save(self, path):
    """Writes the JSON `--tf` and TransferFunction.load read."""
    points = [{"value": value, "color": list(color), "opacity": opacity} for value, color, opacity in self.points]
    with open(path, "w") as out:
        _json.dump({"name": self.name, "points": points}, out, indent=1)


def _tf_repr(self):
    return f"dasray.TransferFunction({self.name!r}, {len(self.points)} points)"


Volume.from_nibabel = staticmethod(_from_nibabel)
Volume.__repr__ = _volume_repr
# The library fills a depth per pixel only where the mode finds a surface.
_all_depth = Rendering.depth.fget
Rendering.depth = property(lambda self: _all_depth(self) if self.stats["mode"] in ("iso", "das-iso") else None,
                           doc="H x W float32 mm from the eye to the surface (iso, das-iso; +inf on a miss), else None")
Rendering._repr_png_ = lambda self: _png_bytes(_np.ascontiguousarray(self.rgb))
Rendering.save = _rendering_save
Rendering.__repr__ = _rendering_repr
TransferFunction.save = _tf_save
TransferFunction.__repr__ = _tf_repr
