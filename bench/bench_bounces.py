#!/usr/bin/env python3
# bench/bench_bounces.py: bounces (docs/lighting-model.md, "Bounces")
# against Blender's Cycles bake, side by side in one run: the Cornell box
# (McGuire's CornellBox-Original.obj from ../shared/meshes) subdivided 5
# times (17,424 vertices), scenes/cornellbox-bounces.json with --shadows and
# 2 bounces, Cycles with 2 diffuse bounces (bench_bounces_cycles.py), the
# same MTL diffuse in both (litbake's as vertex colours under colour
# material) and the light quad's emission off. Each is
# baked twice with different seeds: the noise of one bake is the RMS
# difference of the two over sqrt(2), relative to the mean colour (the two
# renderers' light units differ, so only relative noise compares). Times
# are the bakes alone (no loading), on 2 threads; and the cost of N bounces
# against 1 (the rays stage and the shade stage from the report).
#
#   python3 bench/bench_bounces.py [--cycles-samples 64] [--litbake-samples 16,64,256] [--no-cycles]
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

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "build" / "python"))
import litbake  # noqa: E402


def subdivide(src, dst, levels):
    """Every triangle into 4 at its edge midpoints, `levels` times; materials kept."""
    v, faces, material, library = [], [], None, None
    for line in open(src):
        p = line.split()
        if not p:
            continue
        if p[0] == "v":
            v.append(tuple(map(float, p[1:4])))
        elif p[0] == "f":
            idx = [(lambda i: i - 1 if i > 0 else len(v) + i)(int(x.split("/")[0])) for x in p[1:]]
            faces += [(idx[0], idx[k], idx[k + 1], material) for k in range(1, len(idx) - 1)]
        elif p[0] == "usemtl":
            material = p[1]
        elif p[0] == "mtllib":
            library = p[1]
    for _ in range(levels):
        mid = {}

        def m(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                v.append(tuple((v[a][i] + v[b][i]) / 2 for i in range(3)))
                mid[key] = len(v) - 1
            return mid[key]

        faces = [f for a, b, c, mt in faces for f in
                 ((a, m(a, b), m(c, a), mt), (m(a, b), b, m(b, c), mt), (m(c, a), m(b, c), c, mt),
                  (m(a, b), m(b, c), m(c, a), mt))]
    with open(dst, "w") as f:
        if library:
            f.write("mtllib %s\n" % library)
        f.writelines("v %.7g %.7g %.7g\n" % p for p in v)
        current = None
        for a, b, c, mt in faces:
            if mt != current:
                f.write("usemtl %s\n" % mt)
                current = mt
            f.write("f %d %d %d\n" % (a + 1, b + 1, c + 1))
    return len(v)


def vertex_diffuse(obj, mtl, count):
    """Each vertex's MTL Kd (the material of the last face using it), as RGBA."""
    kd, name = {}, None
    for line in mtl.splitlines():
        q = line.split()
        if q[:1] == ["newmtl"]:
            name = q[1]
        elif q[:1] == ["Kd"]:
            kd[name] = [float(x) for x in q[1:4]] + [1.0]
    out, current = np.zeros((count, 4), np.float32), None
    for line in open(obj):
        q = line.split()
        if q[:1] == ["usemtl"]:
            current = kd[q[1]]
        elif q[:1] == ["f"]:
            for x in q[1:]:
                out[int(x) - 1] = current
    return out


def relative_noise(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2) / 2) / np.mean((a + b) / 2))


def cycles(mesh, samples, seed, work):
    out = work / ("cycles-%d-%d.txt" % (samples, seed))
    log = subprocess.run(["blender", "-b", "-P", str(ROOT / "bench" / "bench_bounces_cycles.py"), "--", str(mesh),
                          str(samples), "2", str(seed), str(out)], capture_output=True, text=True, check=True).stdout
    seconds = float(re.search(r"CYCLES_BAKE .* seconds ([0-9.]+)", log).group(1))
    return np.loadtxt(out), seconds


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cycles-samples", type=int, default=64)
    ap.add_argument("--litbake-samples", default="16,64,256")
    ap.add_argument("--no-cycles", action="store_true")
    args = ap.parse_args()
    box = ROOT.parent / "shared" / "meshes" / "mcguire" / "cornellbox" / "CornellBox-Original.obj"
    if not box.exists():
        sys.exit("bench_bounces: %s is absent (../shared/meshes)" % box)
    work = pathlib.Path(tempfile.mkdtemp(prefix="litbake-bounces-"))
    # The light quad's MTL emission is set to 0 for both renderers: the
    # Python arrays carry no materials, so litbake could not see it.
    (work / box.with_suffix(".mtl").name).write_text(re.sub(r"Ke\s+17 12 4", "Ke 0 0 0", box.with_suffix(".mtl").read_text()))
    mesh = work / "box5.obj"
    vertices = subdivide(box, mesh, 5)
    print("Cornell box subdivided 5 times: %d vertices; load average %.1f" % (vertices, os.getloadavg()[0]))
    m = litbake.load(mesh)
    # The materials' diffuse as vertex colours tracked by GL_COLOR_MATERIAL
    # (Python's arrays carry no materials), as Cycles reads them from the MTL.
    kd = vertex_diffuse(mesh, box.with_suffix(".mtl").read_text(), len(m["positions"]))
    scene = litbake.Scene({**litbake.Scene(ROOT / "scenes" / "cornellbox-bounces.json").to_dict(),
                           "color_material": "ambient_and_diffuse"})
    for n in (int(x) for x in args.litbake_samples.split(",")):
        runs = []
        for seed in (0, 1):
            t0 = time.perf_counter()
            o = litbake.bake(m["positions"], m["triangles"], None, kd, scene=scene, shadows=True, bounces=2,
                             bounce_samples=n, seed=seed, threads=2)
            runs.append((o["colors"][:, :3].astype(np.float64), time.perf_counter() - t0))
        print("litbake  %4d gather rays: relative noise %.4f, bake %.3f s" %
              (n, relative_noise(runs[0][0], runs[1][0]), min(r[1] for r in runs)))
    if not args.no_cycles and shutil.which("blender"):
        (a, ta), (b, tb) = (cycles(mesh, args.cycles_samples, seed, work) for seed in (0, 1))
        print("Cycles   %4d samples:     relative noise %.4f, bake %.3f s" %
              (args.cycles_samples, relative_noise(a, b), min(ta, tb)))
    for bounces in (1, 4):
        o = litbake.bake(m["positions"], m["triangles"], None, kd, scene=scene, shadows=True, bounces=bounces,
                         bounce_samples=64, threads=2)
        s = o["report"]["stages"]
        print("litbake  %d bounces, 64 rays: rays %.3f s, shade %.3f s" % (bounces, s["rays"], s["shade"]))
    shutil.rmtree(work)


if __name__ == "__main__":
    main()
