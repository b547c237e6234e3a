"""Renders the radiometry ground truth with Blender Cycles (issue 4, DESIGN.md section 5).

A closed room with known Lambertian albedos and known emitters (two ceiling lamps, a window),
seen by equirectangular probes, so that the reflectance estimate of the paper's section 3.2
(B = pi L, rho = B / E) can be checked against a renderer nobody here wrote. Outputs, in --out:
  probe.exr    the lat-long probe at PROBES[0] (1024 x 512), directly a Relume lat-long map
  probe2.exr   a second, cheaper probe at PROBES[1] (512 x 256), unless --no-probe2
  room.obj     the exact mesh the render used (metres, Blender world frame = Relume world
  room.mtl     frame), one group and material per material, Kd = albedo, Ke = emitted radiance
  truth.json   every number a test needs: materials, the room in Relume primitive terms,
               areas, visible fractions, render settings and times, read-back checks

The geometry is built here as a list of axis-aligned quads with a material each, and both the
Blender mesh and the OBJ are made from exactly that list (no exporter, so vertex order and units
are ours). The mesh is closed, consistently oriented (shell faces point into the room, box faces
out of the box) and has no T-junction and no overlapping faces; the script checks all of that.

Run headless (about 10-15 minutes at the default samples on 2 cores):
  blender -b --factory-startup -P tools/blender/make_radiometry_room.py -- \
      --out tests/fixtures/blender/radiometry_room [--samples 1024] [--samples2 512] \
      [--scale 1.0] [--threads 2] [--no-probe2] [--geometry-only] [--preview /tmp/preview.png]
"""

import argparse
import json
import math
import os
import sys
import time
from array import array

try:
    import bpy
    from mathutils import Euler, Vector
    from mathutils.bvhtree import BVHTree
except ImportError:  # plain python3: geometry and OBJ only (--geometry-only)
    bpy = None

# --- The scene, in world coordinates (metres, Z up, origin on the floor below the probe) -------

ROOM_X = (-2.2, 2.8)
ROOM_Y = (-1.7, 2.3)
ROOM_HEIGHT = 2.7

# name, position, resolution at --scale 1, samples option that applies
PROBES = [
    ("probe", (0.0, 0.0, 1.3), (1024, 512), "samples"),
    ("probe2", (1.2, 0.8, 1.1), (512, 256), "samples2"),
]

# Materials: albedo (Diffuse BSDF colour, roughness 0: Lambertian) or, for emitters, the emitted
# radiance as colour * strength of an Emission shader (no reflection: albedo 0).
MATERIALS = [  # name, albedo, emission colour, emission strength
    ("wall", (0.72, 0.65, 0.55), None, 0.0),
    ("floor", (0.45, 0.32, 0.20), None, 0.0),
    ("ceiling", (0.82, 0.80, 0.76), None, 0.0),
    ("door", (0.35, 0.45, 0.60), None, 0.0),
    ("cupboard", (0.62, 0.52, 0.38), None, 0.0),
    ("table", (0.40, 0.26, 0.16), None, 0.0),
    ("box", (0.70, 0.20, 0.14), None, 0.0),
    # Behind the table, lower than the probe: only its top and a strip of two sides are seen.
    ("crate", (0.22, 0.50, 0.28), None, 0.0),
    ("lamp", (0.0, 0.0, 0.0), (1.00, 0.86, 0.66), 30.0),
    ("window", (0.0, 0.0, 0.0), (0.72, 0.84, 1.00), 5.0),
]

# The room shell: name, axis (0 x, 1 y, 2 z), coordinate, normal sign along the axis, material.
SHELL = [
    ("floor", 2, 0.0, +1, "floor"),
    ("ceiling", 2, ROOM_HEIGHT, -1, "ceiling"),
    ("wall_x0", 0, ROOM_X[0], +1, "wall"),  # west, x = -2.2
    ("wall_x1", 0, ROOM_X[1], -1, "wall"),  # east, x = +2.8
    ("wall_y0", 1, ROOM_Y[0], +1, "wall"),  # south, y = -1.7 (door), behind the probe's seam
    ("wall_y1", 1, ROOM_Y[1], -1, "wall"),  # north, y = +2.3 (window), the probe's centre column
]

# Rectangles cut into a shell face: name, support sheet, min corner, max corner (world), material.
RECTS = [
    ("door", "wall_y0", (-1.6, ROOM_Y[0], 0.0), (-0.7, ROOM_Y[0], 2.05), "door"),
    ("window", "wall_y1", (-0.5, ROOM_Y[1], 0.9), (0.9, ROOM_Y[1], 2.1), "window"),
    ("lamp_a", "ceiling", (-1.3, 0.6, ROOM_HEIGHT), (-0.9, 1.0, ROOM_HEIGHT), "lamp"),
    ("lamp_b", "ceiling", (1.0, -0.8, ROOM_HEIGHT), (1.4, -0.4, ROOM_HEIGHT), "lamp"),
]

