#!/usr/bin/env python3
# bench/bench_adaptive_ao.py: adaptive AO (--noise E, docs/shadows-and-ao.md
# "Adaptive AO") against fixed sampling: the AO factor's RMS error in 8-bit
# steps against a converged reference (REF rays per vertex), and the rays
# each spent, in one run. Meshes: meshes/sphere-over-plane.obj, and the
# Stanford Armadillo from ../shared/meshes where it is present.
#
#   python3 bench/bench_adaptive_ao.py [--reference 4096] [--meshes sphere-over-plane,armadillo]
import argparse
import os
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "build" / "python"))
import litbake  # noqa: E402

MESHES = {"sphere-over-plane": ROOT / "meshes" / "sphere-over-plane.obj",
          "armadillo": ROOT.parent / "shared" / "meshes" / "stanford" / "Armadillo.ply"}


def ao(m, **kw):
    t0 = time.perf_counter()
    o = litbake.bake(m["positions"], m["triangles"], None, write_ao=True, threads=2, **kw)
    return o["ao"].astype(np.float64), o["report"], time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reference", type=int, default=4096)
    ap.add_argument("--meshes", default="sphere-over-plane,armadillo")
    args = ap.parse_args()
    print("load average %.1f" % os.getloadavg()[0])
    for name in args.meshes.split(","):
        path = MESHES[name]
        if not path.exists():
            print("%s: %s is absent, skipped" % (name, path))
            continue
        m = litbake.load(path)
        ref, _, t = ao(m, ao=args.reference, seed=99)
        n = len(ref)
        print("%s: %d vertices, reference %d rays per vertex (%.1f s)" % (name, n, args.reference, t))
        rows = [("fixed", {"ao": k}) for k in (16, 32, 64, 128, 256)]
        rows += [("adaptive", {"ao": 16, "noise": e, "max_samples": 4096}) for e in (8, 4, 2, 1)]
        for kind, kw in rows:
            a, rep, t = ao(m, **kw)
            rms = 255.0 * np.sqrt(np.mean((a - ref) ** 2))
            rays = rep["counts"]["ao_rays"] / n
            extra = (", reached p90 %.2f max %.2f" % (rep["ao_noise"]["p90"], rep["ao_noise"]["max"])) \
                if "ao_noise" in rep else ""
            label = ("--ao %d" % kw["ao"]) if kind == "fixed" else ("--ao 16 --noise %g" % kw["noise"])
            print("  %-22s rays/vertex %7.1f  RMS error %.3f steps  %.2f s%s" % (label, rays, rms, t, extra))


if __name__ == "__main__":
    main()
