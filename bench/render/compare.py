#!/usr/bin/env python3
"""Image statistics for bench/run-render.sh. Not a test.

  compare.py rmse IMAGE REF          -> "rmse rel_rmse"  (linear RGB, all pixels and channels;
                                        rel_rmse = rmse / mean(REF))
  compare.py agree A B [--block 8]   -> JSON: means, ratio of means, per-pixel relative
                                        difference of luminance (mean, p99) over all pixels and
                                        per region, and the same for BxB block means (noise
                                        averaged away: what is left is systematic)
Images are read with Mitsuba's Bitmap (OpenEXR), which the bench venv has anyway.
"""
import json
import sys

import numpy as np
import mitsuba as mi

mi.set_variant("scalar_rgb")


def read(path):
    b = mi.Bitmap(path).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, False)
    return np.array(b, dtype=np.float64)


def luminance(a):
    return a @ np.array([0.2126, 0.7152, 0.0722])  # Rec.709, the probes' primaries


def rel_stats(a, b, mask=None):
    la, lb = luminance(a), luminance(b)
    den = 0.5 * (np.abs(la) + np.abs(lb))
    ok = den > 1e-12 * max(la.mean(), 1e-30)
    if mask is not None:
        ok &= mask
    r = np.abs(la - lb)[ok] / den[ok]
    return {"n": int(ok.sum()), "mean": round(float(r.mean()), 5), "p99": round(float(np.percentile(r, 99)), 5),
            "ratio_of_means": round(float(la[ok].mean() / lb[ok].mean()), 5)}


def blocks(a, k):
    h, w = a.shape[0] // k * k, a.shape[1] // k * k
    return a[:h, :w].reshape(h // k, k, w // k, k, 3).mean(axis=(1, 3))


def main():
    if len(sys.argv) >= 4 and sys.argv[1] == "rmse":
        img, ref = read(sys.argv[2]), read(sys.argv[3])
        if img.shape != ref.shape:
            raise SystemExit(f"{sys.argv[2]}: size {img.shape} differs from {sys.argv[3]}'s {ref.shape}")
        rmse = float(np.sqrt(np.mean((img - ref) ** 2)))
        print(f"{rmse:.6g} {rmse / ref.mean():.6g}")
    elif len(sys.argv) >= 4 and sys.argv[1] == "agree":
        k = int(sys.argv[5]) if len(sys.argv) >= 6 and sys.argv[4] == "--block" else 8
        a, b = read(sys.argv[2]), read(sys.argv[3])
        out = {"a": sys.argv[2], "b": sys.argv[3], "mean_a": float(a.mean()), "mean_b": float(b.mean()),
               "ratio_of_means_rgb": [round(float(a[..., c].mean() / b[..., c].mean()), 5) for c in range(3)],
               "pixel": rel_stats(a, b), f"block{k}": rel_stats(blocks(a, k), blocks(b, k))}
        regions = region_masks(a.shape[1], a.shape[0])  # the default camera's sphere/ground/sky
        for name, m in regions.items():
            if m.sum() == 0:
                continue  # the default camera sees no sky: its view's top edge is the horizon
            out[name] = rel_stats(a, b, m)
            out[name + f"_block{k}"] = rel_stats(blocks(a, k), blocks(b, k), blocks(np.repeat(m[..., None], 3, 2).astype(float), k)[..., 0] > 0.999)
        print(json.dumps(out))
    else:
        raise SystemExit(__doc__)


def region_masks(w, h, fov_deg=30.0, distance=6.0, el_deg=15.0):
    """Which pixel centres see the sphere, the ground or the sky: the default camera of
    probe-render-sphere (render.h), traced analytically."""
    e = np.radians(el_deg)
    cam = np.array([0, 1 + distance * np.sin(e), -distance * np.cos(e)])  # azimuth 0
    fwd = np.array([0, 1, 0]) - cam
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, [0, 1, 0])
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    th = np.tan(np.radians(fov_deg) / 2)
    ys, xs = np.meshgrid(np.arange(h) + 0.5, np.arange(w) + 0.5, indexing="ij")
    sx, sy = (2 * xs / w - 1) * th * w / h, (1 - 2 * ys / h) * th
    d = fwd + sx[..., None] * right + sy[..., None] * up
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    oc = cam - np.array([0, 1, 0])
    b = d @ oc
    c = oc @ oc - 1
    sphere = b * b - c > 0
    ground = (~sphere) & (d[..., 1] < 0)
    return {"sphere": sphere, "ground": ground, "sky": ~sphere & ~ground}


if __name__ == "__main__":
    main()