# Boxes: name, min corner, max corner, material, support ("floor" or a box name), walls its sides
# lie flush on.
BOXES = [
    ("cupboard", (-2.2, 0.3, 0.0), (-1.6, 1.5, 2.0), "cupboard", "floor", ["wall_x0"]),
    ("table", (0.6, -1.3, 0.0), (1.8, -0.3, 0.75), "table", "floor", []),
    ("box", (0.9, -1.0, 0.75), (1.3, -0.6, 1.05), "box", "table", []),
    ("crate", (1.9, -1.15, 0.0), (2.3, -0.75, 0.9), "crate", "floor", []),
]

EQUIRECT_ROTATION = (90.0, 0.0, 0.0)  # Euler XYZ degrees: looks along world +Y, up +Z
SEED = 1
EPS = 1e-9


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--samples", type=int, default=1024, help="samples per pixel, probe.exr")
    p.add_argument("--samples2", type=int, default=512, help="samples per pixel, probe2.exr")
    p.add_argument("--scale", type=float, default=1.0, help="resolution scale (quick trials)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--no-probe2", action="store_true", help="render only probe.exr")
    p.add_argument("--geometry-only", action="store_true",
                   help="write room.obj/room.mtl and check the mesh, render nothing")
    p.add_argument("--preview", default=None, help="also write a tone-mapped PNG of probe.exr")
    p.add_argument("--preview-step", type=int, default=1, help="preview subsampling (2: half)")
    p.add_argument("--preview-exposure", type=float, default=1.5)
    p.add_argument("--reuse-renders", action="store_true",
                   help="keep the probe*.exr in --out and their times from its truth.json: "
                        "rewrite the mesh, truth.json and checks without rendering")
    p.add_argument("--only", nargs="*", default=None,
                   help="render only these probes; keep the others from --out (as "
                        "--reuse-renders) where its truth.json has them")
    return p.parse_args(argv)


# --- Geometry: axis-aligned sheets cut into a T-junction-free grid of quads ------------------

def in_plane_axes(axis):
    # Relume's labelling (reconstruct/model/room_model.h): wall x = d: (u, v) = (y, z); wall y = d:
    # (x, z); floor, ceiling, box top: (x, y).
    return {0: (1, 2), 1: (0, 2), 2: (0, 1)}[axis]


class Sheet:
    """An axis-aligned rectangle on the plane p[axis] = coord, facing sign * e_axis, with
    sub-rectangles (u0, u1, v0, v1, material) painted over it in order; material None hides."""

    def __init__(self, name, axis, coord, sign, u_range, v_range, material, owner):
        self.name, self.axis, self.coord, self.sign = name, axis, coord, sign
        self.ua, self.va = in_plane_axes(axis)
        self.u_range, self.v_range = tuple(u_range), tuple(v_range)
        self.material, self.owner = material, owner
        self.rects = []   # painted sub-rectangles
        self.hidden = []  # hidden sub-rectangles, applied after the painted ones
        self.u_cuts = set(self.u_range)
        self.v_cuts = set(self.v_range)

    def add_cuts(self, u0, u1, v0, v1):
        for u in (u0, u1):
            if self.u_range[0] - EPS <= u <= self.u_range[1] + EPS:
                self.u_cuts.add(u)
        for v in (v0, v1):
            if self.v_range[0] - EPS <= v <= self.v_range[1] + EPS:
                self.v_cuts.add(v)

    def point(self, u, v):
        p = [0.0, 0.0, 0.0]
        p[self.axis], p[self.ua], p[self.va] = self.coord, u, v
        return tuple(p)

    def label(self, u, v):
        m = self.material
        for u0, u1, v0, v1, mat in self.rects:
            if u0 < u < u1 and v0 < v < v1:
                m = mat
        for u0, u1, v0, v1 in self.hidden:
            if u0 < u < u1 and v0 < v < v1:
                m = None
        return m

    def quads(self):
        us = sorted(dedupe(self.u_cuts))
        vs = sorted(dedupe(self.v_cuts))
        out = []
        for j in range(len(vs) - 1):
            for i in range(len(us) - 1):
                m = self.label(0.5 * (us[i] + us[i + 1]), 0.5 * (vs[j] + vs[j + 1]))
                if m is None:
                    continue
                # Counter-clockwise in (u, v): normal e_u x e_v, which is +x, -y, +z for axes
                # 0, 1, 2; reversed where the sheet faces the other way.
                corners = [(us[i], vs[j]), (us[i + 1], vs[j]), (us[i + 1], vs[j + 1]),
                           (us[i], vs[j + 1])]
                natural = {0: +1, 1: -1, 2: +1}[self.axis]
                if natural != self.sign:
                    corners.reverse()
                out.append(([self.point(u, v) for u, v in corners], m, self))
        return out

    def contains_point(self, p):
        return (abs(p[self.axis] - self.coord) < 1e-7
                and self.u_range[0] - EPS <= p[self.ua] <= self.u_range[1] + EPS
                and self.v_range[0] - EPS <= p[self.va] <= self.v_range[1] + EPS)


