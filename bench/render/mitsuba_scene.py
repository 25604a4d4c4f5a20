#!/usr/bin/env python3
"""probe-render-sphere's default scene in Mitsuba 3 (bench). Not a test.

The scene is built from the same parameters as probe-render-sphere (render.h / render.cpp):
  sphere radius 1, centre (0, 1, 0), Lambert albedo 0.8; ground plane y = 0, Lambert 0.18;
  pinhole camera at centre + distance * d(azimuth, elevation) looking at the centre, +Y up,
  vertical fov; box pixel filter (uniform jitter over the pixel); no Russian roulette;
  our --max-depth D (surface vertices after the camera) = Mitsuba max_depth D + 1 (Mitsuba also
  counts the emitter vertex); world frame +Y up, lat-long centre column looking along -Z, +X to
  its right (docs/conventions.md, Frames), which is Mitsuba's envmap frame turned half a turn about +Y
  (measured by `check-envmap`; Mitsuba's rows are centred at theta = pi j/(H-1), ours at
  pi (j+1/2)/H: a shift of at most half a row at the poles, 0 at the horizon); directional lights from a probe-lights/1 file: `direction` points
  towards the light (Mitsuba's points along the light's travel: negated), `rgb_irradiance` is the
  RGB irradiance at normal incidence in the probe's pixel units x sr = Mitsuba's `irradiance`.

  mitsuba_scene.py render ENV.exr [--lights L.json] --spp N -o OUT.exr [--threads 2] [--seed S]
      [--passes K] [--repeat R] [--max-depth 5] [camera, albedo options as probe-render-sphere's]
      [--sun-weight W] [--env-weight W] [--emitters all|lights|env] [--separate F]
      prints one JSON line: load_s, render_s (each repeat; the first includes JIT compilation),
      write_s, versions.
  mitsuba_scene.py check-envmap [--width 64 --height 32]   checks the envmap frame.
"""
import argparse
import json
import math
import os
import sys
import time

t_start = time.perf_counter()
os.environ.setdefault("DRJIT_LIBLLVM_PATH", "/usr/lib/x86_64-linux-gnu/libLLVM-14.so")
import drjit as dr  # noqa: E402
import mitsuba as mi  # noqa: E402

mi.set_variant("llvm_ad_rgb")
t_import = time.perf_counter()


def direction_from_deg(az, el):
    """docs/conventions.md, Frames: d = (sin az cos el, sin el, -cos az cos el)."""
    a, e = math.radians(az), math.radians(el)
    return [math.sin(a) * math.cos(e), math.sin(e), -math.cos(a) * math.cos(e)]


def read_lights(path):
    if not path:
        return []
    with open(path) as f:
        doc = json.load(f)
    if doc.get("format") != "probe-lights/1":
        raise SystemExit(f"{path}: not a probe-lights/1 document")
    out = []
    for li in doc["lights"]:
        if li.get("type") != "directional":
            continue
        d = li["direction"]
        n = math.sqrt(sum(c * c for c in d))
        out.append(([c / n for c in d], li["rgb_irradiance"]))
    return out


def compose(a, b):
    return a @ b if hasattr(a, "__matmul__") else a * b


def env_dict(path, weight=None):
    """Mitsuba's envmap puts our map's centre column along +Z (measured by check-envmap: our
    column i came out of Mitsuba's column i + W/2): a half turn about +Y brings it to -Z.
    weight: the emitter's sampling_weight (Mitsuba >= 3.5: the probability with which its
    path integrator picks an emitter for NEE is proportional to it; default 1)."""
    d = {"type": "envmap", "filename": path, "scale": 1.0,
         "to_world": mi.ScalarTransform4f.rotate([0, 1, 0], 180)}
    if weight is not None:
        d["sampling_weight"] = weight
    return d


