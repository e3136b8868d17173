# python/tests/test_litbake.py: tests of the litbake Python module. Bakes
# through Python are compared with the CLI's files for the same mesh and
# scene (bytes, and arrays read back); lit colours with values worked out by
# hand from OpenGL's lighting equation; bad arrays, options and scenes with
# the messages they must raise; the vertex counts of flat and crease shading
# on a cube; and that the GIL is released during a bake.
#
# ctest runs it (python/CMakeLists.txt) with PYTHONPATH at the module's build
# folder, LITBAKE_CLI the `litbake` program and LITBAKE_SOURCE_DIR the
# repository; without them it looks in <repo>/build.
import json
import os
import pathlib
import re
import subprocess
import threading
import time

import numpy as np
import pytest

import litbake

SOURCE = pathlib.Path(os.environ.get("LITBAKE_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
CLI = os.environ.get("LITBAKE_CLI", str(SOURCE / "build" / "litbake"))
MESHES = SOURCE / "meshes"
SCENES = SOURCE / "scenes"


def cli(*args):
    """Runs the litbake program; returns (exit status, stderr)."""
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    return r.returncode, r.stderr


def cube():
    """The unit cube [0, 1]^3: 8 vertices, 12 counter-clockwise outward triangles."""
    p = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], dtype=np.float32)
    # Vertex index = x + 2y + 4z. Each face as two triangles, counter-clockwise seen from outside.
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    t = np.array([tri for a, b, c, d in quads for tri in ((a, b, c), (a, c, d))], dtype=np.uint32)
    return p, t


def quantized(c):
    """What an 8-bit PLY stores and reads back: round(255 * clamp(c, 0, 1)) / 255."""
    return (np.floor(np.clip(c, 0, 1) * np.float32(255) + np.float32(0.5)) / np.float32(255)).astype(np.float32)


# --- Python bakes against the CLI ----------------------------------------------

def colored_torus(tmp_path):
    """meshes/torus.ply with a colour per vertex from its position, written as 8-bit PLY."""
    m = litbake.load(MESHES / "torus.ply")
    p = m["positions"]
    c = np.ones((len(p), 4), dtype=np.float32)
    c[:, :3] = 0.5 + 0.5 * np.sin(3.0 * p)
    path = tmp_path / "colored.ply"
    litbake.write(path, p, m["triangles"], c, m["normals"])
    return path


def without_kept_comments(ply, source):
    """A PLY the CLI baked from `source` without the comment and obj_info
    lines it keeps from that file's header (arrays carry none to Python)."""
    header = source.read_bytes().split(b"end_header", 1)[0]
    for line in header.split(b"\n"):
        line = line.rstrip(b"\r")
        if line.startswith((b"comment ", b"obj_info ")) and not line.startswith(b"comment made by litbake "):
            ply = ply.replace(line + b"\n", b"", 1)
    return ply


# (mesh, scene, CLI options, bake keywords, write keywords); a scene that is
# a dict is written to a file for the CLI and given to Python as it is.
CASES = {
    "smooth-default": ("torus.ply", "default.json", [], {}, {}),
    "flat-shiny": ("torus.ply", "shiny.json", ["--shading", "flat"], {"shading": "flat"}, {}),
    "crease-spotlights": ("icosphere.ply", "spotlights.json", ["--shading", "crease", "--crease-angle", "10"],
                          {"shading": "crease", "crease_angle": 10}, {}),
    "area-normals-float-ascii": ("uvsphere.ply", "shiny.json",
                                 ["--normals", "area", "--colors", "float", "--ascii", "--write-normals"],
                                 {"normals_from": "area"}, {"color_type": "float", "ascii": True, "normals": True}),
    "vertex-colors": (None, "vertex-colors.json", [], {}, {}),
    "hdr-double": ("torus.ply", "shiny.json", ["--hdr", "--colors", "float", "--kernel", "double"],
                   {"hdr": True, "color_type": "float", "kernel": "double"}, {"color_type": "float"}),
    "shadows-ao": ("sphere-over-plane.obj", "shadow-showcase.json",
                   ["--shadows", "--shadow-samples", "4", "--ao", "4", "--write-ao", "--seed", "0"],
                   {"shadows": True, "shadow_samples": 4, "ao": 4}, {"ao": True}),
    "ao-full": ("torus.ply", "default.json", ["--ao", "8", "--ao-mode", "full", "--write-ao", "--seed", "0"],
                {"ao": 8, "ao_mode": "full"}, {"ao": True}),
    "ao-alpha-distance": ("sphere-over-plane.obj", "default.json",
                          ["--ao", "8", "--ao-distance", "0.5", "--ao-to-alpha", "--seed", "0"],
                          {"ao": 8, "ao_distance": 0.5, "ao_to_alpha": True, "write_ao": False}, {}),
    # The scene's rig: lit by the library for every front end (three lights framing the mesh).
    "scene-rig": ("torus.ply", {"rig": "auto"}, [], {}, {}),
    "lights-auto-up-camera": ("torus.ply", "shiny.json",
                              ["--lights", "auto", "--up", "z", "--camera", "3,2,1,0,0,0,0,0,1"],
                              {"lights": "auto", "up": "z", "camera": [3, 2, 1, 0, 0, 0, 0, 0, 1]}, {}),
    # A camera places a viewer: two-sided faces show one side each.
    "camera-two-sided": ("plane.ply", "two-sided.json", ["--camera", "0,1,3,0,0,0,0,1,0"],
                         {"camera": {"eye": [0, 1, 3], "target": [0, 0, 0], "up": [0, 1, 0]}}, {}),
    "least-squares-refined": ("torus.ply", "shiny.json", ["--fit", "least-squares", "--max-error", "1"],
                              {"fit": "least-squares", "max_error": 1}, {}),
    "least-squares-smoothing-measured": ("icosphere.ply", "shiny.json",
                                         ["--fit", "least-squares", "--fit-smoothing", "0.5", "--measure-error",
                                          "--error-density", "2"],
                                         {"fit": "least-squares", "fit_smoothing": 0.5, "measure_error": True,
                                          "error_density": 2}, {}),
    "refined-budget": ("uvsphere.ply", "shiny.json", ["--max-error", "0.5", "--max-vertices", "1500"],
                       {"max_error": 0.5, "max_vertices": 1500}, {}),
}


def scene_for(scene, tmp_path):
    """(the CLI's --scene file, Python's scene argument)."""
    if isinstance(scene, dict):
        path = tmp_path / "scene.json"
        path.write_text(json.dumps(scene))
        return path, scene
    return SCENES / scene, SCENES / scene


def cli_bake_of(case, tmp_path):
    """The CLI's bake of CASES[case] to tmp_path/cli.ply with --stats:
    (mesh path, Python's scene argument, the output, the stats file)."""
    mesh, scene, cli_opts, _, _ = CASES[case]
    mesh_path = colored_torus(tmp_path) if mesh is None else MESHES / mesh
    if "--seed" in cli_opts:  # the CLI has no --seed: its seed is 0, the module's default
        i = cli_opts.index("--seed")
        cli_opts = cli_opts[:i] + cli_opts[i + 2:]
    scene_file, scene_arg = scene_for(scene, tmp_path)
    cli_out, stats = tmp_path / "cli.ply", tmp_path / "stats.json"
    status, err = cli("bake", mesh_path, "-o", cli_out, "--scene", scene_file, "-q", "--stats", stats, *cli_opts)
    assert status == 0, err
    return mesh_path, scene_arg, cli_out, stats