def dedupe(values):
    out = []
    for v in sorted(values):
        if not out or v - out[-1] > 1e-7:
            out.append(v)
    return out


def box_sheets(name, lo, hi, material):
    sheets = []
    for axis in range(3):
        ua, va = in_plane_axes(axis)
        for side, sign in ((0, -1), (1, +1)):
            coord = (lo, hi)[side][axis]
            label = "%s_%s%s" % (name, "xyz"[axis], "-+"[side])
            sheets.append(Sheet(label, axis, coord, sign, (lo[ua], hi[ua]), (lo[va], hi[va]),
                                material, name))
    return sheets


def build_sheets():
    sheets = []
    bounds = [ROOM_X, ROOM_Y, (0.0, ROOM_HEIGHT)]
    by_name = {}
    for name, axis, coord, sign, material in SHELL:
        ua, va = in_plane_axes(axis)
        s = Sheet(name, axis, coord, sign, bounds[ua], bounds[va], material, name)
        sheets.append(s)
        by_name[name] = s
    for name, support, lo, hi, material in RECTS:
        s = by_name[support]
        assert abs(lo[s.axis] - s.coord) < EPS and abs(hi[s.axis] - s.coord) < EPS, name
        u0, u1, v0, v1 = lo[s.ua], hi[s.ua], lo[s.va], hi[s.va]
        assert (s.u_range[0] - EPS <= u0 < u1 <= s.u_range[1] + EPS
                and s.v_range[0] - EPS <= v0 < v1 <= s.v_range[1] + EPS), name
        s.rects.append((u0, u1, v0, v1, material))
        s.add_cuts(u0, u1, v0, v1)
    box_by_name = {}
    for name, lo, hi, material, support, snaps in BOXES:
        for i in range(3):
            assert lo[i] < hi[i] and bounds[i][0] - EPS <= lo[i] and hi[i] <= bounds[i][1] + EPS
        if support == "floor":
            assert abs(lo[2]) < EPS, name
        else:
            below = box_by_name[support]
            assert abs(lo[2] - below[1][2]) < EPS, name
            assert all(below[0][i] - EPS <= lo[i] and hi[i] <= below[1][i] + EPS
                       for i in range(2)), name
        box_by_name[name] = (lo, hi)
        sheets += box_sheets(name, lo, hi, material)
    names = list(box_by_name)
    for i, a in enumerate(names):  # interiors must be disjoint
        for b in names[i + 1:]:
            (alo, ahi), (blo, bhi) = box_by_name[a], box_by_name[b]
            assert any(ahi[k] <= blo[k] + EPS or bhi[k] <= alo[k] + EPS for k in range(3)), (a, b)
    # Two coplanar sheets facing each other hide each other where they overlap: a box's bottom
    # and the floor (or the box below's top) under it, a box side and the wall it is flush with.
    for i, a in enumerate(sheets):
        for b in sheets[i + 1:]:
            if a.axis != b.axis or abs(a.coord - b.coord) > EPS or a.sign == b.sign:
                continue
            u0, u1 = max(a.u_range[0], b.u_range[0]), min(a.u_range[1], b.u_range[1])
            v0, v1 = max(a.v_range[0], b.v_range[0]), min(a.v_range[1], b.v_range[1])
            if u1 - u0 > EPS and v1 - v0 > EPS:
                for s in (a, b):
                    s.hidden.append((u0, u1, v0, v1))
                    s.add_cuts(u0, u1, v0, v1)
    # No T-junctions: every vertex of a face lying on a sheet (its edges included) cuts that
    # sheet, repeated until nothing changes.
    while True:
        points = {q for quad in all_quads(sheets) for q in quad[0]}
        changed = False
        for s in sheets:
            before = (len(dedupe(s.u_cuts)), len(dedupe(s.v_cuts)))
            for p in points:
                if s.contains_point(p):
                    s.u_cuts.add(p[s.ua])
                    s.v_cuts.add(p[s.va])
            s.u_cuts, s.v_cuts = set(dedupe(s.u_cuts)), set(dedupe(s.v_cuts))
            changed |= before != (len(s.u_cuts), len(s.v_cuts))
        if not changed:
            return sheets


def all_quads(sheets):
    return [q for s in sheets for q in s.quads()]


def build_mesh():
    """Vertices, faces (vertex index lists) and face materials: faces grouped by material in
    MATERIALS order, vertices numbered by first use."""
    sheets = build_sheets()
    quads = all_quads(sheets)
    order = {m[0]: i for i, m in enumerate(MATERIALS)}
    quads.sort(key=lambda q: order[q[1]])  # stable: sheet order within a material
    verts, index, faces, mats = [], {}, [], []
    for corners, m, sheet in quads:
        f = []
        for p in corners:
            key = tuple(round(c, 7) + 0.0 for c in p)
            if key not in index:
                index[key] = len(verts)
                verts.append(key)
            f.append(index[key])
        faces.append(f)
        mats.append(m)
    check_mesh(verts, faces)
    return verts, faces, mats


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def face_normal_area(verts, f):
    a, b, c = verts[f[0]], verts[f[1]], verts[f[2]]
    n = cross(sub(b, a), sub(c, a))  # a rectangle: |n| is its area
    area = math.sqrt(dot(n, n))
    return tuple(x / area for x in n), area


