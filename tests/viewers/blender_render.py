# Blender renders litbake's baked BoxTextured (Cycles on the CPU, the
# importer's own materials) and the pixels are checked against the modulated
# colour, as tests/viewers/three/render.mjs does for three.js:
#   ignore: the bake with --texture ignore: the lit colour alone (0.7 under
#           three/dim.json on the face toward the camera);
#   texture: the input's texture alone (its Image Texture node as emission);
#   keep:   the default bake: srgb(linear(ignore) x linear(texture)) per pixel.
# And 2CylinderEngine baked and rendered: one Blender object per node that
# places a mesh, each with its own mesh and COLOR_0 as a colour attribute, lit
# pixels on screen; and BoxTextured baked with two-sided lighting and no
# viewer (every face written twice): every material imported with
# use_backface_culling, which Blender's viewport (Material Preview,
# Rendered with Eevee) honours and Cycles does not.
#   blender -b --factory-startup --python-exit-code 1 --python blender_render.py -- LITBAKE_CLI MODELS_DIR FILES_DIR
# The bakes are written to FILES_DIR, with the pictures. Exit 0 pass, 1 fail,
# 77 without the Khronos samples.
import json
import math
import os
import shutil
import struct
import subprocess
import sys

import bpy

# Debian 12's Blender 3.4 glTF importer uses numpy.bool, which numpy 1.24
# removed (docs/viewers.md); give it the builtin back.
import numpy
if "bool" not in numpy.__dict__:
    numpy.bool = bool

cli, models, files = sys.argv[sys.argv.index("--") + 1:][:3]
SIZE = 64
box = os.path.join(models, "BoxTextured-glTF-Binary", "BoxTextured.glb")
engine = os.path.join(models, "2CylinderEngine-glTF-Binary", "2CylinderEngine.glb")
for f in (box, engine):
    if not os.path.exists(f):
        print(f"SKIP: no {f}")
        sys.exit(77)
os.makedirs(files, exist_ok=True)
here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "three")
for src, out, scene, opts in ((box, "box-keep.glb", "dim.json", []),
                              (box, "box-ignore.glb", "dim.json", ["--texture", "ignore"]),
                              (box, "box-two-side.glb", "dim-two-side.json", ["--texture", "ignore"]),
                              (engine, "engine.glb", "dim.json", [])):
    subprocess.run([cli, "bake", src, "-o", os.path.join(files, out), "-q", "--scene", os.path.join(here, scene)] + opts,
                   check=True)
shutil.copyfile(box, os.path.join(files, "box-input.glb"))


def import_file(name):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=os.path.join(files, name))


def glb_json(name):
    with open(os.path.join(files, name), "rb") as f:
        data = f.read()
    (length,) = struct.unpack_from("<I", data, 12)  # the JSON chunk's length (GLB header, 12 bytes)
    return json.loads(data[20:20 + length])