@pytest.mark.parametrize("case", CASES)
def test_bake_equals_cli(case, tmp_path):
    _, _, _, bake_kw, write_kw = CASES[case]
    mesh_path, scene_arg, cli_out, stats = cli_bake_of(case, tmp_path)

    m = litbake.load(mesh_path)
    out = litbake.bake(m["positions"], m["triangles"], m["normals"], m["colors"], scene=scene_arg, **bake_kw)
    py_out = tmp_path / "py.ply"
    litbake.write(py_out, out["positions"], out["triangles"], out["colors"],
                  normals=out["normals"] if write_kw.get("normals") else None,
                  ao=out["ao"] if write_kw.get("ao") else None,
                  ascii=write_kw.get("ascii", False), color_type=write_kw.get("color_type", "uchar"))
    assert py_out.read_bytes() == without_kept_comments(cli_out.read_bytes(), mesh_path)

    # The CLI's file read back holds the Python bake's arrays.
    back = litbake.load(cli_out)
    np.testing.assert_array_equal(back["positions"], out["positions"])
    np.testing.assert_array_equal(back["triangles"], out["triangles"])
    if write_kw.get("color_type") == "float":
        np.testing.assert_array_equal(back["colors"], out["colors"])
    else:
        np.testing.assert_array_equal(back["colors"], quantized(out["colors"]))
    if write_kw.get("normals"):
        np.testing.assert_array_equal(back["normals"], out["normals"])
    # The report is --stats' (but for the load and write stages and the
    # timings, and what the CLI's loader counted of an OBJ's polygons).
    want = json.loads(stats.read_text())
    if str(mesh_path).endswith(".obj"):
        for counts in (want["counts"], out["report"]["counts"]):
            del counts["input_faces"], counts["polygons_triangulated"]
    assert out["report"]["counts"] == want["counts"]
    assert set(out["report"]["stages"]) == set(want["stages"]) - {"load", "write"}
    for key in ("error", "refine"):
        assert out["report"].get(key) == want.get(key)


@pytest.mark.parametrize("case", CASES)
def test_bake_file_equals_cli(case, tmp_path):
    # litbake.bake_file is `litbake bake INPUT -o OUTPUT`: the same bytes,
    # the comments a PLY input holds kept as the CLI keeps them.
    _, _, _, bake_kw, write_kw = CASES[case]
    mesh_path, scene_arg, cli_out, stats = cli_bake_of(case, tmp_path)
    file_kw = dict(bake_kw)
    file_kw.update({k: True for k, w in (("write_ao", "ao"), ("write_normals", "normals"), ("ascii", "ascii"))
                    if write_kw.get(w)})
    if "color_type" in write_kw:
        file_kw["color_type"] = write_kw["color_type"]
    py_out = tmp_path / "py.ply"
    result = litbake.bake_file(mesh_path, py_out, scene=scene_arg, **file_kw)
    assert py_out.read_bytes() == cli_out.read_bytes()
    want = json.loads(stats.read_text())
    assert result["report"]["counts"] == want["counts"]
    assert set(result["report"]["stages"]) == set(want["stages"])
    for key in ("error", "refine"):
        assert result["report"].get(key) == want.get(key)


# A 1 x 1 PNG, RGBA (255, 128, 64, 255): signature, IHDR, IDAT (zlib of the
# filter byte 0 and the texel, from Python's zlib), IEND.
PNG = bytes([0x89, 0x50, 0x4E, 0x47, 0x0D, 0x0A, 0x1A, 0x0A, 0x00, 0x00, 0x00, 0x0D, 0x49, 0x48, 0x44, 0x52, 0x00,
             0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x08, 0x06, 0x00, 0x00, 0x00, 0x1F, 0x15, 0xC4, 0x89, 0x00,
             0x00, 0x00, 0x0D, 0x49, 0x44, 0x41, 0x54, 0x78, 0xDA, 0x63, 0xF8, 0xDF, 0xE0, 0xF0, 0x1F, 0x00, 0x07,
             0x00, 0x02, 0xBF, 0xF4, 0x89, 0xD5, 0xF2, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4E, 0x44, 0xAE, 0x42,
             0x60, 0x82])


