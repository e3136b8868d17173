# bench/bench_bounces_cycles.py: Blender's Cycles bake of a mesh's vertex
# colours (diffuse: direct + indirect + colour, 2 diffuse bounces, no
# adaptive sampling) under a 0.47 x 0.38 rectangle light where the Cornell
# box's is, for bench/bench_bounces.py. Run by Blender:
#   blender -b -P bench_bounces_cycles.py -- MESH.obj SAMPLES THREADS SEED OUT.txt [point X Y Z WATTS [direct]]
# With `point`, for bench/bench_bounces_compare.py: a point light of WATTS
# at (X, Y, Z) with no radius (hard shadows) instead, every material a
# Lambertian Diffuse BSDF of the imported base colour (no emission, no
# specular lobe), no sample clamping, and with `direct` the direct light alone.
# It prints the bake operator's wall time and writes R G B per vertex.
import bpy, sys, time, math
argv = sys.argv[sys.argv.index("--") + 1:]
path, samples, threads, seed, out = argv[0], int(argv[1]), int(argv[2]), int(argv[3]), argv[4]
point = argv[5:6] == ["point"]
direct_only = point and argv[10:11] == ["direct"]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.wm.obj_import(filepath=path, forward_axis='Y', up_axis='Z')
obj = bpy.context.selected_objects[0]
bpy.context.view_layer.objects.active = obj
s = bpy.context.scene
s.render.engine = 'CYCLES'
s.cycles.device = 'CPU'
s.cycles.samples = samples
s.cycles.use_adaptive_sampling = False
s.cycles.seed = seed
s.cycles.max_bounces = 2
s.cycles.diffuse_bounces = 2
s.cycles.glossy_bounces = 0
s.cycles.transmission_bounces = 0
s.render.threads_mode = 'FIXED'
s.render.threads = threads
if point:
    # No clamping of samples (Cycles clamps indirect samples at 10 by default,
    # which the ceiling beside a point light exceeds) and no light threshold:
    # the unbiased estimate.
    s.cycles.sample_clamp_direct = 0.0
    s.cycles.sample_clamp_indirect = 0.0
    s.cycles.light_sampling_threshold = 0.0
    light = bpy.data.lights.new("point", 'POINT')
    light.shadow_soft_size = 0.0
    light.energy = float(argv[9])
    lo = bpy.data.objects.new("point", light)
    lo.location = tuple(float(x) for x in argv[6:9])
    for mat in obj.data.materials:
        nodes = mat.node_tree.nodes
        base = next(n for n in nodes if n.type == 'BSDF_PRINCIPLED').inputs["Base Color"].default_value[:]
        nodes.clear()
        bsdf = nodes.new('ShaderNodeBsdfDiffuse')
        bsdf.inputs["Color"].default_value = base
        bsdf.inputs["Roughness"].default_value = 0.0
        mat.node_tree.links.new(bsdf.outputs["BSDF"], nodes.new('ShaderNodeOutputMaterial').inputs["Surface"])
else:
    light = bpy.data.lights.new("area", 'AREA')
    light.shape = 'RECTANGLE'
    light.size, light.size_y = 0.47, 0.38
    light.energy = 20.0
    lo = bpy.data.objects.new("area", light)
    lo.location = (0.0, 1.97, -0.03)
    lo.rotation_euler = (-math.pi / 2, 0.0, 0.0)
s.collection.objects.link(lo)
me = obj.data
attr = me.color_attributes.new("bake", 'FLOAT_COLOR', 'POINT')
me.color_attributes.active_color = attr
t0 = time.time()
s.render.bake.target = 'VERTEX_COLORS'
obj.select_set(True)
print('BAKE_RESULT', bpy.ops.object.bake(type='DIFFUSE', pass_filter={'DIRECT', 'COLOR'} if direct_only else {'DIRECT', 'INDIRECT', 'COLOR'},
                                          target='VERTEX_COLORS'))
t = time.time() - t0
print("CYCLES_BAKE vertices %d samples %d threads %d seconds %.3f" % (len(me.vertices), samples, threads, t))

with open(out, "w") as f:
    for v, d in zip(me.vertices, attr.data):
        f.write(("%.7g %.7g %.7g " % tuple(v.co) if point else "") + "%.7g %.7g %.7g\n" % tuple(d.color[:3]))
