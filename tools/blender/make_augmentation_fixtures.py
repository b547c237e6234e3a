"""Renders the augmentation ground truth with Blender Cycles (issue 11, "Against Cycles ground truth").

The radiometry room of make_radiometry_room.py (imported from it: the same mesh, materials,
emitters and render settings), seen from its first probe (0, 0, 1.3) as an equirectangular
panorama, with a virtual object added, and without one, at the same resolution, samples and seed,
so that the difference images isolate the object and its shadow with correlated noise.
Outputs, in --out:
  empty.exr          the room alone (the unaugmented probe at this size and sample count)
  sphere.exr         the room with a diffuse sphere standing on the floor
  armchair.exr       the room with the armchair (an OBJ, made purely diffuse) on the floor
  sphere_mask.exr    per pixel, the fraction of its lat-long cell in which the object is the
  armchair_mask.exr  first surface a camera ray meets (all three channels equal)
  sphere_regions.png   8-bit grey per pixel: 255 object (mask 1), 192 object edge (0 < mask < 1),
  armchair_regions.png 128 shadow (the suggested threshold below), 0 rest
  truth.json         every parameter (objects in PlacedObject terms, render settings, times,
                     Blender version) and the read-back checks

Every panorama is directly a Relume lat-long map (reconstruct/probe/latlong.h) taken at the
probe: the probe frame is the world frame (make_radiometry_room.py, tools/blender/README.md).
Needs numpy in Blender's Python (Debian: python3-numpy).

Run headless (about 35 minutes at the default samples on 2 idle-ish cores):
  nice -n 19 blender -b --factory-startup -P tools/blender/make_augmentation_fixtures.py -- \\
      --out tests/fixtures/blender/augment [--samples 1024] [--scale 1.0] [--threads 2] \\
      [--armchair samples/furniture/armchair2/armchair2.obj] [--only NAME...] \\
      [--reuse-renders] [--preview-dir /tmp/augment-previews]
"""

import argparse
import hashlib
import json
import math
import os
import struct
import sys
import time
import zlib

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_radiometry_room as room  # noqa: E402  (its main() runs only as a script)

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PROBE_NAME, PROBE, PROBE_SIZE, _ = room.PROBES[0]
SIZE = (512, 256)  # at --scale 1
ROOM_PROBE_EXR = os.path.join(REPO, "tests", "fixtures", "blender", "radiometry_room",
                              "probe.exr")
ARMCHAIR_DEFAULT = os.path.join("samples", "furniture", "armchair2", "armchair2.obj")
ARMCHAIR_FALLBACK = "/work/shared/data/models/armchair2/armchair2.obj"

# The objects, in reconstruct/scene/augmentation.h terms: the object's own frame (metres, Z up,
# origin at the centre of the bottom face of its bounding box) goes to the world by
# translate(position_m) * rotateZ(yaw_deg, positive turns +X towards +Y) * scale.
SPHERE = {
    "name": "sphere", "kind": "sphere", "radius_m": 0.25, "albedo": (0.6, 0.6, 0.6),
    # Between lamp_a (centre (-1.1, 0.8, 2.7)) and the probe: its shadow from lamp_a falls on
    # the floor on the probe's side of the sphere, where the probe sees it.
    "position_m": (-0.55, 0.45, 0.0), "yaw_deg": 0.0, "scale": 1.0,
}
ARMCHAIR = {
    "name": "armchair", "kind": "file", "albedo": (0.75, 0.73, 0.70),
    "import": {"metres_per_unit": 0.01, "up": "Y"},
    # Its front faces object -Y (the file's +Z); yaw 35 turns it towards the probe, three
    # quarters on. lamp_a is above its back, lamp_b and the window in front of it.
    "position_m": (-0.75, 0.75, 0.0), "yaw_deg": 35.0, "scale": 1.0,
}
MASK_SAMPLES = 256
# Suggested shadow threshold (see shadow_regions and tools/blender/README.md).
SHADOW_BLUR_PX = 2          # box blur of (2 b + 1)^2 pixels before thresholding
SHADOW_SIGMAS = 4.0         # ... over this many standard deviations of the blurred noise
SHADOW_MIN_RELATIVE = 0.02  # ... and at least this relative darkening
SHADOW_MIN_PIXELS = 25      # connected pieces smaller than this are noise, left out


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--samples", type=int, default=1024, help="samples per pixel, all renders")
    p.add_argument("--mask-samples", type=int, default=MASK_SAMPLES)
    p.add_argument("--scale", type=float, default=1.0, help="resolution scale (quick trials)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--armchair", default=None,
                   help="the armchair OBJ (default %s, else %s)" % (ARMCHAIR_DEFAULT,
                                                                  ARMCHAIR_FALLBACK))
    p.add_argument("--only", nargs="*", default=None,
                   help="render only these of empty, sphere, armchair; keep the others from "
                        "--out, with their times from its truth.json")
    p.add_argument("--reuse-renders", action="store_true",
                   help="render nothing: recompute masks' regions, checks and truth.json")
    p.add_argument("--preview-dir", default=None,
                   help="also write tone-mapped PNGs of each render and of the differences")
    p.add_argument("--seed", type=int, default=room.SEED,
                   help="Cycles seed (default make_radiometry_room.py's; another one only to "
                        "measure the noise)")
    p.add_argument("--sphere-position", type=float, nargs=3, default=None)
    p.add_argument("--armchair-position", type=float, nargs=3, default=None)
    p.add_argument("--armchair-yaw", type=float, default=None)
    return p.parse_args(argv)


