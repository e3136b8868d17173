#!/usr/bin/env python3
# bench/bench_bounces_compare.py: how much light litbake's bounces add
# (docs/lighting-model.md, "Bounces") against Blender's Cycles, on the same
# light and materials. The Cornell box (McGuire's CornellBox-Original.obj
# from ../shared/meshes, subdivided 5 times; its light quad's MTL emission
# set to 0) under one point light with hard shadows, where both renderers'
# direct light is the same function up to a constant: litbake's
# diffuse d_cm (n . L) / d^2 (constant attenuation 0, quadratic 1) and
# Cycles' Lambertian BSDF under a point light of no radius. Each renderer
# bakes the direct light alone and direct + 2 diffuse bounces; the constant
# (the light units) is fitted on the direct light of the floor, and then the
# indirect light (total - direct) and the indirect-to-direct ratio are
# compared on the floor beside the red wall, beside the green wall, and in
# the middle. Times are the bakes alone.
#
#   python3 bench/bench_bounces_compare.py [--cycles-samples 512] [--gather-rays 1024]
import argparse
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

from bench_bounces import ROOT, subdivide, vertex_diffuse, litbake

LIGHT = [0.0, 1.9, -0.03]


def cycles(mesh, samples, direct, work):
    out = work / ("cycles-%s.txt" % ("direct" if direct else "total"))
    cmd = ["blender", "-b", "-P", str(ROOT / "bench" / "bench_bounces_cycles.py"), "--", str(mesh), str(samples), "2",
           "0", str(out), "point", *map(str, LIGHT), "100"] + (["direct"] if direct else [])
    log = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    return np.loadtxt(out), float(re.search(r"CYCLES_BAKE .* seconds ([0-9.]+)", log).group(1))