def test_bake_file_keeps_the_asset_as_the_cli_does(tmp_path):
    # An OBJ with a textured material, to OBJ (its library and groups kept)
    # and to GLB (a primitive per material, the PNG embedded), with the
    # texture kept and ignored: the CLI's bytes and warnings each time.
    (tmp_path / "t.png").write_bytes(PNG)
    (tmp_path / "m.mtl").write_text("newmtl red\nKd 1 0 0\nnewmtl tex\nKd 1 1 1\nmap_Kd t.png\n")
    (tmp_path / "in.obj").write_text("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                     "vt 1 1\ng a\nusemtl red\nf 1/1 2/2 3/3\ng b\nusemtl tex\nf 2/2 4/4 3/3\n")
    for name, options in (("o.obj", []), ("o.glb", []), ("i.glb", ["--texture", "ignore"])):
        out_dir = tmp_path / name.replace(".", "-")
        out_dir.mkdir()
        status, err = cli("bake", tmp_path / "in.obj", "-o", out_dir / ("cli" + name[1:]), *options)
        assert status == 0, err
        kw = {"texture": options[1]} if options else {}
        result = litbake.bake_file(tmp_path / "in.obj", out_dir / ("py" + name[1:]), **kw)
        for suffix in [name[1:]] + ([".mtl"] if name.endswith(".obj") else []):
            assert (out_dir / ("py" + suffix)).read_bytes() == (out_dir / ("cli" + suffix)).read_bytes().replace(
                b"cli.mtl", b"py.mtl"), suffix
        for w in result["warnings"]:
            assert w in err
        assert len(result["warnings"]) == err.count("warning:")
    glb = (tmp_path / "o-glb" / "py.glb").read_bytes()
    assert PNG in glb and b'"name":"tex"' in glb


def test_bake_file_refuses_to_replace_its_input(tmp_path):
    path = tmp_path / "torus.ply"
    path.write_bytes((MESHES / "torus.ply").read_bytes())
    with pytest.raises(litbake.Error) as e:
        litbake.bake_file(path, path)
    assert str(e.value) == f"{path}: refusing to overwrite the input file (use --force)"
    assert path.read_bytes() == (MESHES / "torus.ply").read_bytes()
    litbake.bake_file(path, path, force=True)  # allowed when asked, as --force
    assert path.read_bytes() != (MESHES / "torus.ply").read_bytes()


def test_bake_file_keywords_are_bakes_and_the_files_options():
    files = {"materials", "texture", "ascii", "write_normals", "force", "read_outside_folder"}
    assert set(litbake.bake_file_keywords) == set(litbake.bake_keywords) | files
    # Every option of `litbake bake` but what names the files, what is
    # printed and --format (bake_file reads by extension and content).
    r = subprocess.run([CLI, "bake", "--help"], capture_output=True, text=True)
    options = set(re.findall(r"^ +(?:-\w,)?--([a-z][a-z-]*)", r.stdout, re.MULTILINE))
    renamed = {"normals_from": "normals", "color_type": "colors"}
    as_options = {renamed.get(k, k.replace("_", "-")) for k in files | set(litbake.bake_keywords) - {"progress", "seed"}}
    assert as_options == options - {"help", "output", "output-dir", "format", "scene", "quiet", "stats",
                                    "max-warnings", "no-progress"}
    for k in litbake.bake_file_keywords:
        assert k in litbake.bake_file.__doc__
    p, t = cube()
    with pytest.raises(TypeError, match="bake\\(\\) got an unexpected keyword argument 'texture'"):
        litbake.bake(p, t, texture="keep")
    with pytest.raises(TypeError, match="bake_file\\(\\) got an unexpected keyword argument 'sharpness'"):
        litbake.bake_file(MESHES / "torus.ply", "x.ply", sharpness=1)
    with pytest.raises(litbake.Error, match="materials: expected 'file' or 'scene', got 'mtl'"):
        litbake.bake_file(MESHES / "torus.ply", "x.ply", materials="mtl")


def test_scene_rig_lights_the_mesh():
    # {"rig": "auto"} gives three lights framing the mesh, in Python as on the
    # command line: the torus is brighter than with no lights at all (the
    # global ambient 0.2 times the material's 0.2 alone: 0.04).
    m = litbake.load(MESHES / "torus.ply")
    rig = litbake.bake(m["positions"], m["triangles"], m["normals"], scene={"rig": "auto"})
    assert rig["report"]["counts"]["lights"] == 3
    dark = litbake.bake(m["positions"], m["triangles"], m["normals"], scene={"lights": []})
    np.testing.assert_allclose(dark["colors"][:, :3], 0.04, atol=1e-6)
    assert rig["colors"][:, :3].mean() > 0.2
    auto = litbake.bake(m["positions"], m["triangles"], m["normals"], scene={"lights": []}, lights="auto")
    np.testing.assert_array_equal(auto["colors"], rig["colors"])


@pytest.mark.parametrize("shading", ["smooth", "flat", "crease"])
def test_report_equals_cli_stats(shading, tmp_path):
    # torus.ply with one normal zeroed: the report counts it as an invalid file normal.
    m = litbake.load(MESHES / "torus.ply")
    m["normals"][7] = 0
    mesh = tmp_path / "torus.ply"
    litbake.write(mesh, m["positions"], m["triangles"], np.ones((m["vertex_count"], 4), np.float32), m["normals"])
    stats = tmp_path / "stats.json"
    status, err = cli("bake", mesh, "-o", tmp_path / "o.ply", "-q", "--shading", shading, "--stats", stats)
    assert status == 0, err
    want = json.loads(stats.read_text())
    assert want["counts"]["invalid_file_normals"] == 1
    got = litbake.bake(m["positions"], m["triangles"], m["normals"], shading=shading)["report"]
    assert got["counts"] == want["counts"]
    assert set(got["stages"]) == set(want["stages"]) - {"load", "write"}
    assert got["warnings"] == want["warnings"]



def plane_grid(n):
    """An n x n grid of vertices in the plane z = 0, two triangles a square, normals +z."""
    y, x = np.mgrid[0:n, 0:n]
    p = np.stack([x.ravel(), y.ravel(), np.zeros(n * n)], axis=1).astype(np.float32)
    v = (y[:-1, :-1] * n + x[:-1, :-1]).ravel()
    t = np.concatenate([np.stack([v, v + 1, v + n + 1], 1), np.stack([v, v + n + 1, v + n], 1)]).astype(np.uint32)
    nrm = np.tile(np.array([0, 0, 1], np.float32), (n * n, 1))
    return p, t, nrm


def test_checks_of_large_arrays_count_across_chunks():
    # The module checks its input arrays in chunks of 12,288 values as it
    # copies them: a 100 x 100 grid has 30,000 position values (3 chunks) and
    # 58,806 indices (5 chunks). Faces and normals put on both sides of the
    # chunks' edges (face 4,096 and normal 4,096 start at value 12,288) are
    # each counted once, and a bad value in the last chunk is found.
    p, t, nrm = plane_grid(100)
    for f in (0, 4095, 4096, len(t) - 1):
        t[f, 1] = t[f, 0]
    for v in (0, 4095, 4096, len(p) - 1):
        nrm[v] = 0
    nrm[5000] = [np.nan, 0, 1]
    for threads in (0, 1, 2):
        counts = litbake.bake(p, t, nrm, threads=threads)["report"]["counts"]
        assert counts["repeated_index_faces"] == 4
        assert counts["invalid_file_normals"] == 5
        assert counts["input_vertices"] == 10000 and counts["input_faces"] == len(t)
    nan = p.copy()
    nan[9999, 2] = np.nan
    assert error_of(litbake.bake, nan, t) == "vertex 9999 has a non-finite coordinate"
    bad = t.copy()
    bad[len(t) - 1, 2] = 10000
    assert error_of(litbake.bake, p, bad) == \
        f"face {len(t) - 1} uses vertex index 10000, but there are 10000 vertices"

# --- values worked out by hand -----------------------------------------------

def test_default_scene_lights_by_hand():
    # OpenGL's default: light 0 directional along +z (white diffuse), material
    # ambient 0.2 and diffuse 0.8, global ambient 0.2, no specular. A vertex
    # with normal n gets 0.2 * 0.2 + 0.8 * max(n . z, 0).
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=np.float32)
    t = np.array([[0, 1, 2]], dtype=np.uint32)
    out = litbake.bake(p, t)
    np.testing.assert_allclose(out["colors"], [[0.84, 0.84, 0.84, 1.0]] * 3, rtol=0, atol=1e-6)
    np.testing.assert_allclose(out["normals"], [[0, 0, 1]] * 3, atol=1e-7)
    # Normals 60 degrees away from the light: 0.04 + 0.8 * cos(60) = 0.44.
    n = np.array([[np.sin(np.pi / 3), 0, np.cos(np.pi / 3)]] * 3, dtype=np.float32)
    out = litbake.bake(p, t, normals=n)
    np.testing.assert_allclose(out["colors"][:, :3], 0.44, rtol=0, atol=1e-6)
    # Facing away: ambient only.
    out = litbake.bake(p, t, normals=-np.ascontiguousarray(n))
    np.testing.assert_allclose(out["colors"][:, :3], 0.04, rtol=0, atol=1e-6)


