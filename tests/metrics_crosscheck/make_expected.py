#!/usr/bin/python3
"""Regenerates the metrics cross-check data: small seeded test PNGs in images/ and, in
expected.json, the values independent implementations give for them.

  MSE, PSNR, SSIM       scikit-image (skimage.metrics, Debian python3-skimage)
  LCC, SROCC            SciPy (scipy.stats.pearsonr / spearmanr)
  MS-SSIM, SNR, entropy, entropy_2d, contrast, rms_contrast, sharpness
                        direct NumPy transcriptions of the definitions below, written apart
                        from the C++ (2-D window convolution instead of separable passes, etc.)

Run with Debian's interpreter:  /usr/bin/python3 tests/metrics_crosscheck/make_expected.py
(apt-get install python3-skimage python3-scipy python3-numpy python3-pil). CI does not run
this: tests/metrics_test.cpp reads the committed PNGs and JSON.
"""
import json
import math
import pathlib
import warnings

import numpy as np
import PIL
import scipy
import scipy.ndimage as ndi
import scipy.signal
import scipy.stats
import skimage
from PIL import Image
from skimage.metrics import mean_squared_error, peak_signal_noise_ratio, structural_similarity

HERE = pathlib.Path(__file__).resolve().parent
IMAGES = HERE / "images"
MS_WEIGHTS = [0.0448, 0.2856, 0.3001, 0.2363, 0.1333]
C1 = (0.01 * 255) ** 2
C2 = (0.03 * 255) ** 2


# ---------------------------------------------------------------- test images (seeded)
def render_like(w, h, rng, radius_frac=0.36):
    """Black background with a shaded, textured disk: mostly-background like a volume render."""
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    cx, cy, r = 0.52 * w, 0.47 * h, radius_frac * min(w, h)
    d = np.hypot(x - cx, y - cy) / r
    shade = np.clip(1.0 - d * d, 0.0, 1.0) ** 0.5
    texture = 0.75 + 0.25 * np.sin(x * 0.45) * np.cos(y * 0.3)
    img = 230.0 * shade * texture
    img[(d < 0.35) & (x > cx)] *= 0.55  # a darker inner structure
    img += rng.normal(0.0, 1.0, img.shape) * (d < 1.0)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def add_noise(img, rng, sigma):
    """Gaussian noise on the foreground only, so the background stays black."""
    fg = img > 0
    noisy = img.astype(np.float64) + rng.normal(0.0, sigma, img.shape) * (fg if img.ndim == 2 else fg.any(-1, keepdims=True))
    return np.clip(np.rint(noisy), 0, 255).astype(np.uint8)


def blur(img, sigma):
    s = (sigma, sigma, 0) if img.ndim == 3 else sigma
    return np.clip(np.rint(ndi.gaussian_filter(img.astype(np.float64), s)), 0, 255).astype(np.uint8)


def shift_right(img, pixels):
    out = np.zeros_like(img)
    out[:, pixels:] = img[:, :-pixels]
    return out


def colourise(gray, rng):
    g = gray.astype(np.float64)
    h, w = gray.shape
    tint = np.linspace(0.6, 1.0, w)[None, :]
    rgb = np.stack([g, g * tint, g * tint[:, ::-1] * 0.9], axis=-1)
    return np.clip(np.rint(rgb), 0, 255).astype(np.uint8)