def by_position(positions, values):
    """Values keyed by position (rounded to 1e-5); positions held by more than one vertex are left out."""
    keys = [tuple(k) for k in np.round(positions / 1e-5).astype(np.int64)]
    seen = {}
    for i, key in enumerate(keys):
        seen[key] = None if key in seen else i
    return {key: values[i] for key, i in seen.items() if i is not None}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cycles-samples", type=int, default=512)
    ap.add_argument("--gather-rays", type=int, default=1024)
    ap.add_argument("--levels", type=int, default=5)
    ap.add_argument("--light-height", type=float, default=LIGHT[1])
    args = ap.parse_args()
    LIGHT[1] = args.light_height
    box = ROOT.parent / "shared" / "meshes" / "mcguire" / "cornellbox" / "CornellBox-Original.obj"
    if not box.exists():
        sys.exit("bench_bounces_compare: %s is absent (../shared/meshes)" % box)
    if not shutil.which("blender"):
        sys.exit("bench_bounces_compare: blender is not installed")
    work = pathlib.Path(tempfile.mkdtemp(prefix="litbake-compare-"))
    mtl = box.with_suffix(".mtl").read_text()
    (work / box.with_suffix(".mtl").name).write_text(re.sub(r"Ke\s+17 12 4", "Ke 0 0 0", mtl))
    mesh = work / "box.obj"
    n = subdivide(box, mesh, args.levels)
    print("Cornell box subdivided %d times: %d vertices; load average %.1f" % (args.levels, n, os.getloadavg()[0]))
    m = litbake.load(mesh)
    kd = vertex_diffuse(mesh, mtl, len(m["positions"]))
    # The vertex colours are the materials' diffuse (GL_COLOR_MATERIAL): Python's arrays carry no materials.
    scene = litbake.Scene({"light_model": {"ambient": [0, 0, 0, 1]}, "color_material": "ambient_and_diffuse",
                           "lights": [{"position": [*LIGHT, 1], "ambient": [0, 0, 0, 1], "diffuse": [1, 1, 1, 1],
                                       "specular": [0, 0, 0, 1], "constant_attenuation": 0,
                                       "quadratic_attenuation": 1}]})
    lit = {}
    for bounces in (0, 2):
        t0 = time.perf_counter()
        o = litbake.bake(m["positions"], m["triangles"], None, kd, scene=scene, shadows=True, bounces=bounces,
                         bounce_samples=args.gather_rays, hdr=True, threads=2)
        lit[bounces] = (o["colors"][:, :3].astype(np.float64), time.perf_counter() - t0)
        positions = o["positions"].astype(np.float64)
    cyc = {d: cycles(mesh, 1 if d else args.cycles_samples, d, work) for d in (True, False)}
    # The vertices both bakes hold at one position each, in one order.
    maps = [by_position(positions, np.hstack([lit[0][0], lit[2][0]]))] + \
           [by_position(cyc[d][0][:, :3], cyc[d][0][:, 3:]) for d in (True, False)]
    keys = sorted(set(maps[0]) & set(maps[1]) & set(maps[2]))
    p = np.array(keys, dtype=np.float64) * 1e-5
    lit = {0: (np.array([maps[0][q][:3] for q in keys]), lit[0][1]), 2: (np.array([maps[0][q][3:] for q in keys]), lit[2][1])}
    cyc = {d: (np.array([maps[1 if d else 2][q] for q in keys]), cyc[d][1]) for d in (True, False)}
    floor = p[:, 1] < 1e-3
    print("%d vertices at one position in both bakes, %d of them on the floor" % (len(keys), int(floor.sum())))
    # The units: the least-squares constant of Cycles' direct light against litbake's on the floor.
    a, b = lit[0][0][floor], cyc[True][0][floor]
    k = float(np.sum(a * b) / np.sum(a * a))
    print("units: Cycles = %.5f x litbake on the floor's direct light (RMS residual %.2e of the mean)" %
          (k, np.sqrt(np.mean((b - k * a) ** 2)) / np.mean(b)))
    print("litbake: direct %.3f s, 2 bounces with %d gather rays %.3f s; Cycles: direct %.3f s, total at %d samples %.3f s"
          % (lit[0][1], args.gather_rays, lit[2][1], cyc[True][1], args.cycles_samples, cyc[False][1]))
    # Beside each wall where no box shadows the floor (the tall box stands at the back left, the short
    # one at the front right), and the whole floor.
    regions = {"floor beside the red wall (x < -0.75, z > 0)": floor & (p[:, 0] < -0.75) & (p[:, 2] > 0),
               "floor beside the green wall (x > 0.75, z < 0)": floor & (p[:, 0] > 0.75) & (p[:, 2] < 0),
               "whole floor": floor}
    for name, r in regions.items():
        r = r & (lit[0][0].min(axis=1) > 0) & (cyc[True][0].min(axis=1) > 0)  # directly lit in both
        ld, li = lit[0][0][r].mean(axis=0), (lit[2][0][r] - lit[0][0][r]).mean(axis=0)
        cd, ci = cyc[True][0][r].mean(axis=0) / k, (cyc[False][0][r] - cyc[True][0][r]).mean(axis=0) / k
        print("%s, %d vertices:" % (name, int(r.sum())))
        print("  indirect/direct RGB  litbake %s  Cycles %s" % (np.round(li / ld, 3), np.round(ci / cd, 3)))
        print("  indirect (litbake units) litbake %s  Cycles %s  difference %s%%" %
              (np.round(li, 4), np.round(ci, 4), np.round(100 * (li - ci) / ci, 1)))
    tot_l, tot_c = lit[2][0], cyc[False][0] / k
    print("every vertex: mean total RGB litbake %s Cycles %s; mean |difference| per vertex %.2f%% of the mean" %
          (np.round(tot_l.mean(axis=0), 4), np.round(tot_c.mean(axis=0), 4),
           100 * np.mean(np.abs(tot_l - tot_c)) / np.mean(tot_c)))
    shutil.rmtree(work)


if __name__ == "__main__":
    main()
