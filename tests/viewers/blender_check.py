# Blender's own importers (PLY, OBJ, glTF) read litbake's outputs and must
# see the faces and colours litbake wrote (tests/viewers/CMakeLists.txt).
#   blender -b --factory-startup --python-exit-code 1 --python blender_check.py -- FILES_DIR
# Exit 0 pass, 1 fail. Colours are read as sRGB (color_srgb, Blender >= 3.4)
# and compared with litbake's display bytes, corner by corner; polygons are
# matched to litbake's triangles by their corner positions, so importers may
# reorder or merge vertices.
import json
import os
import sys

import bpy

# Debian 12's Blender 3.4 glTF importer uses numpy.bool, which Debian 12's
# numpy 1.24 no longer has (removed in numpy 1.24); give it the builtin back.
try:
    import numpy
    if "bool" not in numpy.__dict__:
        numpy.bool = bool
except ImportError:
    pass  # the glTF import below then fails with Blender's own message

files_dir = sys.argv[sys.argv.index("--") + 1]
expected = json.load(open(os.path.join(files_dir, "expected.json")))
failures = []
passed = 0


def check(ok, what):
    global passed
    if ok:
        passed += 1
    else:
        failures.append(what)
        print("FAIL: " + what)


def key(p):
    return tuple(round(c, 4) for c in p)


def import_file(path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    if path.endswith(".ply"):
        bpy.ops.import_mesh.ply(filepath=path)
    elif path.endswith(".obj"):
        # Keep litbake's axes (Blender's default turns Y-up files Z-up).
        bpy.ops.wm.obj_import(filepath=path, forward_axis="Y", up_axis="Z")
    else:
        bpy.ops.import_scene.gltf(filepath=path)
    return [o for o in bpy.context.scene.objects if o.type == "MESH"]


for mesh in expected["meshes"]:
    tris, pos, disp = mesh["triangles"], mesh["positions"], mesh["display_unorm8"]
    by_corners = {}
    for t in range(mesh["faces"]):
        corners = [tris[3 * t + c] for c in range(3)]
        by_corners[frozenset(key(pos[3 * v:3 * v + 3]) for v in corners)] = corners
    for f in mesh["files"]:
        name, path = f["name"], os.path.join(files_dir, f["name"])
        objs = import_file(path)
        check(len(objs) == 1, f"{name}: {len(objs)} mesh objects")
        if not objs:
            continue
        obj = objs[0]
        me = obj.data
        attrs = list(me.color_attributes)
        check(len(attrs) >= 1, f"{name}: no colour attribute")
        check(len(me.polygons) == mesh["faces"], f"{name}: {len(me.polygons)} faces, litbake wrote {mesh['faces']}")
        if not attrs:
            continue
        attr = attrs[0]
        gltf = name.endswith((".glb", ".gltf"))
        worst, unmatched = 0, 0
        for poly in me.polygons:
            ps = []
            for li in poly.loop_indices:
                co = obj.matrix_world @ me.vertices[me.loops[li].vertex_index].co
                # Blender's glTF importer turns glTF's +Y up into +Z up: (x, y, z) -> (x, -z, y).
                ps.append(key((co.x, co.z, -co.y) if gltf else (co.x, co.y, co.z)))
            corners = by_corners.get(frozenset(ps))
            if corners is None:
                unmatched += 1
                continue
            for li, p in zip(poly.loop_indices, ps):
                v = next(c for c in corners if key(pos[3 * c:3 * c + 3]) == p)
                if attr.domain == "CORNER":
                    value = attr.data[li].color_srgb
                else:
                    value = attr.data[me.loops[li].vertex_index].color_srgb
                for k in range(3):
                    worst = max(worst, abs(round(255 * value[k]) - disp[3 * v + k]))
        tol = {"display_unorm8": 0, "linear_unorm8": 6, "linear_float": 1}[f["colors"]]
        check(unmatched == 0, f"{name}: {unmatched} polygons do not match litbake's triangles")
        check(worst <= tol, f"{name}: displayed bytes differ by {worst} (allowed {tol})")
        print(f"blender {bpy.app.version_string} {name}: {len(me.polygons)} faces, {len(me.vertices)} vertices, "
              f"attribute {attr.name} {attr.data_type} {attr.domain}, sRGB bytes within {worst}")

print(f"blender: {passed} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
