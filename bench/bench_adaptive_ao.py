#!/usr/bin/env python3
# bench/bench_adaptive_ao.py: adaptive AO (--noise E, docs/shadows-and-ao.md
# "Adaptive AO") against fixed sampling: the AO factor's RMS error in 8-bit
# steps against a converged reference (REF rays per vertex), and the rays
# each spent, in one run, in a scene whose colour is the AO factor (so that
# --noise, a bound on the colour, bounds the factor). Meshes: meshes/sphere-over-plane.obj, and the
# Stanford Armadillo from ../shared/meshes where it is present.
#
# Two more lines per mesh put the adaptive figures in context:
# - fixed random sampling in closed form: n independent cosine-weighted rays
#   at a vertex whose AO factor is p have variance p (1 - p) / n, so their
#   expected RMS is 255 sqrt(mean(p (1 - p)) / n), p from the reference;
# - with --ceiling, the most any per-vertex choice of ray counts could save:
#   the adaptive sequence's prefixes of 64..1024 rays (--noise tiny,
#   --max-samples n) give each vertex's error constant s_i in
#   error_i(n) = s_i n^-a (a fitted to their RMS), and the counts that
#   minimise the total for a given RMS, n_i proportional to s_i^(2 / (1 + 2a))
#   (Lagrange), against one fixed count for every vertex give the ceiling of
#   the saving. Noise in the s_i exaggerates their spread, so the ceiling is
#   if anything too high.
#
# With --soft-shadows, the same for the soft shadows of the Cornell box's
# rectangle light (the colours' error, the light's shadow rays); with
# --bounces, for one bounce of diffuse light in the Cornell box lit by a
# point light at the rectangle light's centre (the colours' error, the
# gather rays).
#
#   python3 bench/bench_adaptive_ao.py [--reference 4096] [--meshes sphere-over-plane,armadillo] [--ceiling]
#   python3 bench/bench_adaptive_ao.py --lit    (AO's error in the light rig's colours)
#   python3 bench/bench_adaptive_ao.py --soft-shadows
#   python3 bench/bench_adaptive_ao.py --bounces
# --csv FILE appends each bake as "case,kind,rays_per_vertex,rms_steps" (kind: fixed,
# adaptive, iid for fixed random sampling's closed form), which
# docs/adaptive-rays.gp plots.
import argparse
import csv
import os
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "build" / "python"))
import litbake  # noqa: E402
sys.path.insert(0, str(ROOT / "bench"))

MESHES = {"sphere-over-plane": ROOT / "meshes" / "sphere-over-plane.obj",
          "armadillo": ROOT.parent / "shared" / "meshes" / "stanford" / "Armadillo.ply"}


ROW = None


def row_writer(path):
    """A function that appends (case, kind, rays, rms) to the CSV file `path`, or does nothing."""
    if not path:
        return lambda *row: None

    def write(*row):
        with open(path, "a", newline="") as f:
            csv.writer(f).writerow(row)
    return write


# A scene whose colour is the AO factor (no lights, every ambient 1): --noise
# bounds the colour's standard error, here the factor's own.
AO_SCENE = {"light_model": {"ambient": [1, 1, 1, 1]}, "lights": [],
            "material": {"ambient": [1, 1, 1, 1], "diffuse": [0, 0, 0, 1], "specular": [0, 0, 0, 1]}}


# With --lit, the light rig's colours instead (lights="auto", under which AO
# scales the whole colour), unclamped: their error in R, G and B.
LIT = False


def bake_ao(m, **kw):
    """The bake's result dict: AO_SCENE's, or with --lit the light rig's colours."""
    kw.setdefault("write_ao", not LIT)  # with --lit the factor is not an output: the colour's bound alone
    if LIT:
        return litbake.bake(m["positions"], m["triangles"], None, lights="auto", hdr=True, color_type="float",
                            threads=2, **kw)
    return litbake.bake(m["positions"], m["triangles"], None, scene=litbake.Scene(AO_SCENE), threads=2, **kw)


def values(o):
    """What the error is measured on: the AO factor per vertex, or with --lit the colours' R, G and B."""
    return (o["colors"][:, :3] if LIT else o["ao"]).astype(np.float64)


def ao(m, **kw):
    """values() of a bake, its report, the seconds."""
    t0 = time.perf_counter()
    o = bake_ao(m, **kw)
    return values(o), o["report"], time.perf_counter() - t0