def test_scene_from_dict_lights_by_hand():
    # One red light from +x, material diffuse (0.5, 0.5, 0.5), no ambient:
    # a normal along +x gets (0.5, 0, 0); alpha is the diffuse alpha.
    scene = {"light_model": {"ambient": [0, 0, 0, 1]},
             "material": {"ambient": [0, 0, 0, 1], "diffuse": [0.5, 0.5, 0.5, 0.25]},
             "lights": [{"position": [1, 0, 0, 0], "diffuse": [1, 0, 0, 1]}]}
    p = np.array([[0, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float32)  # counter-clockwise seen from +x
    t = np.array([[0, 1, 2]], dtype=np.uint32)
    for s in (scene, litbake.Scene(scene)):
        out = litbake.bake(p, t, scene=s)
        np.testing.assert_allclose(out["colors"], [[0.5, 0, 0, 0.25]] * 3, rtol=0, atol=1e-6)


def test_ao_of_open_plane_is_one():
    # Nothing above a plane: every AO ray escapes.
    x, y = np.meshgrid(np.arange(4, dtype=np.float32), np.arange(4, dtype=np.float32))
    p = np.stack([x.ravel(), y.ravel(), np.zeros(16, np.float32)], axis=1)
    q = [(i + 4 * j, i + 1 + 4 * j, i + 5 + 4 * j, i + 4 + 4 * j) for j in range(3) for i in range(3)]
    t = np.array([tri for a, b, c, d in q for tri in ((a, b, c), (a, c, d))], dtype=np.uint32)
    out = litbake.bake(p, t, ao=8)
    assert out["ao"].shape == (16,) and out["ao"].dtype == np.float32
    np.testing.assert_array_equal(out["ao"], np.ones(16, np.float32))
    assert "ao" not in litbake.bake(p, t)


# --- flat and crease shading ---------------------------------------------------

def test_cube_vertex_counts():
    p, t = cube()
    smooth = litbake.bake(p, t)
    assert smooth["positions"].shape == (8, 3) and smooth["triangles"].shape == (12, 3)
    flat = litbake.bake(p, t, shading="flat")
    assert flat["positions"].shape == (36, 3)  # 3 corners per triangle
    np.testing.assert_array_equal(flat["triangles"].ravel(), np.arange(36))
    assert flat["report"]["counts"]["output_vertices"] == 36
    # Flat: the three corners of each triangle share one normal and one colour.
    c = flat["colors"].reshape(12, 3, 4)
    np.testing.assert_array_equal(c, np.repeat(c[:, :1], 3, axis=1))
    # Crease at 30 degrees: the 90-degree edges are sharp, each corner splits into its 3 faces' fans.
    crease = litbake.bake(p, t, shading="crease", crease_angle=30)
    assert crease["positions"].shape == (24, 3)
    assert crease["report"]["counts"]["duplicated_vertices"] == 16
    # Normals of the split vertices are the face normals (axis vectors).
    np.testing.assert_allclose(np.abs(crease["normals"]).sum(axis=1), 1.0, atol=1e-6)
    # Above 90 degrees no edge is sharp: the shared vertices stay.
    assert litbake.bake(p, t, shading="crease", crease_angle=100)["positions"].shape == (8, 3)


# --- bad arrays and options ----------------------------------------------------

def error_of(f, *args, **kw):
    with pytest.raises(litbake.Error) as e:
        f(*args, **kw)
    return str(e.value)


def test_bad_arrays_raise():
    p, t = cube()
    assert error_of(litbake.bake, p[:, :2].copy(), t) == "positions: expected shape (n, 3), got (8, 2)"
    assert error_of(litbake.bake, p.ravel(), t) == "positions: expected shape (n, 3), got (24,)"
    assert error_of(litbake.bake, p.tolist(), t) == "positions: expected a numpy array of shape (n, 3), got list"
    assert error_of(litbake.bake, p, t, normals=np.zeros((7, 3), np.float32)) == \
        "normals: expected 8 rows (one per vertex), got 7"
    assert error_of(litbake.bake, p, t, colors=np.zeros((8, 3), np.float32)) == \
        "colors: expected shape (n, 4), got (8, 3)"


def test_bad_dtypes_raise():
    p, t = cube()
    for dtype in (np.complex64, np.complex128, object, bool, "U3", "datetime64[s]"):
        assert error_of(litbake.bake, p.astype(dtype), t) == \
            f"positions: expected a real dtype (float or integer), got {np.dtype(dtype)}"
    for dtype in (np.float32, np.float64, np.complex64, bool, object):
        assert error_of(litbake.bake, p, t.astype(dtype)) == \
            f"triangles: expected an integer dtype, got {np.dtype(dtype)}"
    assert error_of(litbake.bake, p, t, normals=p.astype(np.complex64)) == \
        "normals: expected a real dtype (float or integer), got complex64"
    c = np.ones((8, 4), np.float32)
    assert error_of(litbake.write, "/tmp/never.ply", p, t, c.astype(bool)) == \
        "colors: expected a real dtype (float or integer), got bool"
    assert error_of(litbake.render, p, t.astype(np.float64), c) == "triangles: expected an integer dtype, got float64"


def test_indices_beyond_32_bits_raise_naming_the_face():
    p, t = cube()
    for dtype, value in ((np.int64, -1), (np.int32, -7), (np.int8, -128), (np.int64, 2**32), (np.uint64, 2**32),
                         (np.uint64, 2**64 - 1)):
        bad = t.astype(dtype)
        bad[5, 1] = value
        assert error_of(litbake.bake, p, bad) == \
            f"triangles: face 5 has vertex index {value}, outside 0 to 4294967295 (32-bit indices)"
        assert error_of(litbake.write, "/tmp/never.ply", p, bad, np.ones((8, 4), np.float32)).startswith(
            "triangles: face 5 has vertex index")
    # In 32 bits, an index past the last vertex is the library's message.
    big = t.astype(np.int64)
    big[2, 0] = 2**32 - 1
    assert error_of(litbake.bake, p, big) == "face 2 uses vertex index 4294967295, but there are 8 vertices"


def unaligned(a):
    """A copy of `a` whose data starts one byte past an aligned address."""
    buf = np.zeros(a.nbytes + 1, np.uint8)
    out = buf[1:].view(a.dtype).reshape(a.shape)
    out[...] = a
    assert not out.flags.aligned
    return out


def test_any_real_dtype_and_layout_bakes_as_float32_and_uint32(tmp_path):
    m = litbake.load(MESHES / "torus.ply")
    p, t, n = m["positions"], m["triangles"], m["normals"]
    want = litbake.bake(p, t, n, shading="crease", crease_angle=20)
    wide = np.zeros((len(p), 6), np.float64)
    wide[:, ::2] = p
    variants = {
        "float64": (p.astype(np.float64), t.astype(np.int64), n.astype(np.float64)),
        "int32 indices, float16-exact normals": (p, t.astype(np.int32), n),
        "uint16 indices": (p, t.astype(np.uint16), n),
        "uint64 indices": (p, t.astype(np.uint64), n),
        "Fortran order": (np.asfortranarray(p), np.asfortranarray(t), np.asfortranarray(n)),
        "sliced": (wide[:, ::2], np.repeat(t, 2, axis=0)[::2], np.repeat(n, 3, axis=1)[:, ::3]),
        "byte-swapped": (p.astype(">f4"), t.astype(">u4"), n.astype(">f8")),
        "unaligned": (unaligned(p), unaligned(t), unaligned(n)),
        "read-only": tuple(np.frombuffer(a.tobytes(), a.dtype).reshape(a.shape) for a in (p, t, n)),
    }
    for name, (vp, vt, vn) in variants.items():
        got = litbake.bake(vp, vt, vn, shading="crease", crease_angle=20)
        for key in ("positions", "triangles", "colors", "normals"):
            np.testing.assert_array_equal(got[key], want[key], err_msg=f"{name}: {key}")
    # Integer positions (exact in float32).
    q, tq = cube()
    np.testing.assert_array_equal(litbake.bake(q.astype(np.int64), tq)["colors"], litbake.bake(q, tq)["colors"])
    # write and render take the same arrays.
    wp, wt, wc = want["positions"], want["triangles"], want["colors"]
    picture = litbake.render(wp, wt, wc, size=(32, 24))
    np.testing.assert_array_equal(
        litbake.render(wp.astype(np.float64), wt.astype(np.int64), np.asfortranarray(wc.astype(">f8")),
                       size=(32, 24)), picture)
    litbake.write(tmp_path / "f32.ply", wp, wt, wc)
    litbake.write(tmp_path / "f64.ply", wp.astype(np.float64), wt.astype(np.int32), wc.astype(np.float64))
    assert (tmp_path / "f32.ply").read_bytes() == (tmp_path / "f64.ply").read_bytes()


def test_float32_and_uint32_inputs_are_not_copied_by_numpy():
    # numpy reports its buffers to tracemalloc; the library's own copy (into
    # its Mesh) and the outputs (its vectors) are not numpy's. Arrays already
    # C-contiguous float32 / uint32 are read in place: no numpy buffer is
    # made. float64 ones are converted: a float32 buffer of the same shape.
    import tracemalloc
    p, t = grid(200)  # 40,000 vertices: 480,000 bytes of float32 positions
    litbake.bake(p, t)
    p64 = p.astype(np.float64)
    peaks = []
    for positions in (p, p64):
        tracemalloc.start()
        litbake.bake(positions, t)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    assert peaks[0] < 100_000, peaks
    assert peaks[1] >= p.nbytes, peaks


def test_bad_values_raise_with_the_library_messages():
    p, t = cube()
    nan = p.copy()
    nan[5, 1] = np.nan
    assert error_of(litbake.bake, nan, t) == "vertex 5 has a non-finite coordinate"
    inf = p.copy()
    inf[2, 0] = np.inf
    assert error_of(litbake.bake, inf, t) == "vertex 2 has a non-finite coordinate"
    neg = p.copy()
    neg[7, 2] = -np.nan
    assert error_of(litbake.bake, neg, t) == "vertex 7 has a non-finite coordinate"
    bad = t.copy()
    bad[3, 2] = 8
    assert error_of(litbake.bake, p, bad) == "face 3 uses vertex index 8, but there are 8 vertices"
    top = t.copy()
    top[11, 0] = 0xFFFFFFFF
    assert error_of(litbake.bake, p, top) == "face 11 uses vertex index 4294967295, but there are 8 vertices"
    assert error_of(litbake.bake, np.zeros((0, 3), np.float32), t) == \
        "face 0 uses vertex index 0, but there are 0 vertices"
    c = np.ones((8, 4), np.float32)
    assert error_of(litbake.write, "/tmp/never.ply", p, bad, c) == \
        "face 3 uses vertex index 8, but there are 8 vertices"
    assert error_of(litbake.render, p, bad, c) == "face 3 uses vertex index 8, but there are 8 vertices"


def test_bad_options_raise():
    p, t = cube()
    assert error_of(litbake.bake, p, t, shading="gouraud") == \
        "shading: expected 'smooth', 'flat' or 'crease', got 'gouraud'"
    assert error_of(litbake.bake, p, t, normals_from="x").startswith("normals_from: expected 'auto'")
    assert error_of(litbake.bake, p, t, kernel="x").startswith("kernel: expected 'exact'")
    assert error_of(litbake.bake, p, t, ao=-1) == "ao: must be from 0 (off) to 1048576 rays, got -1"
    assert error_of(litbake.bake, p, t, crease_angle=200) == \
        "crease_angle: must be a number of degrees from 0 to 180, got 200"
    assert error_of(litbake.write, "/tmp/x.ply", p, t, np.ones((8, 4), np.float32), color_type="half") == \
        "color_type: expected 'uchar' or 'float', got 'half'"
    assert error_of(litbake.render, p, t, None, size=(0, 10)).startswith("size: expected (width, height)")
    assert error_of(litbake.render, p, t, None, threads=-1) == \
        "threads: must be from 0 (all cores) to 1024, got -1"
    with pytest.raises(TypeError, match="unexpected keyword argument 'clamp'"):
        litbake.bake(p, t, clamp=False)


# The CLI's rules, with its messages in keyword style: each is what
# `litbake bake` says for the same value (checked against the program).
CLI_REFUSALS = [
    ({"ao": 4, "ao_distance": 1e-300}, ["--ao", "4", "--ao-distance", "1e-300"]),
    ({"ao": 4, "ao_distance": 0}, ["--ao", "4", "--ao-distance", "0"]),
    ({"ao": 4, "ao_distance": float("nan")}, ["--ao", "4", "--ao-distance", "nan"]),
    ({"max_error": float("nan")}, ["--max-error", "nan"]),
    ({"max_error": 256}, ["--max-error", "256"]),
    ({"error_density": float("nan")}, ["--error-density", "nan"]),
    ({"error_density": 0}, ["--error-density", "0"]),
    ({"fit_smoothing": -1}, ["--fit-smoothing", "-1"]),
    ({"threads": 2**32 + 1}, ["--threads", "4294967297"]),
    ({"shadow_samples": 0}, ["--shadow-samples", "0"]),
    ({"ao": 2**20 + 1}, ["--ao", "1048577"]),
    ({"max_vertices": 0, "max_error": 1}, ["--max-vertices", "0", "--max-error", "1"]),
    ({"max_vertices": 2**31 + 1, "max_error": 1}, ["--max-vertices", "2147483649", "--max-error", "1"]),
    ({"write_ao": True}, ["--write-ao"]),
    ({"ao_to_alpha": True}, ["--ao-to-alpha"]),
    ({"camera": [0, 0, 1, 0, 0, 1, 0, 1, 0]}, ["--camera", "0,0,1,0,0,1,0,1,0"]),
    ({"camera": [0, 0, 1, 0, 0, -1, 0, 0, 1]}, ["--camera", "0,0,1,0,0,-1,0,0,1"]),
    ({"up": "w", "lights": "auto"}, ["--up", "w", "--lights", "auto"]),
]


@pytest.mark.parametrize("i", range(len(CLI_REFUSALS)))
def test_option_refusals_are_the_clis(i, tmp_path):
    keywords, args = CLI_REFUSALS[i]
    status, err = cli("bake", MESHES / "cube.obj", "-o", tmp_path / "o.ply", "-q", *args)
    assert status == 2, err
    prefix, suffix = "litbake: error: --", " (see litbake bake --help)"
    assert err.startswith(prefix) and err.rstrip("\n").endswith(suffix), err
    option, message = err.rstrip("\n")[len(prefix):-len(suffix)].split(": ", 1)
    p, t = cube()
    got = error_of(litbake.bake, p, t, **keywords)
    # The keyword style: every --name in the message is its keyword.
    keyword_style = re.sub(r"--([a-z][a-z-]*)", lambda m: m.group(1).replace("-", "_"), message)
    assert got == option.replace("-", "_") + ": " + keyword_style, (got, err)


def test_option_types_raise():
    p, t = cube()
    assert error_of(litbake.bake, p, t, ao=2.5) == "ao: expected an integer, got float"
    assert error_of(litbake.bake, p, t, ao=True) == "ao: expected an integer, got bool"
    assert error_of(litbake.bake, p, t, shadows=1) == "shadows: expected True or False, got int"
    assert error_of(litbake.bake, p, t, crease_angle="30") == "crease_angle: expected a number, got str"
    assert error_of(litbake.bake, p, t, max_error=10**400) == \
        "max_error: must be 0 (off) or a positive number of 8-bit steps up to 255, got inf"
    assert error_of(litbake.bake, p, t, seed=-1) == "seed: must be from 0 to 4294967295, got -1"
    assert error_of(litbake.bake, p, t, camera="front") == \
        "camera: expected 9 numbers (eye, target, up), a dict {'eye', 'target', 'up'} or None"
    assert error_of(litbake.bake, p, t, camera={"eye": [0, 0, 1], "at": [0, 0, 0]}) == \
        "camera: unknown key 'at' (expected 'eye', 'target' and 'up')"
    assert error_of(litbake.bake, p, t, camera={"eye": [0, 0]}) == "camera.eye: expected 3 numbers"
    assert error_of(litbake.bake, p, t, camera=[0, 0, 1e39, 0, 0, 0, 0, 1, 0]) == \
        "camera: eye, target and up must be finite numbers"
    assert error_of(litbake.bake, p, t, up=1) == "up: expected 'x', 'y', 'z', '-x', '-y' or '-z', got int"
    assert error_of(litbake.bake, p, t, lights="rig") == "lights: expected 'scene' or 'auto', got 'rig'"
    assert error_of(litbake.bake, p, t, progress=3) == \
        "progress: expected a callable(stage, pass, done, total, elapsed) or None, got int"
    # numpy scalars are numbers and integers.
    out = litbake.bake(p, t, ao=np.int64(2), ao_distance=np.float32(0.5), crease_angle=np.float64(10))
    assert out["ao"].shape == (8,)


def test_idle_options_are_warnings():
    p, t = cube()
    out = litbake.bake(p, t, up="z", max_vertices=10, error_density=2, crease_angle=10, shadow_samples=4,
                       ao_mode="full", fit_smoothing=1)
    assert out["warnings"] == [
        "crease_angle has no effect without shading crease",
        "shadow_samples has no effect without shadows",
        "ao_mode full has no effect without ao N",
        "fit_smoothing has no effect without fit least-squares",
        "max_vertices has no effect without max_error",
        "error_density has no effect without measure_error, fit least-squares or max_error",
        "up has no effect without lights auto",
    ]
    used = litbake.bake(p, t, up="z", lights="auto", max_vertices=10, max_error=50, error_density=2,
                        shading="crease", crease_angle=10)
    assert used["warnings"] == []
    # The rig a scene asks for takes `up` too.
    assert litbake.bake(p, t, scene={"rig": "auto"}, up="z")["warnings"] == []
    assert litbake.bake(p, t, up=None)["warnings"] == []


# The options of `litbake bake` that are not bake options: files, what is
# printed, the writer's (litbake.write's) and the materials of a file.
# read-outside-folder: how a file is loaded, litbake.load's keyword (bake takes arrays).
CLI_ONLY = {"help", "output", "output-dir", "format", "scene", "materials", "ascii", "write-normals", "force",
            "quiet", "stats", "max-warnings", "no-progress", "texture", "read-outside-folder"}


def test_every_bake_option_of_the_cli_is_a_keyword():
    r = subprocess.run([CLI, "bake", "--help"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    options = set(re.findall(r"^ +(?:-\w,)?--([a-z][a-z-]*)", r.stdout, re.MULTILINE))
    assert {"shading", "max-error", "camera", "up"} <= options
    keywords = set(litbake.bake_keywords)
    assert {"progress", "seed", "normals_from", "color_type"} <= keywords  # seed: the CLI's is 0
    renamed = {"normals_from": "normals", "color_type": "colors"}  # the option names of arrays
    as_options = {renamed.get(k, k.replace("_", "-")) for k in keywords - {"progress", "seed"}}
    assert as_options == options - CLI_ONLY
    for k in keywords:
        assert k in litbake.bake.__doc__


BRIGHT = {"lights": [{"position": [0, 0, 1, 0], "diffuse": [3, 3, 3, 1]}]}
AREA = {"lights": [{"position": [0, 3, 0, 1], "diffuse": [1, 1, 1, 1], "area": {"shape": "sphere", "radius": 0.5}}]}


def differs(key):
    return lambda a, b: not np.array_equal(a[key], b[key])


# keyword: (mesh, keywords of the plain bake, the keywords added, what tells the two apart).
EFFECTS = {
    "shading": ("cube.obj", {}, {"shading": "flat"}, lambda a, b: b["positions"].shape == (36, 3)),
    "crease_angle": ("torus.ply", {"shading": "crease"}, {"crease_angle": 5},
                     lambda a, b: b["positions"].shape[0] > a["positions"].shape[0]),
    "normals_from": ("torus.ply", {}, {"normals_from": "uniform"}, differs("normals")),
    "fit": ("torus.ply", {}, {"fit": "least-squares"}, lambda a, b: "fit_clamped" in b["report"]["counts"]),
    "fit_smoothing": ("torus.ply", {"fit": "least-squares"}, {"fit_smoothing": 0.5}, differs("colors")),
    "hdr": ("torus.ply", {"scene": BRIGHT}, {"hdr": True},
            lambda a, b: a["colors"].max() == 1 and b["colors"].max() > 1.5),
    "camera": ("plane.ply", {"scene": SCENES / "two-sided.json"}, {"camera": [0, 1, 3, 0, 0, 0, 0, 1, 0]},
               lambda a, b: 2 * len(b["triangles"]) == len(a["triangles"])),
    "lights": ("torus.ply", {}, {"lights": "auto"}, lambda a, b: b["report"]["counts"]["lights"] == 3),
    "up": ("torus.ply", {"lights": "auto"}, {"up": "z"}, differs("colors")),
    "shadows": ("sphere-over-plane.obj", {}, {"shadows": True}, lambda a, b: "shadow_rays" in b["report"]["counts"]),
    "shadow_samples": ("sphere-over-plane.obj", {"scene": AREA, "shadows": True}, {"shadow_samples": 4},
                       lambda a, b: b["report"]["counts"]["shadow_rays"] * 4 == a["report"]["counts"]["shadow_rays"]),
    "ao": ("sphere-over-plane.obj", {}, {"ao": 4}, lambda a, b: "ao" not in a and b["ao"].min() < 1),
    "ao_distance": ("sphere-over-plane.obj", {"ao": 8}, {"ao_distance": float("inf")}, differs("ao")),
    "ao_mode": ("sphere-over-plane.obj", {"ao": 8}, {"ao_mode": "full"}, differs("colors")),
    # AO scaling the whole colour, which the noise bound is on (under the default scene's ambient, 0.04 of it,
    # every vertex's first round already meets it).
    "noise": ("sphere-over-plane.obj", {"ao": 16, "ao_mode": "full"}, {"noise": 2, "max_samples": 16384},
              lambda a, b: "ao_noise" in b["report"] and b["report"]["ao_noise"]["max"] <= 2
              and b["report"]["counts"]["ao_rays"] > a["report"]["counts"]["ao_rays"]),
    "max_samples": ("sphere-over-plane.obj", {"ao": 16, "noise": 1, "ao_mode": "full"}, {"max_samples": 32},
                    lambda a, b: b["report"]["counts"]["ao_rays"] <= 32 * len(b["positions"])
                    < a["report"]["counts"]["ao_rays"]),
    "bounces": ("sphere-over-plane.obj", {}, {"bounces": 1},
                lambda a, b: "bounce_rays" in b["report"]["counts"] and (b["colors"] >= a["colors"]).all()
                and (b["colors"] > a["colors"]).any()),
    "bounce_samples": ("sphere-over-plane.obj", {"bounces": 1}, {"bounce_samples": 16},
                       lambda a, b: a["report"]["counts"]["bounce_rays"] == 4 * b["report"]["counts"]["bounce_rays"]),
    "write_ao": ("sphere-over-plane.obj", {"ao": 4}, {"write_ao": False}, lambda a, b: "ao" in a and "ao" not in b),
    "ao_to_alpha": ("sphere-over-plane.obj", {"ao": 8}, {"ao_to_alpha": True},
                    lambda a, b: np.array_equal(b["colors"][:, 3], a["ao"]) and a["colors"][:, 3].min() == 1),
    "measure_error": ("torus.ply", {}, {"measure_error": True}, lambda a, b: "error" in b["report"]),
    "error_density": ("torus.ply", {"measure_error": True}, {"error_density": 2},
                      lambda a, b: b["report"]["error"]["density"] == 2 and a["report"]["error"]["density"] == 4),
    "max_error": ("torus.ply", {"scene": SCENES / "shiny.json"}, {"max_error": 1}, lambda a, b: "refine" in b["report"]),
    "max_vertices": ("torus.ply", {"scene": SCENES / "shiny.json", "max_error": 0.5}, {"max_vertices": 1300},
                     lambda a, b: b["report"]["refine"]["budget_hit"] == 1 and len(b["positions"]) < len(a["positions"])),
    "color_type": ("torus.ply", {"scene": SCENES / "shiny.json", "measure_error": True}, {"color_type": "float"},
               lambda a, b: b["report"]["error"]["rms"] < a["report"]["error"]["rms"]),
    "threads": ("torus.ply", {}, {"threads": 1}, lambda a, b: np.array_equal(a["colors"], b["colors"])),
    "kernel": ("torus.ply", {"scene": SCENES / "shiny.json"}, {"kernel": "fast"}, differs("colors")),
    "seed": ("sphere-over-plane.obj", {"ao": 8}, {"seed": 7}, differs("ao")),
}


@pytest.mark.parametrize("keyword", EFFECTS)
def test_every_keyword_changes_what_it_names(keyword):
    mesh, plain_kw, added, tell = EFFECTS[keyword]
    m = litbake.load(MESHES / mesh)
    plain = litbake.bake(m["positions"], m["triangles"], m["normals"], **plain_kw)
    given = litbake.bake(m["positions"], m["triangles"], m["normals"], **plain_kw, **added)
    assert tell(plain, given), keyword


def test_every_keyword_has_an_effect_test():
    assert set(EFFECTS) == set(litbake.bake_keywords) - {"progress"}


def test_progress_reports_each_stage_to_its_end():
    m = litbake.load(MESHES / "torus.ply")
    calls = []
    out = litbake.bake(m["positions"], m["triangles"], m["normals"], scene=SCENES / "shiny.json", ao=16,
                       fit="least-squares", max_error=1, progress=lambda *a: calls.append(a))
    refine = out["report"]["refine"]
    assert refine["passes"] >= 2
    # The truth of the triangles a pass leaves is kept: every pass's samples are lit or kept, at least the
    # last pass's (the report's error samples) and the first's.
    assert refine["samples_lit"] + refine["samples_kept"] > out["report"]["error"]["samples"]
    assert refine["samples_kept"] > 0
    # Each pass's stages, the last the report's own (but for refine, the passes before it).
    passes = out["report"]["pass_stages"]
    assert len(passes) == refine["passes"] and all("error" in p and "refine" not in p for p in passes)
    assert passes[-1]["error"] == out["report"]["stages"]["error"]
    stage_names = {"load", "normals", "rays", "shade", "fit", "fit_solve", "error", "refine", "write"}
    runs = {}
    for stage, pass_, done, total, elapsed in calls:
        assert stage in stage_names and isinstance(pass_, int) and elapsed >= 0
        runs.setdefault((stage, pass_), []).append((done, total))
    assert any(stage == "rays" for stage, _ in runs), calls
    assert any(pass_ > 0 for _, pass_ in runs), calls  # the refinement passes
    for key, seq in runs.items():
        dones = [d for d, _ in seq]
        assert dones == sorted(dones), key
        assert len({t for _, t in seq}) == 1, key
        assert seq[-1][0] == seq[-1][1], key


def test_progress_exception_is_raised_after_the_bake():
    m = litbake.load(MESHES / "torus.ply")
    calls = []

    def stop(*args):
        calls.append(args)
        raise ValueError("stop here")

    with pytest.raises(ValueError, match="stop here"):
        litbake.bake(m["positions"], m["triangles"], m["normals"], ao=16, progress=stop)
    assert len(calls) == 1  # not called again once it raised


def test_file_errors_equal_the_cli(tmp_path):
    missing = tmp_path / "missing.ply"
    status, err = cli("bake", missing, "-o", tmp_path / "o.ply", "-q")
    assert status != 0
    assert err.strip() == "litbake: error: " + error_of(litbake.load, missing)
    assert error_of(litbake.load, 42) == "path: expected a path (str or os.PathLike), got int"
    p, t = cube()
    msg = error_of(litbake.write, tmp_path / "mesh.xyz", p, t, np.ones((8, 4), np.float32))
    assert msg.startswith(str(tmp_path / "mesh.xyz") + ": ")


def test_error_text_is_one_line_as_the_cli_prints_it(tmp_path):
    # A control character in a file name is escaped, in litbake.Error as in
    # the CLI's line (escape_controls, include/litbake/status.h).
    bad = tmp_path / "bad\nname\x1b[31m.ply"
    bad.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 1\n")
    msg = error_of(litbake.load, bad)
    assert "\n" not in msg and "\x1b" not in msg
    assert msg.startswith(str(tmp_path) + "/bad\\nname\\x1b[31m.ply: ")
    status, err = cli("bake", bad, "-o", tmp_path / "o.ply", "-q")
    assert status == 1
    assert err == "litbake: error: " + msg + "\n"


def test_load_reads_side_files_outside_the_folder_only_when_asked(tmp_path):
    # A glTF triangle whose buffer is ../tri.bin (docs/robustness.md, "Side files").
    np.array([0, 0, 0, 1, 0, 0, 0, 1, 0], np.float32).tofile(tmp_path / "tri.bin")
    (tmp_path / "mesh").mkdir()
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
           "buffers": [{"byteLength": 36, "uri": "../tri.bin"}],
           "bufferViews": [{"buffer": 0, "byteLength": 36}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                          "min": [0, 0, 0], "max": [1, 1, 0]}]}
    path = tmp_path / "mesh" / "x.gltf"
    path.write_text(json.dumps(doc))
    assert error_of(litbake.load, path) == (
        f"{path}: buffers[0].uri '../tri.bin': is outside the mesh file's folder (litbake reads side files from "
        "that folder and below; --read-outside-folder allows relative paths outside it)")
    m = litbake.load(path, read_outside_folder=True)
    assert m["positions"].tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    assert m["triangles"].tolist() == [[0, 1, 2]]


# --- scenes ----------------------------------------------------------------------

BAD_SCENES = [
    {"lights": [{"spot_cutoff": 95}]},
    {"lights": [{}, {"position": [0, 0, 1]}]},
    {"material": {"shininess": 200}},
    {"light_model": {"two_side": 1}},
    {"lightz": []},
    {"camera": {"eye": [0, 0, 1], "target": [0, 0, 1]}},
]


@pytest.mark.parametrize("i", range(len(BAD_SCENES)))
def test_scene_messages_equal_the_cli(i, tmp_path):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(BAD_SCENES[i]))
    status, err = cli("bake", MESHES / "cube.obj", "-o", tmp_path / "o.ply", "--scene", path, "-q")
    assert status != 0
    from_file = error_of(litbake.Scene, path)
    assert err.strip() == "litbake: error: " + from_file
    # The same scene as a dict or JSON text: the message without the path.
    assert from_file == f"{path}: " + error_of(litbake.Scene, BAD_SCENES[i])
    assert from_file == f"{path}: " + error_of(litbake.Scene, json.dumps(BAD_SCENES[i]))
    p, t = cube()
    assert error_of(litbake.bake, p, t, scene=BAD_SCENES[i]) == error_of(litbake.Scene, BAD_SCENES[i])


def test_spot_cutoff_message():
    assert error_of(litbake.Scene, {"lights": [{"spot_cutoff": 95}]}) == \
        "lights[0].spot_cutoff: must be in [0, 90] or 180, got 95"


def test_scene_round_trip():
    default = litbake.Scene()
    d = default.to_dict()
    assert len(d["lights"]) == 1 and default.light_count == 1
    assert d["lights"][0]["diffuse"] == [1, 1, 1, 1]  # GL_LIGHT0's white diffuse
    assert d["material"]["diffuse"] == pytest.approx([0.8, 0.8, 0.8, 1])
    s = litbake.Scene(SCENES / "spotlights.json")
    assert s.light_count == 2 and repr(s) == "litbake.Scene(2 lights)"
    assert litbake.Scene(s.to_dict()) == s and litbake.Scene(s.to_json()) == s and litbake.Scene(s) == s
    assert s != default
    assert error_of(litbake.Scene, 3.5) == "scene: expected a litbake.Scene, a dict, JSON text or a path, got float"


# --- load, write, render -------------------------------------------------------

def test_load_arrays():
    m = litbake.load(str(MESHES / "torus.ply"))
    assert m["positions"].shape == (1152, 3) and m["positions"].dtype == np.float32
    assert m["triangles"].shape == (2304, 3) and m["triangles"].dtype == np.uint32
    assert m["normals"].shape == (1152, 3) and m["colors"] is None
    assert (m["vertex_count"], m["triangle_count"]) == (1152, 2304)
    assert m["positions"].flags.c_contiguous and m["positions"].flags.writeable
    # torus.ply is make_torus(nu, nv, 1, 0.35) (tools/genmesh): every vertex lies
    # at distance 0.35 from the unit circle in the z = 0 plane.
    p = m["positions"].astype(np.float64)
    ring = np.hypot(p[:, 0], p[:, 1]) - 1.0
    np.testing.assert_allclose(np.hypot(ring, p[:, 2]), 0.35, atol=1e-6)
    cube_obj = litbake.load(MESHES / "cube.obj")
    assert cube_obj["normals"] is None


def test_load_obj_corner_normals(tmp_path):
    # An OBJ's normals are per corner: returned per vertex where every corner
    # of a vertex uses the same one, else None with a warning.
    shared = tmp_path / "quad.obj"
    shared.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\n")
    m = litbake.load(shared)
    np.testing.assert_array_equal(m["normals"], [[0, 0, 1]] * 4)
    assert m["triangles"].shape == (2, 3) and m["warnings"] == []
    split = tmp_path / "split.obj"
    split.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 -1\nvn 0 -1 0\n"
                     "f 1//1 3//1 2//1\nf 1//2 2//2 4//2\n")
    m = litbake.load(split)
    assert m["normals"] is None
    assert m["warnings"] == ["the file's per-corner normals differ at 2 vertices: normals are not returned "
                             "(a bake of these arrays computes them)"]