def scene_dict(a):
    target = [0.0, 1.0, 0.0]
    d = direction_from_deg(a.camera_azimuth_deg, a.camera_elevation_deg)
    cam = [target[i] + a.distance * d[i] for i in range(3)]
    scene = {
        "type": "scene",
        "integrator": {
            "type": "path",
            "max_depth": a.max_depth + 1,
            "rr_depth": 1 << 20,  # ours has no Russian roulette
            "hide_emitters": False,
        },
        "sensor": {
            "type": "perspective",
            "fov": a.fov_deg,
            "fov_axis": "y",
            "to_world": mi.ScalarTransform4f.look_at(origin=cam, target=target, up=[0, 1, 0]),
            "sampler": {"type": "independent", "sample_count": a.spp, "seed": a.seed},
            "film": {
                "type": "hdrfilm",
                "width": a.width,
                "height": a.height,
                "rfilter": {"type": "box"},
                "pixel_format": "rgb",
                "component_format": "float32",
            },
        },
        "sphere": {
            "type": "sphere",
            "center": [0, 1, 0],
            "radius": 1.0,
            "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [a.albedo] * 3}},
        },
    }
    if getattr(a, "emitters", "all") != "lights":
        scene["env"] = env_dict(a.env, getattr(a, "env_weight", None))
    if not a.no_ground:
        # The infinite plane y = 0 as a rectangle of half-size 1e5 (rays missing it fall within
        # 2.6e-5 rad of the horizon as seen from the camera): rotate its +z normal to +y.
        scene["ground"] = {
            "type": "rectangle",
            "to_world": compose(mi.ScalarTransform4f.rotate([1, 0, 0], -90), mi.ScalarTransform4f.scale([1e5, 1e5, 1])),
            "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [a.ground_albedo] * 3}},
        }
    for k, (d, e) in enumerate(read_lights(a.lights) if getattr(a, "emitters", "all") != "env" else []):
        scene[f"light{k}"] = {
            "type": "directional",
            "direction": [-c for c in d],
            "irradiance": {"type": "rgb", "value": list(e)},
        }
        if getattr(a, "sun_weight", None) is not None:
            scene[f"light{k}"]["sampling_weight"] = a.sun_weight
    return scene