def iid_rays(ref, rms, weight=1.0):
    """Rays per vertex independent sampling needs for an expected RMS of `rms` steps, `ref` the AO factors and
    `weight` what a unit of the factor moves each value by."""
    w2 = np.mean(np.asarray(weight, dtype=np.float64) ** 2, axis=-1) if np.ndim(weight) == 2 else weight ** 2
    return 255.0 ** 2 * np.mean(w2 * ref * (1.0 - ref)) / rms ** 2


def loglog(x, y):
    """The power law through (x, y) (least squares in logs): f(x) and its exponent."""
    b, a = np.polyfit(np.log(x), np.log(y), 1)
    return (lambda t: np.exp(a + b * np.log(t))), b


def ceiling(m, ref, fixed_rms):
    ns = (64, 128, 256, 512, 1024)
    prefix = {n: ao(m, ao=16, noise=1e-9, max_samples=n)[0] for n in ns}
    rms = [255.0 * np.sqrt(np.mean((prefix[n] - ref) ** 2)) for n in ns]
    _, slope = loglog(ns, rms)
    a = -slope
    s2 = np.mean([(255.0 * (prefix[n] - ref)) ** 2 * n ** (2 * a) for n in ns], axis=0)
    q = 2.0 / (1.0 + 2.0 * a)
    ni = s2 ** (q / 2)
    live = s2 > 0  # a vertex with no error needs no rays
    rms2 = np.sum(s2[live] * ni[live] ** (-2 * a)) / len(s2)
    gain = (np.mean(s2) / rms2) ** (1 / (2 * a)) / np.mean(ni)
    fixed_n = loglog(fixed_rms[1], fixed_rms[0])[0]  # rays of fixed sampling for an RMS
    penalty = np.mean([n / fixed_n(r) for n, r in zip(ns, rms)])
    print("  the adaptive sequence's prefixes: RMS %s at %s rays (error ~ n^-%.2f); fixed sampling reaches the same "
          "RMS with %.2fx fewer rays" % (" ".join("%.3f" % r for r in rms), "/".join(map(str, ns)), a, penalty))
    print("  ceiling: the best per-vertex ray counts of this sequence save at most %.2fx against its own fixed count, "
          "%.2fx against fixed sampling" % (gain, gain / penalty))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reference", type=int, default=4096)
    ap.add_argument("--meshes", default="sphere-over-plane,armadillo")
    ap.add_argument("--ceiling", action="store_true")
    ap.add_argument("--soft-shadows", action="store_true", help="the Cornell box's soft shadows instead of AO")
    ap.add_argument("--bounces", action="store_true", help="the Cornell box's bounce gathering instead of AO")
    ap.add_argument("--lit", action="store_true", help="AO's error in the colours of the light rig (lights='auto')")
    ap.add_argument("--csv", help="append each bake's rays per vertex and RMS to this file")
    args = ap.parse_args()
    global ROW, LIT
    ROW = row_writer(args.csv)
    LIT = args.lit
    print("load average %.1f" % os.getloadavg()[0])
    if args.soft_shadows or args.bounces:
        cornell(args)
        return
    for name in args.meshes.split(","):
        path = MESHES[name]
        if not path.exists():
            print("%s: %s is absent, skipped" % (name, path))
            continue
        m = litbake.load(path)
        t0 = time.perf_counter()
        reference = bake_ao(m, ao=args.reference, seed=99, write_ao=True)
        t = time.perf_counter() - t0
        ref, factor = values(reference), reference["ao"].astype(np.float64)
        n = len(ref)
        weight = 1.0
        if LIT:  # the colour is the AO factor times the colour without AO
            weight, _, _ = ao(m)
            name += " lit"
        print("%s: %d vertices, reference %d rays per vertex (%.1f s)" % (name, n, args.reference, t))
        rows = [("fixed", {"ao": k}) for k in (16, 32, 64, 128, 256)]
        fixed_rms = ([], [])
        rows += [("adaptive", {"ao": 16, "noise": e, "max_samples": 4096}) for e in (8, 4, 2, 1)]
        for kind, kw in rows:
            a, rep, t = ao(m, **kw)
            rms = 255.0 * np.sqrt(np.mean((a - ref) ** 2))
            rays = rep["counts"]["ao_rays"] / n
            extra = (", reached p90 %.2f max %.2f" % (rep["ao_noise"]["p90"], rep["ao_noise"]["max"])) \
                if "ao_noise" in rep else ""
            label = ("--ao %d" % kw["ao"]) if kind == "fixed" else ("--ao 16 --noise %g" % kw["noise"])
            print("  %-22s rays/vertex %7.1f  RMS error %.3f steps  %.2f s%s" % (label, rays, rms, t, extra))
            ROW("ao " + name, kind, "%.2f" % rays, "%.4f" % rms)
            if kind == "fixed":
                fixed_rms[0].append(kw["ao"])
                fixed_rms[1].append(rms)
            else:
                iid = iid_rays(factor, rms, weight)
                ROW("ao " + name, "iid", "%.2f" % iid, "%.4f" % rms)
                print("  %-22s fixed sampling needs %.0f rays for this RMS (%.2fx), fixed random sampling %.0f (%.2fx)" %
                      ("", loglog(fixed_rms[1], fixed_rms[0])[0](rms), loglog(fixed_rms[1], fixed_rms[0])[0](rms) / rays,
                       iid, iid / rays))
        if args.ceiling and not LIT:
            ceiling(m, ref, fixed_rms)


