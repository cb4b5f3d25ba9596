"""Blender imports pivot's .glb (docs/exports.md, "Opening the files"), headless.

    blender -b --factory-startup --python-exit-code 1 --python blender_import.py -- GLB FPS OUT.json

OUT.json gets the scene's frame rate and frame range, each action's frame range, and per object
its faces and edges as imported, whether it is animated, and where it is (Blender's z-up world
coordinates, m) at the first and at the last frame of the scene.
"""

import json
import sys

# recipe: begin
import math

import bpy


def import_maneuver(path, fps=24):
    """Imports pivot's .glb and sets the scene's frames over its `maneuver` action."""
    scene = bpy.context.scene
    # Before the import: the importer keys frame = seconds x fps.
    scene.render.fps, scene.render.fps_base = fps, 1.0
    # SMOOTH: the default shading ("NORMALS") needs np.bool, which numpy 1.24 removed.
    bpy.ops.import_scene.gltf(filepath=path, import_shading="SMOOTH")
    ranges = [a.frame_range for a in bpy.data.actions if a.name.startswith("maneuver")]
    end = math.ceil(max(r[1] for r in ranges))
    if end > 1048574:
        raise ValueError(f"{end} frames: past Blender's last frame, import at a lower fps")
    scene.frame_start = math.floor(min(r[0] for r in ranges))
    scene.frame_end = end
# recipe: end


def main(glb, fps, out):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    import_maneuver(glb, fps)
    scene = bpy.context.scene
    frames = (scene.frame_start, scene.frame_end)
    objects = {}
    for o in scene.objects:
        mesh = o.data if o.type == "MESH" else None
        objects[o.name] = {
            "faces": len(mesh.polygons) if mesh else 0,
            "edges": len(mesh.edges) if mesh else 0,
            "animated": bool(o.animation_data and o.animation_data.action),
        }
    for key, frame in zip(("first", "last"), frames):
        scene.frame_set(frame)
        for o in scene.objects:
            objects[o.name][key] = list(o.matrix_world.translation)
    result = {
        "version": bpy.app.version_string,
        "fps": scene.render.fps,
        "frames": frames,
        "actions": {a.name: list(a.frame_range) for a in bpy.data.actions},
        "objects": objects,
    }
    with open(out, "w", encoding="utf-8") as f:
        json.dump(result, f)


if __name__ == "__main__":
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(args) != 3:
        raise SystemExit("usage: blender -b --python blender_import.py -- GLB FPS OUT.json")
    main(args[0], int(args[1]), args[2])