def make_images():
    rng = np.random.default_rng(20240604)
    imgs = {}
    g64 = render_like(64, 64, rng)
    imgs["g64_base.png"] = g64
    imgs["g64_noise.png"] = add_noise(g64, rng, 6.0)
    imgs["g64_blur.png"] = blur(g64, 1.2)
    imgs["g64_shift2.png"] = shift_right(g64, 2)
    imgs["g64_const.png"] = np.full((64, 64), 128, np.uint8)
    rgb = colourise(render_like(80, 72, rng, 0.4), rng)
    imgs["rgb80x72_base.png"] = rgb
    imgs["rgb80x72_noise.png"] = add_noise(rgb, rng, 5.0)
    alpha = np.kron(rng.integers(0, 256, (9, 10), dtype=np.uint8), np.ones((8, 8), np.uint8))[..., None]
    imgs["rgba80x72_blur.png"] = np.concatenate([blur(rgb, 1.0), alpha], axis=-1)  # alpha is ignored
    g184 = render_like(184, 176, rng)
    imgs["g184x176_base.png"] = g184
    imgs["g184x176_noise.png"] = add_noise(g184, rng, 4.0)
    imgs["g184x176_blur.png"] = blur(g184, 1.5)
    imgs["g184x176_shift2.png"] = shift_right(g184, 2)
    IMAGES.mkdir(exist_ok=True)
    for name, arr in imgs.items():
        Image.fromarray(arr).save(IMAGES / name, optimize=True)
    return list(imgs)


PAIRS = [
    ("g64_base.png", "g64_base.png"),
    ("g64_base.png", "g64_noise.png"),
    ("g64_base.png", "g64_blur.png"),
    ("g64_base.png", "g64_shift2.png"),
    ("g64_base.png", "g64_const.png"),
    ("g64_const.png", "g64_const.png"),
    ("rgb80x72_base.png", "rgb80x72_noise.png"),
    ("rgb80x72_base.png", "rgba80x72_blur.png"),
    ("g184x176_base.png", "g184x176_noise.png"),
    ("g184x176_base.png", "g184x176_blur.png"),
    ("g184x176_base.png", "g184x176_shift2.png"),
]


# ---------------------------------------------------------------- reading and transcriptions
def load_gray(name):
    """8-bit PNG -> float64 luminance 0..255 (BT.601, alpha ignored), as the C++ converts."""
    arr = np.asarray(Image.open(IMAGES / name))
    if arr.ndim == 2:
        return arr.astype(np.float64)
    c = arr[..., :3].astype(np.float64)
    return 0.299 * c[..., 0] + 0.587 * c[..., 1] + 0.114 * c[..., 2]


def grey_bins(a):
    return np.clip(np.floor(a + 0.5), 0, 255).astype(np.int64)


def shannon_bits(counts):
    p = counts[counts > 0] / counts.sum()
    return float(-(p * np.log2(p)).sum()) + 0.0  # no "-0.0" for a constant image


def entropy_1d(a):
    return shannon_bits(np.bincount(grey_bins(a).ravel(), minlength=256))


def entropy_2d(a):
    """Eq. 20: joint histogram of (grey level, mean of the 3x3 window cut at the border)."""
    h, w = a.shape
    padded = np.full((h + 2, w + 2), np.nan)
    padded[1:-1, 1:-1] = a
    stack = np.stack([padded[dy:dy + h, dx:dx + w] for dy in range(3) for dx in range(3)])
    mean = np.nansum(stack, axis=0) / np.sum(~np.isnan(stack), axis=0)
    joint = grey_bins(a).ravel() * 256 + grey_bins(mean).ravel()
    return shannon_bits(np.bincount(joint, minlength=256 * 256))


def sharpness(a):
    """Eq. 22 per pixel: forward differences over x <= M-2, y <= N-2."""
    base = a[:-1, :-1]
    dx = a[:-1, 1:] - base
    dy = a[1:, :-1] - base
    return float(np.sqrt(dx * dx + dy * dy).mean())


def snr(ref, test):
    signal, noise = float((ref * ref).sum()), float(((ref - test) ** 2).sum())
    if noise == 0:
        return math.nan if signal == 0 else math.inf
    return 10 * math.log10(signal / noise)


def gaussian_window(size=11, sigma=1.5):
    r = size // 2
    y, x = np.mgrid[-r:r + 1, -r:r + 1].astype(np.float64)
    g = np.exp(-(x * x + y * y) / (2 * sigma * sigma))
    return g / g.sum()