def render(name, texture_only=False, frame=False):
    import_file(name)
    if texture_only:
        for mat in bpy.data.materials:
            if not mat.use_nodes:
                continue
            nt = mat.node_tree
            images = [n for n in nt.nodes if n.type == "TEX_IMAGE"]
            out = [n for n in nt.nodes if n.type == "OUTPUT_MATERIAL"][0]
            em = nt.nodes.new("ShaderNodeEmission")
            nt.links.new(images[0].outputs["Color"], em.inputs["Color"])
            nt.links.new(em.outputs["Emission"], out.inputs["Surface"])
    scene = bpy.context.scene
    # glTF's +z (toward the camera in render.mjs) is Blender's -y.
    cam = bpy.data.objects.new("cam", bpy.data.cameras.new("cam"))
    cam.data.type = "ORTHO"
    cam.data.ortho_scale = 2.0
    cam.location = (0.0, -10.0, 0.0)
    if frame:  # framed by the bounding box of every mesh object
        corners = [o.matrix_world @ v.co for o in bpy.data.objects if o.type == "MESH" for v in o.data.vertices]
        lo = [min(c[k] for c in corners) for k in range(3)]
        hi = [max(c[k] for c in corners) for k in range(3)]
        extent = max(hi[k] - lo[k] for k in range(3))
        cam.data.ortho_scale = 1.1 * max(hi[0] - lo[0], hi[2] - lo[2])
        cam.data.clip_end = 10 * extent
        cam.location = (0.5 * (lo[0] + hi[0]), lo[1] - 2 * extent, 0.5 * (lo[2] + hi[2]))
    cam.rotation_euler = (1.5707963267948966, 0.0, 0.0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = 16
    scene.cycles.use_denoising = False
    scene.cycles.pixel_filter_type = "BOX"
    scene.cycles.filter_width = 0.01
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    scene.render.resolution_percentage = 100
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.world = bpy.data.worlds.new("black")
    scene.world.color = (0, 0, 0)
    scene.render.image_settings.file_format = "PNG"
    path = os.path.join(files, name.replace(".glb", "") + ("-texture" if texture_only else "") + "-blender.png")
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    img = bpy.data.images.load(path)
    px = list(img.pixels)  # RGBA floats, rows bottom to top, as stored in the PNG (sRGB)
    return [round(255 * v) for v in px]


def lin(c):
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


def srgb(c):
    return 12.92 * c if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055


keep = render("box-keep.glb")
ignore = render("box-ignore.glb")
texture = render("box-input.glb", texture_only=True)
worst_lit = worst_mod = 0.0
texels = set()
for y in range(20, 44):
    for x in range(20, 44):
        i = 4 * (y * SIZE + x)
        for c in range(3):
            want = 255 * srgb(lin(ignore[i + c] / 255) * lin(texture[i + c] / 255))
            worst_mod = max(worst_mod, abs(keep[i + c] - want))
            worst_lit = max(worst_lit, abs(ignore[i + c] - 255 * 0.7))
        texels.add(tuple(texture[i:i + 3]))
print(f"blender {bpy.app.version_string}: lit colour within {worst_lit:.2f} steps of 0.7, keep within "
      f"{worst_mod:.2f} steps of lit x texel, {len(texels)} distinct texels")
failures = []
# 2 steps: the 8-bit linear COLOR_0 (gltf_unorm8) and the renderers' rounding.
if worst_lit > 2:
    failures.append(f"box-ignore.glb: {worst_lit} steps from 0.7 x 255")
if worst_mod > 2:
    failures.append(f"box-keep.glb: {worst_mod} steps from srgb(linear(lit) x linear(texel))")
if len(texels) < 2:
    failures.append("the texture shows no detail")

doc = glb_json("engine.glb")
placing = sum(1 for n in doc["nodes"] if "mesh" in n)
engine_px = render("engine.glb", frame=True)
objects = [o for o in bpy.data.objects if o.type == "MESH"]
coloured = sum(1 for o in objects if len(o.data.color_attributes) > 0)
lit = sum(1 for i in range(0, len(engine_px), 4) if sum(engine_px[i:i + 3]) > 0)
print(f"engine: {placing} nodes place meshes, {len(objects)} objects, {len({o.data.name for o in objects})} meshes, "
      f"{coloured} with colour attributes, {lit} lit pixels")
if len(objects) != placing or len({o.data.name for o in objects}) != placing:
    failures.append(f"engine.glb: {len(objects)} objects for {placing} placing nodes")
if coloured != len(objects):
    failures.append(f"engine.glb: {len(objects) - coloured} objects without a colour attribute")
if lit <= SIZE * SIZE // 20:
    failures.append(f"engine.glb: {lit} lit pixels")

import_file("box-two-side.glb")
culled = [m.use_backface_culling for m in bpy.data.materials]
print(f"two-sided box: {sum(culled)} of {len(culled)} materials cull back faces")
if not culled or not all(culled):
    failures.append("box-two-side.glb: a material without back-face culling")
for f in failures:
    print("FAIL: " + f)
print(f"blender render: {7 - len(failures)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