def armchair_path(arg):
    if arg:
        return os.path.abspath(arg)
    for p in (os.path.join(REPO, ARMCHAIR_DEFAULT), ARMCHAIR_FALLBACK):
        if os.path.exists(p):
            return p
    raise SystemExit("no armchair OBJ: pass --armchair PATH")


# --- Objects -----------------------------------------------------------------------------------

def world_from_object(obj):
    """reconstruct/scene/augmentation.h PlacedObject::worldFromObject as a function."""
    c, s = math.cos(math.radians(obj["yaw_deg"])), math.sin(math.radians(obj["yaw_deg"]))
    k = obj["scale"]
    px, py, pz = obj["position_m"]

    def f(p):
        x, y, z = p[0] * k, p[1] * k, p[2] * k
        return (px + c * x - s * y, py + s * x + c * y, pz + z)
    return f


def read_obj(path, metres_per_unit, up):
    """OBJ positions and polygons (v and f only; this model has no vt, vn), in the object frame
    of reconstruct/model/object_mesh.h: file units times metres_per_unit, Y up mapped by
    (x, y, z) -> (x, -z, y) (a rotation: windings keep their sense), then translated so the
    centre of the bounding box's bottom face is the origin."""
    verts, faces, file_verts = [], [], []
    with open(path) as f:
        for line in f:
            s = line.split()
            if not s:
                continue
            if s[0] == "v":
                file_verts.append(tuple(float(t) for t in s[1:4]))
                x, y, z = (c * metres_per_unit for c in file_verts[-1])
                verts.append((x, -z, y) if up == "Y" else (x, y, z))
            elif s[0] == "f":
                idx = [int(t.split("/")[0]) for t in s[1:]]
                faces.append([i - 1 if i > 0 else len(verts) + i for i in idx])
    lo = [min(v[i] for v in verts) for i in range(3)]
    hi = [max(v[i] for v in verts) for i in range(3)]
    origin = (0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), lo[2])
    verts = [tuple(v[i] - origin[i] for i in range(3)) for v in verts]
    info = {"vertices": len(verts), "faces": len(faces),
            "faces_by_corners": {str(n): sum(1 for f in faces if len(f) == n)
                                 for n in sorted({len(f) for f in faces})},
            "file_bounds_min": [min(v[i] for v in file_verts) for i in range(3)],
            "file_bounds_max": [max(v[i] for v in file_verts) for i in range(3)],
            "object_bounds_min_m": [round(lo[i] - origin[i], 6) for i in range(3)],
            "object_bounds_max_m": [round(hi[i] - origin[i], 6) for i in range(3)],
            "object_origin_before_recentring_m": [round(o, 8) for o in origin]}
    info.update(quad_warp(verts, faces))
    with open(path, "rb") as f:
        info["obj_sha256"] = hashlib.sha256(f.read()).hexdigest()
    return verts, faces, info