def test_outputs_do_not_alias_inputs():
    p, t = cube()
    out = litbake.bake(p, t)
    p[0] = 99
    assert out["positions"][0].tolist() == [0, 0, 0]
    out["positions"][1] = 5  # the output is the caller's own, writeable array
    assert p[1].tolist() == [1, 0, 0]


def test_render_picture(tmp_path):
    # A square facing the camera in one colour fills the middle of the
    # picture; the margin around it is background.
    p = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], dtype=np.float32)
    t = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.uint32)
    c = np.tile(np.array([0.5, 0.25, 1.0, 1.0], np.float32), (4, 1))
    path = tmp_path / "square.png"
    img = litbake.render(p, t, c, path, size=(40, 30), background=(0, 0, 0))
    assert img.shape == (30, 40, 4) and img.dtype == np.uint8
    assert img[15, 20].tolist() == [128, 64, 255, 255]  # round(255 * c)
    assert img[0, 0].tolist() == [0, 0, 0, 255]
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # A camera from behind (looking down +z) sees the same square.
    back = litbake.render(p, t, c, size=(40, 30), camera={"eye": [0, 0, -5], "target": [0, 0, 0], "up": [0, 1, 0]})
    assert back[15, 20].tolist() == [128, 64, 255, 255]
    # The same view as a 4x4 matrix: a rotation of 180 degrees about y, moved 5 back.
    view = np.array([[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -1, -5], [0, 0, 0, 1]], dtype=np.float64)
    np.testing.assert_array_equal(litbake.render(p, t, c, size=(40, 30), camera=view), back)
    assert error_of(litbake.render, p, t, c, camera={"eye": [0, 0, 1], "target": [0, 0, 1]}) == \
        "camera.target: must differ from camera.eye"


