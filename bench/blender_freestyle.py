"""Runs inside Blender's Python (`bpy`, PyPI `bpy==5.2.3` on Python 3.13), started by
bench/peer_blender.py: renders Freestyle lines of the meshes and cameras of a job file.

    python3.13 bench/blender_freestyle.py JOB.npz OUTDIR

Per job: the welded mesh in world space, the camera (view matrix, vertical field of
view, near, far), the image size. Freestyle draws silhouettes, borders, creases at
the job's angle and the external contour, visible lines only, 2 px black, over a
holdout material on a transparent film (Cycles, 1 sample): the lines alone in alpha.
Prints one JSON line per job with the seconds its render took (warm, process kept)."""
import json
import math
import sys
import time

import bpy
import numpy as np
from mathutils import Matrix


def setup(size):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    r = scene.render
    r.engine = "CYCLES"
    scene.cycles.samples = 1
    scene.cycles.device = "CPU"
    scene.cycles.use_denoising = False
    scene.cycles.max_bounces = 0
    r.resolution_x = r.resolution_y = size
    r.resolution_percentage = 100
    r.film_transparent = True
    r.use_freestyle = True
    r.line_thickness_mode = "ABSOLUTE"
    r.line_thickness = 1.0
    r.image_settings.file_format = "PNG"
    r.image_settings.color_mode = "RGBA"
    vl = scene.view_layers[0]
    fs = vl.freestyle_settings
    ls = fs.linesets[0] if len(fs.linesets) else fs.linesets.new("lines")
    ls.select_by_visibility = True
    ls.visibility = "VISIBLE"
    ls.select_by_edge_types = True
    for name in ("select_silhouette", "select_border", "select_crease", "select_external_contour"):
        setattr(ls, name, True)
    for name in ("select_contour", "select_suggestive_contour", "select_ridge_valley", "select_material_boundary",
                 "select_edge_mark"):
        setattr(ls, name, False)
    if ls.linestyle is None:
        ls.linestyle = bpy.data.linestyles.new("ink")
    ls.linestyle.color = (0, 0, 0)
    ls.linestyle.thickness = 2.0
    holdout = bpy.data.materials.new("holdout")
    holdout.use_nodes = True
    nt = holdout.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    nt.links.new(nt.nodes.new("ShaderNodeHoldout").outputs[0], out.inputs[0])
    cam = bpy.data.cameras.new("cam")
    cam_obj = bpy.data.objects.new("cam", cam)
    scene.collection.objects.link(cam_obj)
    scene.camera = cam_obj
    return scene, fs, holdout, cam_obj


def main():
    job = np.load(sys.argv[1], allow_pickle=False)
    out_dir = sys.argv[2]
    size = int(job["size"])
    scene, fs, holdout, cam_obj = setup(size)
    obj = None
    for i in range(int(job["count"])):
        key = f"{i}_"
        pos, faces = job[key + "positions"], job[key + "faces"]
        if obj is not None:
            bpy.data.objects.remove(obj)
        me = bpy.data.meshes.new(f"m{i}")
        me.from_pydata(pos.tolist(), [], faces.tolist())
        me.materials.append(holdout)
        obj = bpy.data.objects.new(f"m{i}", me)
        scene.collection.objects.link(obj)
        fs.crease_angle = math.radians(float(job[key + "crease"]))
        view = job[key + "view"]
        cam_obj.matrix_world = Matrix(np.linalg.inv(view).tolist())
        cam = cam_obj.data
        cam.sensor_fit = "VERTICAL"
        cam.angle_y = float(job[key + "fovy"])
        cam.clip_start, cam.clip_end = float(job[key + "near"]), float(job[key + "far"])
        cam.shift_x, cam.shift_y = float(job[key + "shift"][0]), float(job[key + "shift"][1])
        scene.render.filepath = f"{out_dir}/{i}.png"
        t = time.perf_counter()
        bpy.ops.render.render(write_still=True)
        print(json.dumps({"job": i, "seconds": time.perf_counter() - t}), flush=True)


main()