def check_mesh(verts, faces):
    """Closed and consistently oriented: every directed edge appears once and its reverse once
    (so no gap, no T-junction, no overlapping face, no flipped face)."""
    directed = {}
    for fi, f in enumerate(faces):
        for k in range(len(f)):
            e = (f[k], f[(k + 1) % len(f)])
            assert e not in directed, "edge %s used twice in one direction" % (e,)
            directed[e] = fi
    for (a, b) in directed:
        assert (b, a) in directed, "open or T-junction edge %s-%s" % (verts[a], verts[b])
    # Shell faces face into the room: the room's inside lies in front of every face.
    centre = ((ROOM_X[0] + ROOM_X[1]) / 2, (ROOM_Y[0] + ROOM_Y[1]) / 2, ROOM_HEIGHT / 2)
    for f in faces:
        n, area = face_normal_area(verts, f)
        assert area > 1e-8
        p = verts[f[0]]
        on_shell = (abs(p[0] - ROOM_X[0]) < EPS and abs(n[0]) > 0.5 or
                    abs(p[0] - ROOM_X[1]) < EPS and abs(n[0]) > 0.5 or
                    abs(p[1] - ROOM_Y[0]) < EPS and abs(n[1]) > 0.5 or
                    abs(p[1] - ROOM_Y[1]) < EPS and abs(n[1]) > 0.5 or
                    abs(p[2]) < EPS and abs(n[2]) > 0.5 or
                    abs(p[2] - ROOM_HEIGHT) < EPS and abs(n[2]) > 0.5)
        if on_shell:
            assert dot(n, sub(centre, p)) > 0, "shell face facing out at %s" % (p,)


def material_areas(verts, faces, mats):
    areas = {m[0]: 0.0 for m in MATERIALS}
    for f, m in zip(faces, mats):
        areas[m] += face_normal_area(verts, f)[1]
    return areas


def fmt(x):
    s = "%.6f" % x
    s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def write_obj(out_dir, verts, faces, mats):
    with open(os.path.join(out_dir, "room.mtl"), "w") as f:
        f.write("# Relume radiometry room (tools/blender/make_radiometry_room.py)\n")
        f.write("# Kd = Lambertian albedo (linear RGB); Ke = emitted radiance in Cycles units\n")
        f.write("# (the pixel value a camera sees); emitters reflect nothing (Kd 0).\n")
        for name, albedo, colour, strength in MATERIALS:
            f.write("\nnewmtl %s\n" % name)
            f.write("Ka 0 0 0\nKd %s\nKs 0 0 0\n" % " ".join(fmt(c) for c in albedo))
            if colour is not None:
                f.write("Ke %s\n" % " ".join(fmt(c * strength) for c in colour))
            f.write("illum 1\n")
    with open(os.path.join(out_dir, "room.obj"), "w") as f:
        f.write("# Relume radiometry room (tools/blender/make_radiometry_room.py)\n")
        f.write("# Metres, world frame = Blender world frame: Z up, origin on the floor below\n")
        f.write("# the probe. Faces counter-clockwise seen from their front: shell faces point\n")
        f.write("# into the room, box faces out. Closed, no T-junctions. %d vertices, %d faces.\n"
                % (len(verts), len(faces)))
        f.write("mtllib room.mtl\no room\n")
        for v in verts:
            f.write("v %s\n" % " ".join(fmt(c) for c in v))
        current = None
        for face, m in zip(faces, mats):
            if m != current:
                f.write("g %s\nusemtl %s\n" % (m, m))
                current = m
            f.write("f %s\n" % " ".join(str(i + 1) for i in face))


# --- Relume primitive description for truth.json ---------------------------------------------

def describe_room(areas):
    shell_by_name = {s[0]: s for s in SHELL}

    def plane(support):
        _, axis, coord, sign, _ = shell_by_name[support]
        if axis == 2:
            return {"kind": "floor" if coord == 0 else "ceiling", "z": coord}
        return {"kind": "wall", "wall": support, "axis": "xy"[axis], "coord": coord}

    mats = []
    for name, albedo, colour, strength in MATERIALS:
        emitted = ([round(c * strength, 6) for c in colour] if colour is not None
                   else [0.0, 0.0, 0.0])
        mats.append({"name": name, "albedo": list(albedo), "emitter": colour is not None,
                     "emitted_radiance": emitted, "area_m2": round(areas[name], 6)})
    return mats, {
        "bounds": {"x0": ROOM_X[0], "x1": ROOM_X[1], "y0": ROOM_Y[0], "y1": ROOM_Y[1],
                   "floor_z": 0.0, "ceiling_height": ROOM_HEIGHT},
        "shell": [{"name": n, "plane": ("floor" if a == 2 and c == 0 else
                                        "ceiling" if a == 2 else "wall"),
                   "axis": "xyz"[a], "coord": c,
                   "normal": [float(sign) if i == a else 0.0 for i in range(3)],
                   "material": m} for n, a, c, sign, m in SHELL],
        "rectangles": [{"name": n, "support": plane(s), "min": list(lo), "max": list(hi),
                        "material": m} for n, s, lo, hi, m in RECTS],
        "boxes": [{"name": n, "min": list(lo), "max": list(hi), "material": m,
                   "support": sup, "flush_walls": snaps} for n, lo, hi, m, sup, snaps in BOXES],
        "note": ("Shell faces point into the room, box faces out of it. Left out of the mesh "
                 "(nobody sees them): box bottoms with the floor or box top under them, the "
                 "cupboard's side flush with wall_x0 and the wall behind it. Lamps, window and "
                 "door are cut into their support face (no coplanar overlap)."),
    }