def test_render_equals_cli(tmp_path):
    # The CLI's bake read back and drawn from Python is the CLI's own picture, byte for byte.
    baked = tmp_path / "lit.ply"
    status, err = cli("bake", MESHES / "torus.ply", "-o", baked, "--scene", SCENES / "shiny.json", "-q")
    assert status == 0, err
    status, err = cli("render", baked, "-o", tmp_path / "cli.png", "--scene", SCENES / "shiny.json",
                      "--size", "160x120", "-q")
    assert status == 0, err
    m = litbake.load(baked)
    litbake.render(m["positions"], m["triangles"], m["colors"], tmp_path / "py.png", size=(160, 120),
                   camera=litbake.Scene(SCENES / "shiny.json"))
    assert (tmp_path / "py.png").read_bytes() == (tmp_path / "cli.png").read_bytes()


# --- threads -----------------------------------------------------------------------

def grid(n):
    """An n x n vertex grid on a bumpy height field: (n-1)^2 quads."""
    x, y = np.meshgrid(np.linspace(-1, 1, n, dtype=np.float32), np.linspace(-1, 1, n, dtype=np.float32))
    z = 0.2 * np.sin(6 * x) * np.cos(6 * y)
    p = np.ascontiguousarray(np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1), dtype=np.float32)
    i = np.arange(n - 1)
    a = (i[None, :] + n * i[:, None]).ravel()
    t = np.concatenate([np.stack([a, a + 1, a + n + 1], 1), np.stack([a, a + n + 1, a + n], 1)])
    return p, np.ascontiguousarray(t, dtype=np.uint32)


