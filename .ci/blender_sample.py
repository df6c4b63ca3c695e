# Imports a .glb into Blender (bpy.ops.import_scene.gltf), plays its animation and writes the
# world positions of named joints and effectors at a fixed rate as JSON:
# {"times": [s...], "points": {"name": [[x, y, z], ...]}} in glTF's axes (+Y up, metres).
# A joint is a pose bone of the imported armature (its head); an effector is whatever the
# importer made of its node: a bone too, or an object parented to one.
# Usage: blender -b --python-exit-code 1 --python .ci/blender_sample.py -- FILE.glb FPS NAMES OUT.json
import json
import sys

import bpy
import numpy

# Debian's Blender 3.4 glTF importer still says `numpy.bool`, which NumPy 1.24 removed.
if "bool" not in numpy.__dict__:
    numpy.bool = bool

args = sys.argv[sys.argv.index("--") + 1:]
path, fps, names, out = args[0], int(args[1]), args[2].split(","), args[3]

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
# The importer turns glTF seconds into frames at the scene's rate: one frame per sample.
scene.render.fps = fps
scene.render.fps_base = 1.0
bpy.ops.import_scene.gltf(filepath=path)

armatures = [o for o in scene.objects if o.type == "ARMATURE"]
actions = list(bpy.data.actions)
if not armatures or not actions:
    raise SystemExit(f"{path}: no armature or no animation after import")
start, end = actions[0].frame_range
for o in scene.objects:
    if o.animation_data is not None and o.animation_data.action is None:
        o.animation_data.action = actions[0]


def locate(name):
    for arm in armatures:
        bone = arm.pose.bones.get(name)
        if bone is not None:
            return lambda arm=arm, bone=bone: arm.matrix_world @ bone.head
    obj = scene.objects.get(name)
    if obj is not None:
        return lambda obj=obj: obj.matrix_world.translation
    raise SystemExit(f"{path}: no bone or object named {name}")


where = {n: locate(n) for n in names}
times, points = [], {n: [] for n in names}
for frame in range(int(round(start)), int(round(end)) + 1):
    scene.frame_set(frame)
    times.append((frame - start) / fps)
    for n, at in where.items():
        p = at()
        # Blender is +Z up: glTF (x, y, z) is Blender (x, -z, y).
        points[n].append([p.x, p.z, -p.y])
with open(out, "w") as f:
    json.dump({"times": times, "points": points}, f)
