# bench/bench_bounces_cycles.py: Blender's Cycles bake of a mesh's vertex
# colours (diffuse: direct + indirect + colour, 2 diffuse bounces, no
# adaptive sampling) under a 0.47 x 0.38 rectangle light where the Cornell
# box's is, for bench/bench_bounces.py. Run by Blender:
#   blender -b -P bench_bounces_cycles.py -- MESH.obj SAMPLES THREADS SEED OUT.txt
# It prints the bake operator's wall time and writes R G B per vertex.
import bpy, sys, time, math
argv = sys.argv[sys.argv.index("--") + 1:]
path, samples, threads, seed, out = argv[0], int(argv[1]), int(argv[2]), int(argv[3]), argv[4]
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
print('BAKE_RESULT', bpy.ops.object.bake(type='DIFFUSE', pass_filter={'DIRECT', 'INDIRECT', 'COLOR'}, target='VERTEX_COLORS'))
t = time.time() - t0
print("CYCLES_BAKE vertices %d samples %d threads %d seconds %.3f" % (len(me.vertices), samples, threads, t))

with open(out, "w") as f:
    for d in attr.data:
        f.write("%.7g %.7g %.7g\n" % tuple(d.color[:3]))