def test_gil_released_during_bake():
    p, t = grid(200)
    result = {}

    def work():
        result["start"] = time.perf_counter()
        result["out"] = litbake.bake(p, t, ao=64, threads=1)
        result["end"] = time.perf_counter()

    def count_while(running):
        """Runs a Python loop while running() is true; returns the time of every 1000th iteration."""
        n, stamps = 0, []
        while running():
            n += 1
            if n % 1000 == 0:
                stamps.append(time.perf_counter())
        return stamps

    # The loop's speed with nothing else running.
    t0 = time.perf_counter()
    alone = len(count_while(lambda: time.perf_counter() < t0 + 0.2)) * 1000 / (time.perf_counter() - t0)
    # The same loop while a bake runs in a thread (Thread.start itself may
    # wait for the GIL, so only the loop's iterations inside the bake count).
    worker = threading.Thread(target=work)
    worker.start()
    stamps = count_while(worker.is_alive)
    worker.join()
    assert result["out"]["ao"].shape == (200 * 200,)
    seconds = result["end"] - result["start"]
    inside = sum(result["start"] < s < result["end"] for s in stamps) * 1000
    # Were the GIL held for the whole bake, the loop could run inside it only
    # before the call begins (about 1% of its speed alone, measured with the
    # release removed); released, it runs at about its own speed (the bake
    # has one thread).
    assert seconds > 0.1, seconds
    assert inside > 0.1 * alone * seconds, (inside, alone, seconds)