def quad_warp(verts, faces):
    """How far the quads are from planar: the distance between their two diagonals (0 for a
    planar quad), which bounds how much the choice of diagonal (Blender's triangulation
    against Relume's) moves the surface."""
    warps = []
    for f in faces:
        if len(f) != 4:
            continue
        a, b, c, d = (verts[i] for i in f)
        n = room.cross(room.sub(c, a), room.sub(d, b))
        ln = math.sqrt(room.dot(n, n))
        warps.append(abs(room.dot(n, room.sub(b, a))) / ln if ln > 0 else 0.0)
    warps.sort()
    return {"quad_warp_m": {"median": round(warps[len(warps) // 2], 6),
                            "p99": round(warps[int(0.99 * (len(warps) - 1))], 6),
                            "max": round(warps[-1], 6)}}


def diffuse_material(name, albedo):
    return room.make_material(name, albedo, None, 0.0)


def add_sphere(obj):
    """An analytic sphere: a one-point point cloud from geometry nodes, which Cycles renders as a
    true sphere (no tessellation), as make_probe_fixtures.py's mirror ball."""
    mat = diffuse_material("sphere", obj["albedo"])
    mesh = bpy.data.meshes.new(obj["name"])
    o = bpy.data.objects.new(obj["name"], mesh)
    bpy.context.scene.collection.objects.link(o)
    r = obj["radius_m"] * obj["scale"]
    o.location = world_from_object(obj)((0.0, 0.0, obj["radius_m"]))
    ng = bpy.data.node_groups.new(obj["name"] + "_points", "GeometryNodeTree")
    ng.outputs.new("NodeSocketGeometry", "Geometry")
    points = ng.nodes.new("GeometryNodePoints")
    points.inputs["Count"].default_value = 1
    points.inputs["Position"].default_value = (0.0, 0.0, 0.0)
    points.inputs["Radius"].default_value = r
    set_mat = ng.nodes.new("GeometryNodeSetMaterial")
    set_mat.inputs["Material"].default_value = mat
    out = ng.nodes.new("NodeGroupOutput")
    ng.links.new(points.outputs["Geometry"], set_mat.inputs["Geometry"])
    ng.links.new(set_mat.outputs["Geometry"], out.inputs[0])
    o.modifiers.new("points", "NODES").node_group = ng

    def set_material(m):
        set_mat.inputs["Material"].default_value = m
    return o, set_material, mat, {"centre_m": [round(x, 6) for x in o.location],
                                  "radius_m": r}


def add_armchair(obj, path):
    verts, faces, info = read_obj(path, obj["import"]["metres_per_unit"], obj["import"]["up"])
    f = world_from_object(obj)
    world = [f(v) for v in verts]
    mesh = bpy.data.meshes.new(obj["name"])
    mesh.from_pydata(world, [], [tuple(x) for x in faces])
    mesh.polygons.foreach_set("use_smooth", [True] * len(faces))  # the file's "s 1"
    mat = diffuse_material("armchair", obj["albedo"])
    mesh.materials.append(mat)
    mesh.update()
    assert len(mesh.polygons) == len(faces)
    o = bpy.data.objects.new(obj["name"], mesh)
    bpy.context.scene.collection.objects.link(o)
    lo = [min(v[i] for v in world) for i in range(3)]
    hi = [max(v[i] for v in world) for i in range(3)]
    info["world_bounds_min_m"] = [round(x, 5) for x in lo]
    info["world_bounds_max_m"] = [round(x, 5) for x in hi]
    info["world_bottom_centre_m"] = [round(x, 6) for x in f((0.0, 0.0, 0.0))]
    info["world_bbox_centre_m"] = [round(x, 6) for x in f(
        tuple(0.5 * (a + b) for a, b in zip(info["object_bounds_min_m"],
                                            info["object_bounds_max_m"])))]
    info["clearance_m"] = clearance(world)

    def set_material(m):
        mesh.materials[0] = m
    return o, set_material, mat, info


def clearance(world):
    """Nearest distance from the object's vertices to each wall and how far it keeps out of each
    box (positive: outside), so the placement is seen not to cut the room."""
    out = {"wall_x0": min(v[0] for v in world) - room.ROOM_X[0],
           "wall_x1": room.ROOM_X[1] - max(v[0] for v in world),
           "wall_y0": min(v[1] for v in world) - room.ROOM_Y[0],
           "wall_y1": room.ROOM_Y[1] - max(v[1] for v in world),
           "ceiling": room.ROOM_HEIGHT - max(v[2] for v in world),
           "floor_min_z": min(v[2] for v in world)}
    for name, lo, hi, _, _, _ in room.BOXES:
        # The object's vertices against the box: the largest separating gap along an axis
        # between the two bounding boxes would be too coarse for a chair next to a box, so
        # per vertex the distance outside the box, minimised.
        d = min(max(lo[0] - v[0], v[0] - hi[0], lo[1] - v[1], v[1] - hi[1], lo[2] - v[2],
                    v[2] - hi[2]) for v in world)
        out[name] = d
    for k, v in out.items():
        out[k] = round(v, 4)
    assert min(v for k, v in out.items() if k != "floor_min_z") > 0, out
    return out


# --- Rendering ---------------------------------------------------------------------------------

def emission_material(name, value):
    return room.make_material(name, (0, 0, 0), (value, value, value), 1.0)


class MaskMode:
    """Object coverage: the room's materials black, the object's emission 1, no bounces, so each
    pixel is the fraction of its cell (box filter, 1 px) whose camera rays meet the object
    first. The room still occludes the object (it is black, not invisible)."""

    def __init__(self, room_obj, set_object_material, samples):
        self.room_obj, self.set_object_material, self.samples = room_obj, set_object_material, samples

    def __enter__(self):
        scene = bpy.context.scene
        cy = scene.cycles
        self.saved = {"samples": cy.samples, "max_bounces": cy.max_bounces,
                      "diffuse_bounces": cy.diffuse_bounces,
                      "transparent_max_bounces": cy.transparent_max_bounces,
                      "exr_codec": scene.render.image_settings.exr_codec,
                      "materials": list(self.room_obj.data.materials)}
        black = emission_material("mask_black", 0.0)
        for i in range(len(self.room_obj.data.materials)):
            self.room_obj.data.materials[i] = black
        self.white = emission_material("mask_white", 1.0)
        self.set_object_material(self.white)
        cy.samples = self.samples
        cy.max_bounces = cy.diffuse_bounces = cy.transparent_max_bounces = 0
        scene.render.image_settings.exr_codec = "ZIP"
        return self

    def __exit__(self, *exc):
        scene = bpy.context.scene
        cy = scene.cycles
        for i, m in enumerate(self.saved["materials"]):
            self.room_obj.data.materials[i] = m
        cy.samples = self.saved["samples"]
        cy.max_bounces = self.saved["max_bounces"]
        cy.diffuse_bounces = self.saved["diffuse_bounces"]
        cy.transparent_max_bounces = self.saved["transparent_max_bounces"]
        scene.render.image_settings.exr_codec = self.saved["exr_codec"]
        return False


def render_to(path):
    bpy.context.scene.render.filepath = path
    start = time.time()
    bpy.ops.render.render(write_still=True)
    return round(time.time() - start, 1)


# --- Reading back and checks -------------------------------------------------------------------

def load_exr(path):
    img = bpy.data.images.load(path)
    w, h = img.size
    a = np.empty(w * h * 4, dtype=np.float32)
    img.pixels.foreach_get(a)
    bpy.data.images.remove(img)
    return a.reshape(h, w, 4)[::-1, :, :3].astype(np.float64)  # top row first


def luminance(img):
    return img @ np.array([0.2126, 0.7152, 0.0722])


def pixel_solid_angles(w, h):
    lat_edges = (0.5 - np.arange(h + 1) / h) * math.pi
    rows = (2 * math.pi / w) * (np.sin(lat_edges[:-1]) - np.sin(lat_edges[1:]))
    return np.repeat(rows[:, None], w, axis=1)


def pixel_directions(w, h):
    phi = ((np.arange(w) + 0.5) / w - 0.5) * 2 * math.pi
    lat = (0.5 - (np.arange(h) + 0.5) / h) * math.pi
    phi, lat = np.meshgrid(phi, lat)
    return np.stack([np.sin(phi) * np.cos(lat), np.cos(phi) * np.cos(lat), np.sin(lat)], -1)


def pixel_of(d, w, h):  # reconstruct/probe/latlong.h
    n = math.sqrt(sum(x * x for x in d))
    u = math.atan2(d[0], d[1]) / (2 * math.pi) + 0.5
    v = 0.5 - math.asin(max(-1.0, min(1.0, d[2] / n))) / math.pi
    return min(w - 1, int(u * w)), min(h - 1, int(v * h))


def box_blur(a, b):
    """(2 b + 1)^2 box mean; wraps around in longitude, clamps at the poles."""
    if b == 0:
        return a.copy()
    out = np.zeros_like(a)
    pad = np.pad(a, ((b, b), (0, 0)), mode="edge")
    for dy in range(-b, b + 1):
        rows = pad[b + dy: b + dy + a.shape[0]]
        for dx in range(-b, b + 1):
            out += np.roll(rows, dx, axis=1)
    return out / (2 * b + 1) ** 2


def highpass_noise(a):
    """Per-pixel noise of an image from second differences along rows: std(p - (left +
    right) / 2) / sqrt(1.5), which a linear gradient does not change (make_radiometry_room.py)."""
    d = a - 0.5 * (np.roll(a, 1, axis=1) + np.roll(a, -1, axis=1))
    return d / math.sqrt(1.5)


def robust_std(x):
    x = x[np.isfinite(x)]
    return float(1.4826 * np.median(np.abs(x - np.median(x)))) if x.size else 0.0


def emitter_checks(img, w, h):
    res = {}
    emitted = {m[0]: [c * m[3] for c in m[2]] for m in room.MATERIALS if m[2] is not None}
    for name, mat in (("lamp_a", "lamp"), ("lamp_b", "lamp"), ("window", "window")):
        x, y = pixel_of(room.sub(room.rect_centre(name), PROBE), w, h)
        got = img[y, x]
        rel = max(abs(g / e - 1) for g, e in zip(got, emitted[mat]))
        res[name] = round(float(rel), 5)
        assert rel < 2e-3, (name, got)
    return {"emitter_centre_pixels_max_relative_error": res}


def compare_with_room_probe(empty):
    """empty.exr against the committed radiometry_room/probe.exr averaged over 2 x 2 pixels
    (box filters: the average of four cells is the big cell), in cells of 16 x 16 pixels: the
    difference of the means over its standard error from the pixels' spread."""
    if not os.path.exists(ROOM_PROBE_EXR):
        return {"skipped": "no %s" % ROOM_PROBE_EXR}
    big = load_exr(ROOM_PROBE_EXR)
    h, w = empty.shape[:2]
    if big.shape[0] != 2 * h or big.shape[1] != 2 * w:
        return {"skipped": "size %s is not twice %s" % (big.shape[:2], (h, w))}
    down = big.reshape(h, 2, w, 2, 3).mean(axis=(1, 3))
    ya, yb = luminance(empty), luminance(down)
    cell = max(2, 16 * w // 512)
    zs, rels = [], []
    for y0 in range(0, h, cell):
        for x0 in range(0, w, cell):
            a, b = ya[y0:y0 + cell, x0:x0 + cell], yb[y0:y0 + cell, x0:x0 + cell]
            d = (a - b).ravel()
            se = d.std(ddof=1) / math.sqrt(d.size)
            zs.append(d.mean() / se if se > 0 else 0.0)
            rels.append(d.mean() / b.mean())
    zs, rels = np.array(zs), np.array(rels)
    omega = pixel_solid_angles(w, h)
    total = float((ya * omega).sum() / (yb * omega).sum() - 1)
    hp_a, hp_b = robust_std(highpass_noise(ya) / np.maximum(ya, 1e-6)), \
        robust_std(highpass_noise(yb) / np.maximum(yb, 1e-6))
    res = {"against": "tests/fixtures/blender/radiometry_room/probe.exr, 2 x 2 pixel means",
           "cell_px": cell, "cells": int(zs.size),
           "cell_z_rms": round(float(np.sqrt((zs ** 2).mean())), 3),
           "cell_z_max_abs": round(float(np.abs(zs).max()), 3),
           "cells_abs_z_over_3": int((np.abs(zs) > 3).sum()),
           "cell_relative_difference_rms": round(float(np.sqrt((rels ** 2).mean())), 5),
           "cell_relative_difference_max_abs": round(float(np.abs(rels).max()), 5),
           "solid_angle_weighted_luminance_relative_difference": round(total, 5),
           "pixel_relative_noise_highpass_robust": {"empty": round(hp_a, 4),
                                                    "probe_2x2": round(hp_b, 4)}}
    # Same room, same settings: the cells agree within noise (z of a few at most; the pixel
    # noise is heavy-tailed, so a generous bound), and the whole panorama within 1%.
    assert res["cell_z_rms"] < 1.5 and abs(total) < 0.01, res
    return res


def shadow_regions(empty, aug, mask, noise_pair=None):
    """The suggested split into object / shadow / rest. Object: mask > 0. Shadow: outside the
    object and its one-pixel border, where the luminance darkening d = Y_empty - Y_aug, box
    blurred over (2 SHADOW_BLUR_PX + 1)^2 pixels, is more than SHADOW_SIGMAS standard
    deviations of the blurred noise of d and more than SHADOW_MIN_RELATIVE of the blurred
    Y_empty; 8-connected pieces of fewer than SHADOW_MIN_PIXELS pixels are left out. The noise
    of d is measured from d itself: the standard deviation of its high-pass part over the pixels
    where d is not zero, divided by the blur's sqrt(n) (independent pixels). Plain, not robust:
    the noise is heavy-tailed and a box blur averages the tails in (checked against two renders
    with different seeds, tools/blender/README.md)."""
    ye, ya = luminance(empty), luminance(aug)
    d = ye - ya
    obj = mask[..., 0] > 0
    near = box_blur(obj.astype(float), 1) > 0  # the object and its 1-px border
    hp = highpass_noise(d)
    active = (~near) & (np.abs(d) > 0)
    sigma_px = float(hp[active].std())
    n = (2 * SHADOW_BLUR_PX + 1) ** 2
    sigma_blur = sigma_px / math.sqrt(n)
    db, yb = box_blur(d, SHADOW_BLUR_PX), box_blur(ye, SHADOW_BLUR_PX)
    shadow = (~near) & (db > SHADOW_SIGMAS * sigma_blur) & (db > SHADOW_MIN_RELATIVE * yb)
    shadow = drop_small_pieces(shadow, SHADOW_MIN_PIXELS)
    regions = np.zeros(d.shape, np.uint8)
    regions[shadow] = 128
    regions[obj] = 192
    regions[mask[..., 0] >= 1.0 - 1e-3] = 255
    return regions, {"sigma_pixel_luminance": sigma_px, "sigma_blurred_luminance": sigma_blur,
                     "active_fraction": float(active.mean()), "d": d, "db": db}


def drop_small_pieces(sel, min_pixels):
    """sel without its 8-connected pieces (wrapping in longitude) of fewer than min_pixels."""
    h, w = sel.shape
    seen = np.zeros_like(sel)
    out = np.zeros_like(sel)
    for y0, x0 in zip(*np.nonzero(sel)):
        if seen[y0, x0]:
            continue
        piece, stack = [], [(y0, x0)]
        seen[y0, x0] = True
        while stack:
            y, x = stack.pop()
            piece.append((y, x))
            for dy in (-1, 0, 1):
                for dx in (-1, 0, 1):
                    yy, xx = y + dy, (x + dx) % w
                    if 0 <= yy < h and sel[yy, xx] and not seen[yy, xx]:
                        seen[yy, xx] = True
                        stack.append((yy, xx))
        if len(piece) >= min_pixels:
            for y, x in piece:
                out[y, x] = True
    return out


def object_checks(name, empty, aug, mask, regions, geo, stats):
    h, w = mask.shape[:2]
    omega = pixel_solid_angles(w, h)
    dirs = pixel_directions(w, h)
    m = mask[..., 0]
    res = {"mask_pixels_any": int((m > 0).sum()), "mask_pixels_full": int((m >= 0.999).sum()),
           "mask_values_not_in_0_1": int(((m < -1e-3) | (m > 1 + 1e-3)).sum()),
           "object_solid_angle_sr": round(float((m * omega).sum()), 6)}
    c = (dirs * (m * omega)[..., None]).sum(axis=(0, 1))
    c /= np.linalg.norm(c)
    target = np.array(geo["centre_m"] if name == "sphere" else geo["world_bbox_centre_m"])
    t = target - np.array(PROBE)
    t /= np.linalg.norm(t)
    res["mask_centroid_direction"] = [round(float(x), 5) for x in c]
    res["intended_centre_direction"] = [round(float(x), 5) for x in t]
    res["centroid_angle_from_intended_deg"] = round(math.degrees(math.acos(min(1, c @ t))), 3)
    if name == "sphere":
        dist = float(np.linalg.norm(np.array(geo["centre_m"]) - np.array(PROBE)))
        r = geo["radius_m"]
        exact = 2 * math.pi * (1 - math.sqrt(1 - (r / dist) ** 2))
        res["sphere_exact_solid_angle_sr"] = round(exact, 6)
        res["solid_angle_relative_error"] = round(res["object_solid_angle_sr"] / exact - 1, 5)
        assert abs(res["solid_angle_relative_error"]) < 0.01, res
        assert res["centroid_angle_from_intended_deg"] < 0.5, res
    else:
        assert res["centroid_angle_from_intended_deg"] < 10, res
    assert res["mask_values_not_in_0_1"] == 0
    ye, ya = luminance(empty), luminance(aug)
    shadow = regions == 128
    objf = regions == 255
    rest = regions == 0
    sw = lambda a, sel: float((a * omega)[sel].sum() / omega[sel].sum()) if sel.any() else 0.0
    res["regions"] = {
        "object_full_pixels": int(objf.sum()), "object_edge_pixels": int((regions == 192).sum()),
        "shadow_pixels": int(shadow.sum()),
        "shadow_solid_angle_sr": round(float(omega[shadow].sum()), 6),
        "object_mean_luminance": round(sw(ya, objf), 5),
        "shadow_mean_luminance": {"augmented": round(sw(ya, shadow), 5),
                                  "empty": round(sw(ye, shadow), 5)},
        "shadow_mean_relative_darkening": round(1 - sw(ya, shadow) / sw(ye, shadow), 4)
        if shadow.any() else 0.0,
        "rest_mean_relative_change": round(sw(ya, rest) / sw(ye, rest) - 1, 5),
        "rest_pixels_identical_fraction": round(float((stats["d"][rest] == 0).mean()), 4),
    }
    res["shadow_threshold"] = {
        "blur_px": 2 * SHADOW_BLUR_PX + 1, "sigmas": SHADOW_SIGMAS,
        "min_relative": SHADOW_MIN_RELATIVE, "min_piece_pixels": SHADOW_MIN_PIXELS,
        "noise_pixel_luminance": round(stats["sigma_pixel_luminance"], 6),
        "noise_blurred_luminance": round(stats["sigma_blurred_luminance"], 6),
        "pixels_where_difference_nonzero_fraction": round(stats["active_fraction"], 4)}
    # The noise of the darkening inside the shadow: high-pass of d there, relative to Y_empty.
    if shadow.any():
        hp = highpass_noise(stats["d"])
        sd = float(hp[shadow].std())
        res["shadow_noise"] = {
            "pixel_darkening_noise_luminance": round(sd, 6),
            "pixel_darkening_noise_over_mean_empty_luminance": round(
                sd / float(ye[shadow].mean()), 4),
            "pixel_darkening_noise_over_mean_darkening": round(
                sd / float(stats["d"][shadow].mean()), 4),
            "blurred_darkening_noise_over_mean_empty_luminance": round(
                sd / (2 * SHADOW_BLUR_PX + 1) / float(ye[shadow].mean()), 5),
            "region_mean_darkening_standard_error_relative": round(
                sd / math.sqrt(shadow.sum()) / float(stats["d"][shadow].mean()), 5)}
    return res


def write_png(path, a):
    """8-bit PNG, grey (h x w) or RGB (h x w x 3), top row first; written here (deterministic,
    no metadata)."""
    a = np.ascontiguousarray(a, dtype=np.uint8)
    h, w = a.shape[:2]
    colour = 2 if a.ndim == 3 else 0
    raw = b"".join(b"\x00" + a[y].tobytes() for y in range(h))

    def chunk(t, data):
        return (struct.pack(">I", len(data)) + t + data
                + struct.pack(">I", zlib.crc32(t + data) & 0xffffffff))
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, colour, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(raw, 9)))
        f.write(chunk(b"IEND", b""))


def tonemap(img, exposure=1.5):
    x = np.clip(img * exposure, 0, 1)
    s = np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)
    return (s * 255 + 0.5).astype(np.uint8)


