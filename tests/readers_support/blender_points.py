# Imports a .glb/.gltf (bpy.ops.import_scene.gltf) or a .bvh (bpy.ops.import_anim.bvh) into
# Blender, plays its animation and writes the world position of every bone head and of every
# other imported object at the given times as JSON: {"armatures": {"armature": {"bone":
# [[x, y, z], ...]}}, "objects": {"name": [[x, y, z], ...]}} in the file's axes (+Y up:
# Blender's (x, y, z) is written (x, z, -y)).
# Usage: blender -b --factory-startup --python-exit-code 1 --python blender_points.py -- \
#        FILE TIMES.json FPS OUT.json
# A glTF's times become frames at the scene's rate (FPS); a BVH's frame k is frame 1 + k.
import json
import math
import sys

import bpy
import numpy

# Debian's Blender 3.4 glTF importer still says `numpy.bool`, which NumPy 1.24 removed.
if "bool" not in numpy.__dict__:
    numpy.bool = bool

args = sys.argv[sys.argv.index("--") + 1:]
path, times_path, fps, out = args[0], args[1], float(args[2]), args[3]
with open(times_path) as f:
    times = json.load(f)

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
# A whole rate in fps, a fractional one through fps_base.
scene.render.fps = max(1, round(fps))
scene.render.fps_base = scene.render.fps / fps
bvh = path.lower().endswith(".bvh")
if bvh:
    # Debian's Blender 3.4 BVH importer opens the file with mode 'rU', which Python 3.11
    # refuses: its module gets an `open` that drops the `U`.
    import builtins
    import io_anim_bvh.import_bvh as import_bvh

    import_bvh.open = lambda p, mode="r", *a, **k: builtins.open(p, mode.replace("U", ""), *a, **k)
    bpy.ops.import_anim.bvh(filepath=path, frame_start=1, use_fps_scale=False,
                            update_scene_fps=False, update_scene_duration=True)
else:
    bpy.ops.import_scene.gltf(filepath=path)

armatures = [o for o in scene.objects if o.type == "ARMATURE"]
actions = list(bpy.data.actions)
if actions:
    for o in scene.objects:
        if o.animation_data is not None and o.animation_data.action is None:
            o.animation_data.action = actions[0]
    start = 1.0 if bvh else actions[0].frame_range[0]
else:
    start = 0.0


def frame_of(t):
    # BVH: one frame per file frame; glTF: seconds at the scene's rate, from the first key.
    # Blender 3.4's glTF importer turns seconds into frames by `scene.render.fps` alone,
    # without `fps_base`: at 29.97 fps (30 / 1.001) a key at t s lands on frame 30 t, and
    # plays 0.1 % late; the file's time t is read where the importer put it.
    return start + (t - times[0]) * (fps if bvh else scene.render.fps)


# Bones by armature (bone names are unique within one), other objects by name.
where = {("bone", arm.name, bone.name): (lambda arm=arm, bone=bone: arm.matrix_world @ bone.head)
         for arm in armatures for bone in arm.pose.bones}
where.update({("object", None, obj.name): (lambda obj=obj: obj.matrix_world.translation)
              for obj in scene.objects if obj.type != "ARMATURE"})

bones = {a.name: {b.name: [] for b in a.pose.bones} for a in armatures}
objects = {k[2]: [] for k in where if k[0] == "object"}
for t in times:
    f = frame_of(t)
    whole = math.floor(f + 1e-9)
    scene.frame_set(int(whole), subframe=max(0.0, f - whole))
    for (kind, arm, name), at in where.items():
        p = at()
        (bones[arm][name] if kind == "bone" else objects[name]).append([p.x, p.z, -p.y])
with open(out, "w") as f:
    json.dump({"armatures": bones, "objects": objects}, f)