def test_concurrent_bakes_agree():
    # Bakes in several Python threads at once (each releases the GIL) give
    # the same arrays as one after the other.
    m = litbake.load(MESHES / "torus.ply")
    kinds = [{"shading": "flat"}, {"shading": "crease"}, {"normals_from": "area"}, {"ao": 4}]
    alone = [litbake.bake(m["positions"], m["triangles"], m["normals"], scene=SCENES / "shiny.json", **kw)
             for kw in kinds]
    together = [None] * len(kinds)

    def work(i):
        together[i] = litbake.bake(m["positions"], m["triangles"], m["normals"], scene=SCENES / "shiny.json",
                                   **kinds[i])

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(kinds))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(alone, together):
        for key in ("positions", "triangles", "colors", "normals"):
            np.testing.assert_array_equal(a[key], b[key])


def test_scene_environment_lights_the_sky_through_bounces():
    # A plane facing up under an open sky: every gather ray sees the
    # environment, so the colour is the diffuse reflectance times it.
    scene = litbake.Scene({"lights": [], "light_model": {"ambient": [0, 0, 0, 1]},
                           "material": {"ambient": [0, 0, 0, 1], "diffuse": [0.5, 0.25, 1, 1]},
                           "environment": [0.3, 0.6, 0.9]})
    assert scene.to_dict()["environment"] == pytest.approx([0.3, 0.6, 0.9])
    m = litbake.load(MESHES / "plane.ply")
    out = litbake.bake(m["positions"], m["triangles"], m["normals"], scene=scene, bounces=2, bounce_samples=8)
    np.testing.assert_allclose(out["colors"][:, :3], np.tile([0.15, 0.15, 0.9], (len(out["colors"]), 1)), atol=1e-6)
    # The error tools gather too: every point of the plane sees the same sky,
    # so the bake (float colours, not quantized) matches its truth.
    measured = litbake.bake(m["positions"], m["triangles"], m["normals"], scene=scene, bounces=2, bounce_samples=8,
                            measure_error=True, color_type="float")
    assert measured["report"]["error"]["rms"] < 1e-3