def ssim_terms(x, y):
    """Wang et al. 2004 with 'valid' windows: returns (mean SSIM, mean c*s)."""
    win = gaussian_window()
    f = lambda im: scipy.signal.convolve2d(im, win, mode="valid")  # window is symmetric
    mx, my = f(x), f(y)
    sxx, syy, sxy = f(x * x) - mx * mx, f(y * y) - my * my, f(x * y) - mx * my
    cs = (2 * sxy + C2) / (sxx + syy + C2)
    lum = (2 * mx * my + C1) / (mx * mx + my * my + C1)
    return float((lum * cs).mean()), float(cs.mean())


def halve(im):
    h, w = im.shape[0] // 2, im.shape[1] // 2
    return im[:2 * h, :2 * w].reshape(h, 2, w, 2).mean(axis=(1, 3))


def ms_ssim(x, y):
    """Wang et al. 2003: prod_{j<5} cs_j^w_j * ssim_5^w_5 with 2x2 averaging between scales."""
    if min(x.shape) >> 4 < 11:
        return math.nan
    value = 1.0
    for j, weight in enumerate(MS_WEIGHTS):
        s, cs = ssim_terms(x, y)
        value *= max(s if j == 4 else cs, 0.0) ** weight
        x, y = halve(x), halve(y)
    return value


def correlations(a, b):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # constant input: SciPy warns and returns NaN
        return float(scipy.stats.pearsonr(a, b)[0]), float(scipy.stats.spearmanr(a, b)[0])


def pointwise(a, b):
    if a.size == 0:
        return dict(mse=math.nan, psnr=math.nan, snr=math.nan, lcc=math.nan, srocc=math.nan)
    err = mean_squared_error(a, b)
    with np.errstate(divide="ignore"):
        ps = math.inf if err == 0 else peak_signal_noise_ratio(a, b, data_range=255)
    lcc, srocc = correlations(a.ravel(), b.ravel())
    return dict(mse=float(err), psnr=float(ps), snr=snr(a, b), lcc=lcc, srocc=srocc)


def jsonable(v):
    if isinstance(v, dict):
        return {k: jsonable(x) for k, x in v.items()}
    if math.isnan(v):
        return None
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return v


def main():
    names = make_images()
    images = {}
    for name in names:
        a = load_gray(name)
        images[name] = dict(entropy=entropy_1d(a), entropy_2d=entropy_2d(a), contrast=float(a.mean() * a.std()),
                            rms_contrast=float(a.std()), sharpness=sharpness(a))
    pairs = []
    for na, nb in PAIRS:
        a, b = load_gray(na), load_gray(nb)
        full = pointwise(a, b)
        ssim = structural_similarity(a, b, gaussian_weights=True, sigma=1.5, use_sample_covariance=False,
                                     data_range=255)
        own_ssim = ssim_terms(a, b)[0]
        assert abs(own_ssim - ssim) < 1e-10, (na, nb, own_ssim, ssim)  # the transcription agrees
        full.update(ssim=float(ssim), ms_ssim=ms_ssim(a, b))
        mask = (np.abs(a) > 0.5) | (np.abs(b) > 0.5)
        pairs.append(dict(a=na, b=nb, full=full, masked=pointwise(a[mask], b[mask]),
                          mask_pixels=int(mask.sum())))
    out = dict(generator="tests/metrics_crosscheck/make_expected.py",
               versions=dict(numpy=np.__version__, scipy=scipy.__version__, skimage=skimage.__version__,
                             pillow=PIL.__version__),
               images=jsonable(images), pairs=[dict(p, full=jsonable(p["full"]), masked=jsonable(p["masked"]))
                                               for p in pairs])
    (HERE / "expected.json").write_text(json.dumps(out, indent=1, allow_nan=False) + "\n")


if __name__ == "__main__":
    main()