# --- Blender scene ----------------------------------------------------------------------------

def make_material(name, albedo, colour, strength):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    nt = m.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    if colour is None:
        n = nt.nodes.new("ShaderNodeBsdfDiffuse")
        n.inputs["Color"].default_value = (*albedo, 1.0)
        n.inputs["Roughness"].default_value = 0.0  # Lambertian, not Oren-Nayar
    else:
        n = nt.nodes.new("ShaderNodeEmission")  # radiance = colour * strength, no reflection
        n.inputs["Color"].default_value = (*colour, 1.0)
        n.inputs["Strength"].default_value = strength
    nt.links.new(n.outputs[0], out.inputs["Surface"])
    return m


def build_blender_scene(verts, faces, mats):
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    mesh = bpy.data.meshes.new("room")
    mesh.from_pydata([tuple(v) for v in verts], [], [tuple(f) for f in faces])
    slot = {}
    for i, (name, albedo, colour, strength) in enumerate(MATERIALS):
        mesh.materials.append(make_material(name, albedo, colour, strength))
        slot[name] = i
    mesh.polygons.foreach_set("material_index", [slot[m] for m in mats])
    mesh.polygons.foreach_set("use_smooth", [False] * len(faces))
    mesh.update()
    assert len(mesh.polygons) == len(faces) and len(mesh.vertices) == len(verts)
    for p, f in zip(mesh.polygons, faces):  # from_pydata keeps our order
        assert list(p.vertices) == list(f)
    obj = bpy.data.objects.new("room", mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def add_probe_camera(name, location):
    data = bpy.data.cameras.new(name)
    data.clip_start = 0.001
    data.clip_end = 100.0
    data.type = "PANO"
    cy = data.cycles
    cy.panorama_type = "EQUIRECTANGULAR"
    cy.latitude_min, cy.latitude_max = -math.pi / 2, math.pi / 2
    cy.longitude_min, cy.longitude_max = -math.pi, math.pi
    obj = bpy.data.objects.new(name, data)
    bpy.context.scene.collection.objects.link(obj)
    obj.location = location
    obj.rotation_euler = Euler([math.radians(a) for a in EQUIRECT_ROTATION], "XYZ")
    return obj


RENDER_SETTINGS = {
    "engine": "Cycles CPU", "denoising": False, "adaptive_sampling": False, "seed": SEED,
    "animated_seed": False, "sample_clamp_direct": 0, "sample_clamp_indirect": 0,
    "max_bounces": 64, "diffuse_bounces": 64, "glossy_bounces": 0, "transmission_bounces": 0,
    "volume_bounces": 0, "light_sampling_threshold": 0, "pixel_filter": "box, 1 px",
    "film_exposure": 1.0, "world": "black (strength 0)", "exr": "half float RGB, PIZ (lossless)",
}


def configure_render(args):
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    cy = scene.cycles
    cy.device = "CPU"
    cy.use_adaptive_sampling = False  # uniform noise over the image
    cy.use_denoising = False          # denoisers bias ground truth
    cy.seed = SEED
    cy.use_animated_seed = False
    # A radiosity solution, not an artistic one: no clamping (the default indirect clamp of 10
    # would cut the lamps' light after one bounce), bounces enough that the truncated tail is
    # below half-float precision (0.82^64 ~ 3e-6), Russian roulette only (unbiased).
    cy.sample_clamp_direct = 0.0
    cy.sample_clamp_indirect = 0.0
    cy.max_bounces = 64
    cy.diffuse_bounces = 64
    cy.glossy_bounces = 0
    cy.transmission_bounces = 0
    cy.volume_bounces = 0
    cy.transparent_max_bounces = 8
    cy.blur_glossy = 0.0
    # Light samples below this contribution are terminated probabilistically; 0 keeps them all.
    cy.light_sampling_threshold = 0.0
    # A box filter of one pixel: each pixel is the average radiance over its own lat-long cell,
    # which is what Relume's solid-angle-weighted patch average assumes.
    cy.pixel_filter_type = "BOX"
    cy.filter_width = 1.0
    cy.film_exposure = 1.0
    scene.render.threads_mode = "FIXED"
    scene.render.threads = args.threads
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.render.use_persistent_data = False
    scene.view_settings.view_transform = "Standard"  # EXR stays linear; this only affects PNG
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    world = bpy.data.worlds.new("black")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0, 0, 0, 1)
    scene.world = world
    for attr in dir(scene.render):  # no date or time stamps in the files
        if attr.startswith("use_stamp"):
            setattr(scene.render, attr, False)
    image = scene.render.image_settings
    image.file_format = "OPEN_EXR"
    image.color_mode = "RGB"
    image.color_depth = "16"  # half float
    image.exr_codec = "PIZ"