def write_previews(folder, images, masks, regions):
    os.makedirs(folder, exist_ok=True)
    for name, img in images.items():
        write_png(os.path.join(folder, name + ".png"), tonemap(img))
    e = images.get("empty")
    for name in ("sphere", "armchair"):
        if e is None or name not in images:
            continue
        d = luminance(e) - luminance(images[name])
        rel = d / np.maximum(luminance(e), 1e-4)
        # red: darker in the augmented render, green: brighter; 25% relative is full scale
        rgb = np.zeros(d.shape + (3,))
        rgb[..., 0] = np.clip(rel / 0.25, 0, 1)
        rgb[..., 1] = np.clip(-rel / 0.25, 0, 1)
        write_png(os.path.join(folder, name + "_difference.png"), (rgb * 255).astype(np.uint8))
        if name in regions:
            over = tonemap(images[name]).copy()
            sh = regions[name] == 128
            over[sh] = (0.5 * over[sh] + [127, 0, 0]).astype(np.uint8)
            ob = regions[name] >= 192
            over[ob] = (0.5 * over[ob] + [0, 0, 127]).astype(np.uint8)
            write_png(os.path.join(folder, name + "_regions_overlay.png"), over)


# --- Main --------------------------------------------------------------------------------------

def main():
    args = parse_args()
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    sphere, chair = dict(SPHERE), dict(ARMCHAIR)
    if args.sphere_position:
        sphere["position_m"] = tuple(args.sphere_position)
    if args.armchair_position:
        chair["position_m"] = tuple(args.armchair_position)
    if args.armchair_yaw is not None:
        chair["yaw_deg"] = args.armchair_yaw
    chair_path = armchair_path(args.armchair)

    verts, faces, mats = room.build_mesh()
    room.configure_render(args)
    bpy.context.scene.cycles.seed = args.seed
    room_obj = room.build_blender_scene(verts, faces, mats)
    scene = bpy.context.scene
    scene.camera = room.add_probe_camera(PROBE_NAME, PROBE)
    w, h = max(1, round(SIZE[0] * args.scale)), max(1, round(SIZE[1] * args.scale))
    scene.render.resolution_x, scene.render.resolution_y = w, h
    scene.cycles.samples = args.samples

    previous = {}
    truth_path = os.path.join(out, "truth.json")
    if (args.reuse_renders or args.only is not None) and os.path.exists(truth_path):
        with open(truth_path) as f:
            previous = {r["name"]: r for r in json.load(f)["renders"]}

    renders, geos = [], {}
    for name in ("empty", "sphere", "armchair"):
        reuse = args.reuse_renders or (args.only is not None and name not in args.only)
        entry = {"name": name, "file": name + ".exr", "width": w, "height": h,
                 "samples": args.samples}
        obj = None
        if name == "sphere":
            obj, set_mat, _, geos[name] = add_sphere(sphere)
        elif name == "armchair":
            obj, set_mat, _, geos[name] = add_armchair(chair, chair_path)
        if reuse:
            if name not in previous:
                raise SystemExit("no %s in %s to reuse" % (name, truth_path))
            keep = ("samples", "render_seconds", "render_threads", "load_average_at_start",
                    "mask_samples", "mask_render_seconds")
            entry.update({k: previous[name][k] for k in keep if k in previous[name]})
            assert (entry["width"], entry["height"]) == (previous[name]["width"],
                                                         previous[name]["height"])
        else:
            entry["render_threads"] = args.threads
            entry["load_average_at_start"] = round(os.getloadavg()[0], 2)
            entry["render_seconds"] = render_to(os.path.join(out, entry["file"]))
            print("rendered %s (%d x %d, %d spp) in %.1f s" % (
                name, w, h, args.samples, entry["render_seconds"]), flush=True)
            if obj is not None:
                with MaskMode(room_obj, set_mat, args.mask_samples):
                    entry["mask_samples"] = args.mask_samples
                    entry["mask_render_seconds"] = render_to(
                        os.path.join(out, name + "_mask.exr"))
        if obj is not None:
            entry["mask"] = name + "_mask.exr"
            entry["regions"] = name + "_regions.png"
            bpy.data.objects.remove(obj)
        renders.append(entry)

    images = {r["name"]: load_exr(os.path.join(out, r["file"])) for r in renders}
    masks, regions = {}, {}
    for r in renders:
        r["checks"] = emitter_checks(images[r["name"]], w, h)
    empty = images["empty"]
    renders[0]["checks"]["against_room_probe"] = compare_with_room_probe(empty)
    for r in renders[1:]:
        name = r["name"]
        masks[name] = load_exr(os.path.join(out, r["mask"]))
        regions[name], stats = shadow_regions(empty, images[name], masks[name])
        write_png(os.path.join(out, r["regions"]), regions[name])
        r["checks"].update(object_checks(name, empty, images[name], masks[name],
                                         regions[name], geos[name], stats))
        print(name, json.dumps(r["checks"]), flush=True)
    if args.preview_dir:
        write_previews(args.preview_dir, images, masks, regions)

    def placed(o, extra):
        d = {"name": o["name"], "position_m": list(o["position_m"]), "yaw_deg": o["yaw_deg"],
             "scale": o["scale"]}
        d.update(extra)
        return d

    truth = {
        "generator": "tools/blender/make_augmentation_fixtures.py",
        "blender_version": bpy.app.version_string,
        "room": {"generator": "tools/blender/make_radiometry_room.py",
                 "truth": "tests/fixtures/blender/radiometry_room/truth.json",
                 "mesh": "tests/fixtures/blender/radiometry_room/room.obj",
                 "note": "the same mesh, materials, emitters and render settings"},
        "probe": {"name": PROBE_NAME, "position_m": list(PROBE),
                  "probe_from_world": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
                  "note": ("each *.exr is directly a Relume lat-long map (reconstruct/probe/"
                           "latlong.h: centre column +Y, u = 0.75 is +X, top row +Z) at the "
                           "probe; the same camera as radiometry_room/probe.exr")},
        "units": "metres; radiance in Cycles units (the pixel value a camera sees)",
        "placement_convention": (
            "reconstruct/scene/augmentation.h PlacedObject: world_from_object = "
            "translate(position_m) * rotateZ(yaw_deg; positive turns +X towards +Y) * "
            "scale; object frame (reconstruct/model/object_mesh.h) metres, Z up, origin at "
            "the centre of the bottom face of the mesh's bounding box"),
        "objects": [
            placed(sphere, {
                "source": {"kind": "sphere", "radius_m": sphere["radius_m"],
                           "albedo": list(sphere["albedo"])},
                "material": "Diffuse BSDF, roughness 0 (Lambertian), colour = albedo",
                "geometry": ("analytic sphere: a one-point point cloud (geometry nodes), "
                             "which Cycles renders as a true sphere, no tessellation"),
                "world": geos.get("sphere")}),
            placed(chair, {
                "source": {"kind": "file",
                           "path": "samples/furniture/armchair2/armchair2.obj",
                           "rendered_from": os.path.relpath(chair_path, REPO)
                           if chair_path.startswith(REPO) else chair_path,
                           "import": {"metres_per_unit": chair["import"]["metres_per_unit"],
                                      "up": chair["import"]["up"],
                                      "up_mapping": "file (x, y, z) -> object (x, -z, y)"},
                           "albedo": list(chair["albedo"])},
                "material": ("purely diffuse: Diffuse BSDF, roughness 0, colour = the MTL's "
                             "Kd 0.75 0.73 0.7 (its Ks 0.15 and Ns 15 are left out so that "
                             "Relume's diffuse shading is comparable)"),
                "geometry": ("the OBJ's polygons as they are (quads, two triangles), read by "
                             "this script (no importer), smooth shaded as its 's 1' asks: "
                             "Blender's vertex normals (corner-angle-weighted face normals), "
                             "no split edges; Blender triangulates the quads"),
                "world": geos.get("armchair")}),
        ],
        "renders": renders,
        "render": dict(room.RENDER_SETTINGS, blender_properties=room.render_properties(),
                       size=[w, h], samples=args.samples, seed=args.seed,
                       exr="half float RGB, PIZ (lossless); masks ZIP"),
        "masks": {
            "what": ("per pixel, the fraction of the pixel's lat-long cell in which the object "
                     "is the first surface a camera ray meets: a second render with the room's "
                     "materials black, the object emitting 1, no bounces, box filter 1 px, %d "
                     "samples (so 1/%d steps; exact 0 and 1 away from the silhouette)"
                     % (args.mask_samples, args.mask_samples)),
            "regions_png": {"255": "object (mask 1)", "192": "object edge (0 < mask < 1)",
                            "128": "shadow (suggested threshold)", "0": "rest"},
            "shadow_threshold": (
                "outside the object and its 1-px border, where the luminance darkening "
                "Y(empty) - Y(augmented), box blurred over %d x %d px, exceeds %.0f standard "
                "deviations of its blurred noise and %.0f%% of the blurred Y(empty); the noise "
                "is the standard deviation of the darkening's high-pass part over the pixels where "
                "the two renders differ at all, divided by sqrt(%d); 8-connected pieces of "
                "fewer than %d pixels left out"
                % (2 * SHADOW_BLUR_PX + 1, 2 * SHADOW_BLUR_PX + 1, SHADOW_SIGMAS,
                   100 * SHADOW_MIN_RELATIVE, (2 * SHADOW_BLUR_PX + 1) ** 2,
                   SHADOW_MIN_PIXELS)),
        },
    }
    with open(truth_path, "w") as f:
        json.dump(truth, f, indent=2)
        f.write("\n")
    print("wrote", truth_path)


if __name__ == "__main__":
    main()