def cmd_render(a):
    dr.set_thread_count(a.threads)
    t0 = time.perf_counter()
    if a.separate:
        # The lights and the map as two scenes, each rendered with its own spp, summed (light
        # transport is linear in the emitters): every NEE sample of each goes to its one emitter.
        spp_l = max(1, min(a.spp - 1, round(a.separate * a.spp)))
        spp_e = a.spp - spp_l
        parts = []
        for em, n in (("lights", spp_l), ("env", spp_e)):
            a.emitters = em
            parts.append((mi.load_dict(scene_dict(a)), n))
        a.emitters = "all"
    else:
        parts = [(mi.load_dict(scene_dict(a)), a.spp)]
    scene = parts[0][0]
    t1 = time.perf_counter()
    times = []
    img = None
    for r in range(a.repeat):
        t2 = time.perf_counter()
        acc = None
        for q, (sc, n) in enumerate(parts):
            part = None
            passes = a.passes if n % a.passes == 0 else 1
            for p in range(passes):
                im = mi.render(sc, spp=n // passes, seed=a.seed + 7919 * p + 104729 * r + 15485863 * q)
                dr.eval(im)
                part = im if part is None else part + im
            if passes > 1:
                part = part / passes
            acc = part if acc is None else acc + part
        dr.eval(acc)
        dr.sync_thread()
        times.append(time.perf_counter() - t2)
        img = acc
    t3 = time.perf_counter()
    mi.Bitmap(img).write(a.output)
    t4 = time.perf_counter()
    print(json.dumps({
        "mitsuba": mi.__version__, "drjit": dr.__version__, "variant": mi.variant(), "threads": a.threads,
        "spp": a.spp, "passes": a.passes, "import_s": round(t_import - t_start, 4), "load_s": round(t1 - t0, 4),
        "render_s": [round(t, 4) for t in times], "write_s": round(t4 - t3, 4)}, separators=(",", ":")))
    del img, acc, im, scene, parts, part  # free the JIT variables before shutdown (no leak report)


def cmd_check_envmap(a):
    """Writes a W x H lat-long map whose R and G are each pixel's column and row (+1), evaluates
    Mitsuba's envmap (with env_dict's to_world) in the directions of our pixel centres
    (docs/conventions.md, Frames) and reports where, in our pixel coordinates, Mitsuba looked: the
    frames agree when the column and row errors are 0 (Mitsuba interpolates bilinearly, so a
    fractional error is a sub-pixel shift)."""
    import numpy as np
    w, h = a.width, a.height
    jj, ii = np.meshgrid(np.arange(h), np.arange(w), indexing="ij")
    m = np.stack([ii + 1.0, jj + 1.0, np.ones_like(ii, dtype=float)], -1).astype(np.float32)
    path = a.output
    mi.Bitmap(m).write(path)
    em = mi.load_dict(env_dict(path))
    phi = 2 * np.pi * ((ii + 0.5) / w - 0.5)
    el = np.pi / 2 - np.pi * (jj + 0.5) / h
    d = np.stack([np.sin(phi) * np.cos(el), np.sin(el), -np.cos(phi) * np.cos(el)], -1).reshape(-1, 3)
    si = dr.zeros(mi.SurfaceInteraction3f, d.shape[0])
    si.wi = mi.Vector3f(-d[:, 0], -d[:, 1], -d[:, 2])  # Mitsuba: wi points back along the ray
    v = np.array(em.eval(si))
    v = v if v.shape[-1] == 3 else v.T
    col = v[:, 0].reshape(h, w) - 1 - ii
    row = v[:, 1].reshape(h, w) - 1 - jj
    inner = (ii > 0) & (ii < w - 1)  # the wrap column interpolates W-1 with 0
    print(json.dumps({"map": f"{w}x{h}", "col_err_max": float(np.abs(col[inner]).max()),
                      "row_err_max": float(np.abs(row).max()),
                      "row_err_at": {str(j): round(float(row[j, w // 4]), 4) for j in (0, h // 4, h // 2 - 1, h // 2, h - 1)}}))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("render")
    r.add_argument("env")
    r.add_argument("--lights", default="")
    r.add_argument("-o", "--output", required=True)
    r.add_argument("--spp", type=int, default=64)
    r.add_argument("--passes", type=int, default=1, help="split spp into this many renders (memory)")
    r.add_argument("--repeat", type=int, default=1, help="render this many times in the process")
    r.add_argument("--seed", type=int, default=1)
    r.add_argument("--threads", type=int, default=2)
    r.add_argument("--width", type=int, default=512)
    r.add_argument("--height", type=int, default=512)
    r.add_argument("--max-depth", type=int, default=5)
    r.add_argument("--fov-deg", type=float, default=30)
    r.add_argument("--distance", type=float, default=6)
    r.add_argument("--camera-elevation-deg", type=float, default=15)
    r.add_argument("--camera-azimuth-deg", type=float, default=0)
    r.add_argument("--albedo", type=float, default=0.8)
    r.add_argument("--ground-albedo", type=float, default=0.18)
    r.add_argument("--no-ground", action="store_true")
    r.add_argument("--sun-weight", type=float, default=None, help="sampling_weight of each directional light")
    r.add_argument("--env-weight", type=float, default=None, help="sampling_weight of the envmap")
    r.add_argument("--emitters", choices=["all", "lights", "env"], default="all",
                   help="render with only the lights, or only the map")
    r.add_argument("--separate", type=float, default=0, metavar="F",
                   help="render the lights (F x spp) and the map ((1 - F) x spp) apart and sum")
    c = sub.add_parser("check-envmap")
    c.add_argument("--width", type=int, default=64)
    c.add_argument("--height", type=int, default=32)
    c.add_argument("-o", "--output", default="/tmp/probe-envmap-check.exr")
    a = p.parse_args()
    if a.cmd == "render":
        if a.spp % a.passes:
            raise SystemExit("--spp must be a multiple of --passes")
        cmd_render(a)
    else:
        cmd_check_envmap(a)
    sys.stdout.flush()
    os._exit(0)  # skip drjit's shutdown, which reports the scene's still-referenced variables


if __name__ == "__main__":
    main()