def render_properties():
    """The settings as Blender holds them after configure_render, for the record."""
    scene = bpy.context.scene
    cy = scene.cycles
    names = ["use_adaptive_sampling", "use_denoising", "seed", "use_animated_seed",
             "sample_clamp_direct", "sample_clamp_indirect", "max_bounces", "diffuse_bounces",
             "glossy_bounces", "transmission_bounces", "volume_bounces",
             "transparent_max_bounces", "min_light_bounces", "light_sampling_threshold",
             "pixel_filter_type", "filter_width", "film_exposure", "sampling_pattern",
             "caustics_reflective", "caustics_refractive", "blur_glossy"]
    props = {n: getattr(cy, n) for n in names if hasattr(cy, n)}
    props["exr_codec"] = scene.render.image_settings.exr_codec
    props["color_depth"] = scene.render.image_settings.color_depth
    return {k: (round(v, 6) if isinstance(v, float) else v) for k, v in props.items()}


# --- What each probe sees: visible area fraction per material (ray casting) -------------------

def visible_fractions(verts, faces, mats, probe, spacing=0.05):
    tree = BVHTree.FromPolygons([tuple(v) for v in verts], [tuple(f) for f in faces],
                                epsilon=0.0)
    o = Vector(probe)
    seen = {m[0]: 0.0 for m in MATERIALS}
    total = {m[0]: 0.0 for m in MATERIALS}
    for fi, (f, m) in enumerate(zip(faces, mats)):
        a, b, d = (Vector(verts[f[i]]) for i in (0, 1, 3))
        eu, ev = b - a, d - a
        nu, nv = max(1, round(eu.length / spacing)), max(1, round(ev.length / spacing))
        w = eu.length * ev.length / (nu * nv)
        n = eu.cross(ev).normalized()
        for j in range(nv):
            for i in range(nu):
                p = a + eu * ((i + 0.5) / nu) + ev * ((j + 0.5) / nv)
                total[m] += w
                to_p = p - o
                dist = to_p.length
                if n.dot(-to_p) <= 0:
                    continue  # back-facing
                hit, _, _, hd = tree.ray_cast(o, to_p / dist, dist + 1e-3)
                if hit is not None and hd > dist - 1e-5:
                    seen[m] += w
    return {m: round(seen[m] / total[m], 4) if total[m] > 0 else 0.0 for m in seen}


# --- Reading the render back ------------------------------------------------------------------

class LatLong:
    def __init__(self, path):
        img = bpy.data.images.load(path)
        self.w, self.h = img.size
        self.px = array("f", [0.0]) * (self.w * self.h * 4)
        img.pixels.foreach_get(self.px)  # RGBA, bottom row first
        bpy.data.images.remove(img)

    def get(self, x, y):  # y from the top row, as in reconstruct/probe/latlong.h
        i = ((self.h - 1 - y) * self.w + x) * 4
        return self.px[i], self.px[i + 1], self.px[i + 2]

    def pixel_of(self, d):  # latlong.h: phi = atan2(x, y), u = phi / 2pi + 0.5, v = 0.5 - th/pi
        n = math.sqrt(dot(d, d))
        u = math.atan2(d[0], d[1]) / (2 * math.pi) + 0.5
        v = 0.5 - math.asin(max(-1.0, min(1.0, d[2] / n))) / math.pi
        return min(self.w - 1, int(u * self.w)), min(self.h - 1, int(v * self.h))

    def at_point(self, probe, p):
        return self.get(*self.pixel_of(sub(p, probe)))

    def patch_stats(self, probe, p, half):
        """Mean and relative noise per channel over (2 half + 1)^2 pixels around the image of
        world point p: plain relative std dev (includes the smooth shading gradient) and the
        high-pass estimate from second differences along rows, std(p - (left + right) / 2) /
        sqrt(1.5), which a linear gradient does not change."""
        cx, cy_ = self.pixel_of(sub(p, probe))
        out = []
        for c in range(3):
            vals, hp = [], []
            for y in range(cy_ - half, cy_ + half + 1):
                for x in range(cx - half, cx + half + 1):
                    vals.append(self.get(x, y)[c])
                    hp.append(self.get(x, y)[c] - 0.5 * (self.get(x - 1, y)[c]
                                                          + self.get(x + 1, y)[c]))
            mean = sum(vals) / len(vals)
            sd = math.sqrt(sum((v - mean) ** 2 for v in vals) / (len(vals) - 1))
            hpm = sum(hp) / len(hp)
            hsd = math.sqrt(sum((v - hpm) ** 2 for v in hp) / (len(hp) - 1)) / math.sqrt(1.5)
            out.append((mean, sd / mean, hsd / mean))
        return {"pixel": [cx, cy_], "size_px": 2 * half + 1,
                "mean": [round(o[0], 5) for o in out],
                "relative_std": [round(o[1], 4) for o in out],
                "relative_noise_highpass": [round(o[2], 4) for o in out]}

    def write_preview(self, path, exposure=2.0, step=1):
        w, h = self.w // step, self.h // step
        px = array("f", [0.0]) * (w * h * 4)

        def srgb(x):
            x = max(0.0, min(1.0, x * exposure))
            return 12.92 * x if x <= 0.0031308 else 1.055 * x ** (1 / 2.4) - 0.055

        for y in range(h):  # bottom row first, as Blender stores it
            for x in range(w):
                r, g, b = self.get(x * step, (h - 1 - y) * step)
                i = (y * w + x) * 4
                px[i], px[i + 1], px[i + 2], px[i + 3] = srgb(r), srgb(g), srgb(b), 1.0
        img = bpy.data.images.new("preview", w, h, alpha=False, float_buffer=False)
        img.pixels.foreach_set(px)
        img.filepath_raw = path
        img.file_format = "PNG"
        img.save()
        bpy.data.images.remove(img)