def cornell(args):
    """The Cornell box (subdivided 4 times) under scenes/cornellbox-area.json's rectangle light (--soft-shadows),
    or one bounce under a point light at its centre (--bounces): the colours' RMS error in steps against a
    reference of --reference rays per vertex, fixed ray counts against --noise E."""
    from bench_bounces import subdivide, vertex_diffuse
    import tempfile
    box = ROOT.parent / "shared" / "meshes" / "mcguire" / "cornellbox" / "CornellBox-Original.obj"
    what = "soft shadows" if args.soft_shadows else "bounces"
    if not box.exists():
        print("cornell %s: %s is absent, skipped" % (what, box))
        return
    work = pathlib.Path(tempfile.mkdtemp(prefix="litbake-adaptive-"))
    mesh = work / "box.obj"
    subdivide(box, mesh, 4)
    m = litbake.load(mesh)
    kd = vertex_diffuse(mesh, box.with_suffix(".mtl").read_text(), len(m["positions"]))
    d = {**litbake.Scene(ROOT / "scenes" / "cornellbox-area.json").to_dict(), "color_material": "ambient_and_diffuse"}
    if args.bounces:
        for light in d["lights"]:
            light.pop("area", None)
    scene = litbake.Scene(d)
    count, rays_key, noise_key = ("shadow_samples", "shadow_rays", "shadow_noise") if args.soft_shadows else \
        ("bounce_samples", "bounce_rays", "gather_noise")
    extra = {} if args.soft_shadows else {"bounces": 1}

    def bake(**kw):
        o = litbake.bake(m["positions"], m["triangles"], None, kd, scene=scene, shadows=True, hdr=True,
                         color_type="float", threads=2, **extra, **kw)
        return o["colors"][:, :3].astype(np.float64), o["report"]

    ref, _ = bake(**{count: args.reference}, seed=99)
    n = len(ref)
    print("cornell %s: %d vertices, reference %d rays per vertex" % (what, n, args.reference))
    fixed = ([], [])
    for k in (16, 32, 64, 128, 256):
        c, rep = bake(**{count: k})
        rms = 255.0 * np.sqrt(np.mean((c - ref) ** 2))
        fixed[0].append(rep["counts"][rays_key] / n)
        fixed[1].append(rms)
        print("  --%s %-4d     rays/vertex %7.1f  RMS error %.3f steps" % (count.replace("_", "-"), k, fixed[0][-1], rms))
        ROW("cornell " + what, "fixed", "%.2f" % fixed[0][-1], "%.4f" % rms)
    need = loglog(fixed[1], fixed[0])[0]
    for e in (8, 4, 2, 1):
        c, rep = bake(**{count: 16}, noise=e, max_samples=4096)
        rms = 255.0 * np.sqrt(np.mean((c - ref) ** 2))
        rays = rep["counts"][rays_key] / n
        ROW("cornell " + what, "adaptive", "%.2f" % rays, "%.4f" % rms)
        print("  --%s 16 --noise %-3g rays/vertex %7.1f  RMS error %.3f steps, reached p90 %.2f max %.2f; "
              "fixed sampling needs %.0f rays for this RMS (%.2fx)" %
              (count.replace("_", "-"), e, rays, rms, rep[noise_key]["p90"], rep[noise_key]["max"], need(rms),
               need(rms) / rays))


if __name__ == "__main__":
    main()
