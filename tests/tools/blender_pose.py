# Imports one .glb or .bvh into Blender as an animator does (File > Import), plays it, and writes
# what Blender puts where, so that the export tests can compare it with the exported clip:
#   blender -b --factory-startup --python blender_pose.py -- FILE FPS OUT.json
# OUT.json: {"armatures", "bones", "meshes": [{"name", "armature"}], "frames": [{"frame",
# "joints": {name: [x, y, z]}, "mesh_gap": {name: metres}, "skin_error": metres}]}: at every
# frame of the action (the scene at FPS, so frame k is the file's key k) the head of every pose
# bone in world space, turned back from Blender's Z-up to the file's Y-up (x, z, -y); for a
# skinned mesh, how far each joint is from the nearest vertex of the deformed mesh (the bone mesh
# has a vertex on every joint it draws), the largest distance of a deformed vertex from where
# its vertex group's bone carries its rest position (0 when every vertex moves rigidly with the
# bone it is bound to), and "apexes" / "apex_error": how many vertices lie on a joint at rest and
# how far the farthest of them is from that joint now (a bone bound to the wrong joint moves its
# head or tip off its joint). Exit 1 when the import fails.
#
# Two workarounds for Debian 12's Blender 3.4.1 (not for our files): its glTF importer's default
# shading mode calls numpy's np.bool, which Debian's numpy 1.24 removed, so meshes are imported
# with import_shading="FLAT" (the bone mesh is flat-shaded anyway); its BVH importer opens the
# file with mode "rU", which Python 3.11 removed, so open() is given "r" for it.
import builtins
import json
import sys

import bpy

argv = sys.argv[sys.argv.index("--") + 1:]
path, fps, out = argv[0], float(argv[1]), argv[2]

_open = builtins.open


def open_without_u(file, mode="r", *args, **kwargs):
    return _open(file, mode.replace("U", ""), *args, **kwargs)


builtins.open = open_without_u

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.fps = int(round(fps))
scene.render.fps_base = round(fps) / fps
try:
    if path.lower().endswith(".glb"):
        result = bpy.ops.import_scene.gltf(filepath=path, import_shading="FLAT")
    else:
        result = bpy.ops.import_anim.bvh(filepath=path, global_scale=1.0, frame_start=0,
                                         use_fps_scale=False, update_scene_fps=False,
                                         update_scene_duration=True, rotate_mode="NATIVE",
                                         axis_forward="-Z", axis_up="Y")
except RuntimeError as e:
    print(f"blender_pose: Blender could not import {path}: {e}", file=sys.stderr)
    sys.exit(1)
if result != {"FINISHED"}:
    print(f"blender_pose: Blender could not import {path}: {result}", file=sys.stderr)
    sys.exit(1)

armatures = [o for o in bpy.data.objects if o.type == "ARMATURE"]
meshes = [o for o in bpy.data.objects if o.type == "MESH"]
report = {"armatures": len(armatures), "bones": 0, "meshes": [], "frames": []}
if armatures:
    armature = armatures[0]
    report["bones"] = len(armature.pose.bones)
    for m in meshes:
        targets = [md.object.name for md in m.modifiers if md.type == "ARMATURE" and md.object]
        report["meshes"].append({"name": m.name, "armature": targets[0] if targets else None})
    first, last = (int(round(f)) for f in armature.animation_data.action.frame_range)
    for frame in range(first, last + 1):
        scene.frame_set(frame)
        joints = {}
        for bone in armature.pose.bones:
            p = armature.matrix_world @ bone.head
            joints[bone.name] = [p.x, p.z, -p.y]
        gaps = {}
        skin_error = 0.0
        graph = bpy.context.evaluated_depsgraph_get()
        to_armature = armature.matrix_world.inverted()
        rest_heads = [(b.name, armature.matrix_world @ b.bone.head_local)
                      for b in armature.pose.bones]
        apexes, apex_error = 0, 0.0
        for m in meshes:
            evaluated = m.evaluated_get(graph)
            mesh = evaluated.to_mesh()
            vertices = [evaluated.matrix_world @ v.co for v in mesh.vertices]
            groups = {g.index: g.name for g in m.vertex_groups}
            for rest, moved in zip(m.data.vertices, vertices):
                bound = [g for g in rest.groups if g.weight > 0]
                if len(bound) != 1:  # the bone mesh binds each vertex to one joint, wholly
                    skin_error = 1e9
                    continue
                bone = armature.pose.bones[groups[bound[0].group]]
                carry = bone.matrix @ bone.bone.matrix_local.inverted()
                expected = armature.matrix_world @ carry @ to_armature @ m.matrix_world @ rest.co
                skin_error = max(skin_error, (moved - expected).length)
                at_rest = m.matrix_world @ rest.co
                for name, head in rest_heads:
                    if (at_rest - head).length < 1e-5:
                        apexes += 1
                        posed = armature.matrix_world @ armature.pose.bones[name].head
                        apex_error = max(apex_error, (moved - posed).length)
                        break
            for bone in armature.pose.bones:
                head = armature.matrix_world @ bone.head
                gap = min((v - head).length for v in vertices)
                gaps[bone.name] = min(gap, gaps.get(bone.name, gap))
            evaluated.to_mesh_clear()
        report["frames"].append({"frame": frame, "joints": joints, "mesh_gap": gaps,
                                 "skin_error": skin_error if meshes else None,
                                 "apexes": apexes, "apex_error": apex_error})
with _open(out, "w") as f:
    json.dump(report, f)