def rect_centre(name):
    _, _, lo, hi, _ = next(r for r in RECTS if r[0] == name)
    return tuple(0.5 * (a + b) for a, b in zip(lo, hi))


def checks(ll, probe):
    emitted = {m[0]: [round(c * m[3], 6) for c in m[2]] for m in MATERIALS if m[2] is not None}
    res = {}
    for name, mat in (("lamp_a", "lamp"), ("lamp_b", "lamp"), ("window", "window")):
        got = ll.at_point(probe, rect_centre(name))
        rel = max(abs(g / e - 1) for g, e in zip(got, emitted[mat]))
        res[name + "_centre_pixel"] = {"value": [round(g, 4) for g in got],
                                       "expected": emitted[mat], "max_relative_error":
                                       round(rel, 5)}
        # Half float: 2^-11 relative rounding; a pixel fully inside the emitter is noise free.
        assert rel < 2e-3, (name, got, emitted[mat])
    # The floor under lamp_a: brighter than a corner, and at least what the emitters light
    # directly (rho E_direct / pi, E_direct exact for unoccluded uniform polygons; nothing stands
    # between this point and the lamps or the window). The rest is interreflection, which must
    # be there (no clamp, enough bounces) but cannot be more than a few times the direct part.
    lamp = rect_centre("lamp_a")
    p = (lamp[0], lamp[1], 0.0)
    under = ll.patch_stats(probe, p, 2)["mean"]
    corner = ll.patch_stats(probe, (ROOM_X[0] + 0.15, ROOM_Y[0] + 0.15, 0.0), 2)["mean"]
    rho = next(m[1] for m in MATERIALS if m[0] == "floor")
    e_direct = direct_irradiance(p, (0.0, 0.0, 1.0))
    direct = [r * e / math.pi for r, e in zip(rho, e_direct)]
    ratio = [u / d for u, d in zip(under, direct)]
    res["floor_under_lamp_a"] = {
        "point": list(p), "radiance_5x5_px": under,
        "direct_irradiance": [round(e, 5) for e in e_direct],
        "direct_only_radiance": [round(d, 5) for d in direct],
        "radiance_over_direct_only": [round(r, 4) for r in ratio]}
    res["floor_corner_south_west_5x5_px"] = corner
    assert all(u > 1.2 * c for u, c in zip(under, corner)), (under, corner)
    assert all(1.05 < r < 4.0 for r in ratio), ratio
    return res


def polygon_irradiance(p, n, corners):
    """Irradiance at p (normal n) from a uniform Lambertian polygon of unit radiance, unoccluded
    and wholly in front of p: Lambert's formula, E = 1/2 sum_i angle_i (n . g_i), g_i the unit
    normal of the plane through p and edge i."""
    total = 0.0
    for i in range(len(corners)):
        a, b = sub(corners[i], p), sub(corners[(i + 1) % len(corners)], p)
        la, lb = math.sqrt(dot(a, a)), math.sqrt(dot(b, b))
        g = cross(a, b)
        lg = math.sqrt(dot(g, g))
        angle = math.acos(max(-1.0, min(1.0, dot(a, b) / (la * lb))))
        total += angle * dot(n, g) / lg
    return abs(total) / 2


def direct_irradiance(p, n):
    emitted = {m[0]: [c * m[3] for c in m[2]] for m in MATERIALS if m[2] is not None}
    e = [0.0, 0.0, 0.0]
    for name, support, lo, hi, mat in RECTS:
        if mat not in emitted:
            continue
        axis = next(s[1] for s in SHELL if s[0] == support)
        ua, va = in_plane_axes(axis)
        corners = []
        for u, v in ((lo[ua], lo[va]), (hi[ua], lo[va]), (hi[ua], hi[va]), (lo[ua], hi[va])):
            q = [0.0, 0.0, 0.0]
            q[axis], q[ua], q[va] = lo[axis], u, v
            corners.append(tuple(q))
        f = polygon_irradiance(p, n, corners)
        e = [x + f * r for x, r in zip(e, emitted[mat])]
    return e


# --- Main -------------------------------------------------------------------------------------

def main():
    args = parse_args()
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    verts, faces, mats = build_mesh()
    areas = material_areas(verts, faces, mats)
    write_obj(out, verts, faces, mats)
    print("mesh: %d vertices, %d faces, closed and oriented" % (len(verts), len(faces)))
    if args.geometry_only or bpy is None:
        for m, a in areas.items():
            print("  %-9s %8.4f m^2" % (m, a))
        return
    configure_render(args)
    build_blender_scene(verts, faces, mats)
    scene = bpy.context.scene
    probes_out = []
    previous = {}
    if args.reuse_renders or args.only is not None:
        truth_path = os.path.join(out, "truth.json")
        if os.path.exists(truth_path):
            with open(truth_path) as f:
                previous = {p["name"]: p for p in json.load(f)["probes"]}
    for name, position, size, samples_opt in PROBES:
        if name == "probe2" and args.no_probe2:
            continue
        reuse = args.reuse_renders or (args.only is not None and name not in args.only)
        if reuse and name not in previous:
            continue
        samples = previous[name]["samples"] if reuse else getattr(args, samples_opt)
        entry = {"name": name, "file": name + ".exr", "position": list(position),
                 "width": max(1, round(size[0] * args.scale)),
                 "height": max(1, round(size[1] * args.scale)),
                 "samples": samples,
                 "visible_area_fraction": visible_fractions(verts, faces, mats, position)}
        cam = add_probe_camera(name, position)
        scene.camera = cam
        scene.cycles.samples = samples
        scene.render.resolution_x, scene.render.resolution_y = entry["width"], entry["height"]
        path = os.path.join(out, entry["file"])
        scene.render.filepath = path
        if reuse:
            entry["render_seconds"] = previous[name]["render_seconds"]
            entry["render_threads"] = previous[name].get("render_threads", args.threads)
        else:
            entry["render_threads"] = args.threads
            start = time.time()
            bpy.ops.render.render(write_still=True)
            entry["render_seconds"] = round(time.time() - start, 1)
        print("%s %s (%d x %d, %d spp) in %.1f s" % ("reused" if reuse else "rendered", name,
                                                     entry["width"], entry["height"], samples,
                                                     entry["render_seconds"]), flush=True)
        ll = LatLong(path)
        entry["checks"] = checks(ll, position)
        half = max(2, round(8 * args.scale * size[0] / 1024))
        entry["noise"] = {  # flat walls far from edges, lit smoothly
            "wall_x1_east": ll.patch_stats(position, (ROOM_X[1], 0.9, 1.4), half),
            "wall_y1_north_left_of_window": ll.patch_stats(position, (-1.5, ROOM_Y[1], 1.2),
                                                           half),
            "ceiling_centre": ll.patch_stats(position, (0.3, 0.3, ROOM_HEIGHT), half),
            "floor": ll.patch_stats(position, (-0.3, 0.9, 0.0), half),
        }
        print(json.dumps(entry["noise"]), flush=True)
        if args.preview and name == "probe":
            ll.write_preview(args.preview, args.preview_exposure, args.preview_step)
        probes_out.append(entry)

    mat_list, room = describe_room(areas)
    truth = {
        "generator": "tools/blender/make_radiometry_room.py",
        "blender_version": bpy.app.version_string,
        "units": ("metres; radiance in Cycles units (the pixel value a camera sees); "
                  "Blender world frame = Relume world frame, Z up, origin on the floor below "
                  "the first probe"),
        "frames": {
            "probe_from_world": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
            "note": ("Every probe's frame is the world frame (no rotation): each probe*.exr is "
                     "directly a Relume lat-long map (reconstruct/probe/latlong.h: centre column +Y, "
                     "u = 0.75 is +X, top row +Z), taken at its probe's position."),
        },
        "probes": probes_out,
        "materials": mat_list,
        "room": room,
        "mesh": {"obj": "room.obj", "mtl": "room.mtl", "vertices": len(verts),
                 "faces": len(faces), "closed": True, "t_junctions": False,
                 "faces_per_material": {m[0]: mats.count(m[0]) for m in MATERIALS}},
        "render": dict(RENDER_SETTINGS, blender_properties=render_properties(),
                       samples={p["name"]: p["samples"] for p in probes_out},
                       seconds={p["name"]: p["render_seconds"] for p in probes_out},
                       threads={p["name"]: p["render_threads"] for p in probes_out}),
    }
    with open(os.path.join(out, "truth.json"), "w") as f:
        json.dump(truth, f, indent=2)
        f.write("\n")
    print("wrote", os.path.join(out, "truth.json"))


if __name__ == "__main__":  # blender -P runs it as __main__; make_augmentation_fixtures.py imports it
    main()
