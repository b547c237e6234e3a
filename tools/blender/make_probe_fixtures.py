"""Renders the mirror-ball ground-truth fixtures with Blender Cycles (DESIGN.md section 5).

A closed box room with Lambertian walls, an emissive window and ceiling lamp, a door, coloured
stripes and boxes, and a perfect chrome sphere. Three cameras see it:
  mirror_ortho.exr        an orthographic camera looking at the sphere horizontally (512 x 512)
  mirror_perspective.exr  a pinhole camera on the same axis, 1 m away, 20 degrees vertical fov
  equirect.exr            an equirectangular panorama at the sphere's centre, the sphere hidden
                          from camera rays: the ground-truth lat-long map (1024 x 512)
plus probe_fixtures.json, a sidecar with every parameter the test needs.

Frames (measured with markers at known world directions, see README.md): Cycles' equirect
camera shows its view direction (local -Z) at the centre column, its local +X at u = 0.75 and
its local +Y at the top row. Rotated to look along world +Y with +Z up, it renders exactly
Relume's lat-long map (reconstruct/probe/latlong.h) with probe frame == Blender world frame.

Run headless (takes a few minutes on 2 cores):
  blender -b --factory-startup -P tools/blender/make_probe_fixtures.py -- \
      --out tests/fixtures/blender [--samples 256] [--scale 1.0] [--threads 2]
"""

import argparse
import json
import math
import os
import sys
import time

import bpy
from mathutils import Euler, Vector

# --- The scene, in Blender world coordinates (metres, Z up). Origin on the floor below the ball.
ROOM_MIN = (-2.9, -1.6, 0.0)
ROOM_MAX = (2.1, 2.4, 2.7)
SPHERE_CENTRE = (0.0, 0.0, 1.3)
SPHERE_RADIUS = 0.1
# Chrome reflects about 0.6-0.8 of the light; below 1 the ball's rim, which reflects what lies
# just behind the ball, is darker than the background there, as in real photographs, so the
# silhouette can be found. The test divides the ball images by it before converting.
SPHERE_REFLECTANCE = 0.7

ORTHO_SIZE = 512
ORTHO_BALL_RADIUS_PX = 224.0  # chosen; ortho_scale follows
ORTHO_CAMERA_DISTANCE = 0.5   # any distance gives the same orthographic image
PERSP_SIZE = 512
PERSP_FOV_Y_DEG = 20.0
PERSP_DISTANCE = 1.0          # camera centre to sphere centre
EQUIRECT_SIZE = (1024, 512)

# Cameras' Euler rotations (XYZ, degrees). Blender cameras look along local -Z, up local +Y.
BALL_CAMERA_ROTATION = (90.0, 0.0, -90.0)  # looks along world +X, image right = world -Y
EQUIRECT_ROTATION = (90.0, 0.0, 0.0)       # looks along world +Y (centre column), up +Z

WALLS = {  # name: (albedo, axis, side) side 0 = min plane, 1 = max plane
    "wall_west": ((0.70, 0.60, 0.45), 0, 0),   # x = -2.9, seen at the ball's centre
    "wall_east": ((0.45, 0.60, 0.45), 0, 1),   # x = +2.1, behind the ball (blind spot)
    "wall_south": ((0.70, 0.45, 0.45), 1, 0),  # y = -1.6, with the door
    "wall_north": ((0.45, 0.50, 0.70), 1, 1),  # y = +2.4, with the window (panorama centre)
    "floor": ((0.35, 0.25, 0.15), 2, 0),
    "ceiling": ((0.85, 0.85, 0.85), 2, 1),
}

# Rectangles on walls: (name, axis, plane coordinate, (a0, a1), (b0, b1), kind, colour, strength)
# where (a, b) are the two remaining axes in increasing order.
RECTS = [
    ("window", 1, 2.39, (-1.2, 0.3), (0.9, 2.1), "emit", (0.80, 0.90, 1.00), 6.0),
    ("mullion_v", 1, 2.385, (-0.5, -0.4), (0.9, 2.1), "diffuse", (0.05, 0.05, 0.05), 0.0),
    ("mullion_h", 1, 2.385, (-1.2, 0.3), (1.45, 1.55), "diffuse", (0.05, 0.05, 0.05), 0.0),
    ("lamp", 2, 2.69, (0.5, 1.0), (0.3, 0.8), "emit", (1.00, 0.85, 0.60), 25.0),
    ("door", 1, -1.59, (0.4, 1.3), (0.0, 2.05), "diffuse", (0.25, 0.12, 0.05), 0.0),
    ("picture", 0, -2.89, (-0.4, 0.4), (1.0, 1.6), "diffuse", (0.90, 0.80, 0.10), 0.0),
    ("picture_inner", 0, -2.885, (-0.25, 0.25), (1.1, 1.5), "diffuse", (0.10, 0.15, 0.60), 0.0),
    ("stripe_red", 0, -2.89, (0.8, 1.0), (0.0, 2.7), "diffuse", (0.80, 0.10, 0.10), 0.0),
    ("stripe_green", 0, -2.89, (-1.2, -1.0), (0.0, 2.7), "diffuse", (0.10, 0.70, 0.15), 0.0),
    ("dado", 0, 2.09, (-1.6, 2.4), (0.8, 0.9), "diffuse", (0.10, 0.10, 0.40), 0.0),
]

BOXES = [  # name, min, max, albedo
    ("box_red", (0.6, -1.2, 0.0), (1.2, -0.6, 0.5), (0.80, 0.15, 0.10)),
    ("box_blue", (-1.8, 0.8, 0.0), (-1.2, 1.6, 0.8), (0.10, 0.20, 0.80)),
    ("box_green", (-0.9, -1.4, 0.0), (-0.5, -1.0, 0.4), (0.15, 0.70, 0.20)),
]


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--samples", type=int, default=256, help="samples per pixel")
    p.add_argument("--scale", type=float, default=1.0, help="resolution scale (quick tests)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--only", nargs="*", default=None, help="render only these cameras")
    return p.parse_args(argv)


# --- Materials --------------------------------------------------------------------------------

def _material(name, build):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    nt = m.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    nt.links.new(build(nt).outputs[0], out.inputs["Surface"])
    return m


def diffuse_material(name, rgb):
    def build(nt):
        n = nt.nodes.new("ShaderNodeBsdfDiffuse")
        n.inputs["Color"].default_value = (*rgb, 1.0)
        n.inputs["Roughness"].default_value = 0.0  # Lambertian, not Oren-Nayar
        return n
    return _material(name, build)


def emission_material(name, rgb, strength):
    def build(nt):
        n = nt.nodes.new("ShaderNodeEmission")
        n.inputs["Color"].default_value = (*rgb, 1.0)
        n.inputs["Strength"].default_value = strength
        return n
    return _material(name, build)


def mirror_material(name, reflectance):
    # Glossy BSDF with the Sharp distribution: a perfect mirror of constant reflectance (no
    # Fresnel term, so every direction is scaled alike).
    def build(nt):
        n = nt.nodes.new("ShaderNodeBsdfGlossy")
        n.distribution = "SHARP"
        n.inputs["Color"].default_value = (reflectance, reflectance, reflectance, 1.0)
        n.inputs["Roughness"].default_value = 0.0
        return n
    return _material(name, build)


# --- Geometry ---------------------------------------------------------------------------------

def add_mesh(name, verts, faces, material):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    mesh.update()
    mesh.materials.append(material)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def axis_quad(axis, coord, a_range, b_range):
    a_axis, b_axis = [i for i in range(3) if i != axis]
    verts = []
    for a, b in ((a_range[0], b_range[0]), (a_range[1], b_range[0]), (a_range[1], b_range[1]),
                 (a_range[0], b_range[1])):
        v = [0.0, 0.0, 0.0]
        v[axis], v[a_axis], v[b_axis] = coord, a, b
        verts.append(tuple(v))
    return verts, [(0, 1, 2, 3)]


def add_box(name, lo, hi, material):
    verts = [(x, y, z) for z in (lo[2], hi[2]) for y in (lo[1], hi[1]) for x in (lo[0], hi[0])]
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    return add_mesh(name, verts, faces, material)


def add_sphere(name, centre, radius, material):
    # A one-point point cloud from geometry nodes: Cycles renders it as an analytic sphere, so
    # the reflection has no tessellation facets.
    obj = add_mesh(name, [], [], material)
    obj.location = centre
    ng = bpy.data.node_groups.new(name + "_points", "GeometryNodeTree")
    ng.outputs.new("NodeSocketGeometry", "Geometry")
    points = ng.nodes.new("GeometryNodePoints")
    points.inputs["Count"].default_value = 1
    points.inputs["Position"].default_value = (0.0, 0.0, 0.0)
    points.inputs["Radius"].default_value = radius
    set_mat = ng.nodes.new("GeometryNodeSetMaterial")
    set_mat.inputs["Material"].default_value = material
    out = ng.nodes.new("NodeGroupOutput")
    ng.links.new(points.outputs["Geometry"], set_mat.inputs["Geometry"])
    ng.links.new(set_mat.outputs["Geometry"], out.inputs[0])
    mod = obj.modifiers.new("points", "NODES")
    mod.node_group = ng
    return obj


def build_scene():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    for name, (albedo, axis, side) in WALLS.items():
        a_axis, b_axis = [i for i in range(3) if i != axis]
        coord = (ROOM_MIN, ROOM_MAX)[side][axis]
        verts, faces = axis_quad(axis, coord, (ROOM_MIN[a_axis], ROOM_MAX[a_axis]),
                                 (ROOM_MIN[b_axis], ROOM_MAX[b_axis]))
        add_mesh(name, verts, faces, diffuse_material(name, albedo))
    for name, axis, coord, a_range, b_range, kind, rgb, strength in RECTS:
        mat = (emission_material(name, rgb, strength) if kind == "emit"
               else diffuse_material(name, rgb))
        verts, faces = axis_quad(axis, coord, a_range, b_range)
        add_mesh(name, verts, faces, mat)
    for name, lo, hi, albedo in BOXES:
        add_box(name, lo, hi, diffuse_material(name, albedo))
    return add_sphere("chrome_ball", SPHERE_CENTRE, SPHERE_RADIUS, mirror_material("chrome", SPHERE_REFLECTANCE))


def add_camera(name, location, rotation_deg):
    data = bpy.data.cameras.new(name)
    data.clip_start = 0.01
    data.clip_end = 20.0
    obj = bpy.data.objects.new(name, data)
    bpy.context.scene.collection.objects.link(obj)
    obj.location = location
    obj.rotation_euler = Euler([math.radians(a) for a in rotation_deg], "XYZ")
    return obj


def ball_camera_axis():
    m = Euler([math.radians(a) for a in BALL_CAMERA_ROTATION], "XYZ").to_matrix()
    return -m.col[2], m.col[0], m.col[1]  # forward, image right, image up (world)


def build_cameras():
    forward, _, _ = ball_camera_axis()
    c = Vector(SPHERE_CENTRE)
    ortho = add_camera("mirror_ortho", c - ORTHO_CAMERA_DISTANCE * forward, BALL_CAMERA_ROTATION)
    ortho.data.type = "ORTHO"
    ortho.data.sensor_fit = "AUTO"
    ortho.data.ortho_scale = SPHERE_RADIUS * ORTHO_SIZE / ORTHO_BALL_RADIUS_PX
    persp = add_camera("mirror_perspective", c - PERSP_DISTANCE * forward, BALL_CAMERA_ROTATION)
    persp.data.type = "PERSP"
    persp.data.sensor_fit = "VERTICAL"
    persp.data.angle_y = math.radians(PERSP_FOV_Y_DEG)
    pano = add_camera("equirect", c, EQUIRECT_ROTATION)
    pano.data.type = "PANO"
    pano.data.cycles.panorama_type = "EQUIRECTANGULAR"
    return {"mirror_ortho": (ortho, (ORTHO_SIZE, ORTHO_SIZE)),
            "mirror_perspective": (persp, (PERSP_SIZE, PERSP_SIZE)),
            "equirect": (pano, EQUIRECT_SIZE)}


def configure_render(args):
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    cy = scene.cycles
    cy.device = "CPU"
    cy.samples = args.samples
    cy.use_adaptive_sampling = False  # uniform noise over the image
    cy.use_denoising = False          # denoisers bias ground truth
    cy.seed = 1
    cy.use_animated_seed = False
    cy.sample_clamp_direct = 0.0      # no clamping: the mirror sees lamps through an
    cy.sample_clamp_indirect = 0.0    # "indirect" (glossy) bounce, which clamps by default
    cy.blur_glossy = 0.0
    # The mirror ball adds one glossy bounce before the diffuse ones: cap diffuse bounces (not
    # the total) so both photographs and the panorama see the same light transport.
    cy.diffuse_bounces = 3
    cy.glossy_bounces = 4
    cy.transmission_bounces = 0
    cy.volume_bounces = 0
    cy.transparent_max_bounces = 4
    cy.max_bounces = 8
    # Light reflected by the small ball onto the walls is a negligible caustic that only adds
    # fireflies; leaving it out is the same bias in all three renders.
    cy.caustics_reflective = False
    cy.caustics_refractive = False
    cy.pixel_filter_type = "BLACKMAN_HARRIS"
    cy.filter_width = 1.5
    scene.render.threads_mode = "FIXED"
    scene.render.threads = args.threads
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    # Persistent data drops the geometry-nodes sphere from the second render on (Blender 3.4).
    scene.render.use_persistent_data = False
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    world = bpy.data.worlds.new("black")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    scene.world = world
    # No date or render-time stamps in the files: reruns differ only where the pixels do.
    for attr in dir(scene.render):
        if attr.startswith("use_stamp"):
            setattr(scene.render, attr, False)
    fmt = scene.render.image_settings
    fmt.file_format = "OPEN_EXR"
    fmt.color_mode = "RGB"
    fmt.color_depth = "16"
    fmt.exr_codec = "ZIP"


# --- Parallax: the ball reflects from its surface, the panorama looks from its centre ---------

def room_exit(origin, d):
    """Distance along d (unit) from a point inside the room box to its walls."""
    t_best = math.inf
    for i in range(3):
        if abs(d[i]) < 1e-12:
            continue
        t = ((ROOM_MAX[i] if d[i] > 0 else ROOM_MIN[i]) - origin[i]) / d[i]
        t_best = min(t_best, t)
    return t_best


def parallax_stats(camera_kind, steps=96):
    """Angle between the direction a ball pixel reflects and the direction from the ball's centre
    to the wall point it sees, over the ball's image (outside the 20-degree blind spot)."""
    forward, right, up = ball_camera_axis()
    c = Vector(SPHERE_CENTRE)
    cam = c - PERSP_DISTANCE * forward
    tan_half = math.tan(math.radians(PERSP_FOV_Y_DEG) / 2)
    angles = []
    for j in range(steps):
        for i in range(steps):
            sx, sy = 2 * (i + 0.5) / steps - 1, 2 * (j + 0.5) / steps - 1
            if camera_kind == "ortho":
                if sx * sx + sy * sy >= 1:
                    continue
                o = c + SPHERE_RADIUS * (sx * right + sy * up) - 2 * forward
                v = forward
            else:
                alpha = math.asin(SPHERE_RADIUS / PERSP_DISTANCE)
                o = cam
                v = (forward + math.tan(alpha) * (sx * right + sy * up)).normalized()
            # Ray/sphere intersection (nearest hit).
            oc = o - c
            b = oc.dot(v)
            disc = b * b - (oc.dot(oc) - SPHERE_RADIUS ** 2)
            if disc <= 0:
                continue
            p = o + (-b - math.sqrt(disc)) * v
            n = (p - c).normalized()
            d = v - 2 * v.dot(n) * n
            if math.degrees(d.angle(forward)) < 20.0:
                continue
            q = p + room_exit(p, d) * d
            angles.append(math.degrees(d.angle(q - c)))
    angles.sort()
    return {"mean_deg": sum(angles) / len(angles), "p95_deg": angles[int(0.95 * len(angles))],
            "max_deg": angles[-1]}


# --- Main -------------------------------------------------------------------------------------

def main():
    args = parse_args()
    os.makedirs(args.out, exist_ok=True)
    configure_render(args)
    ball = build_scene()
    cameras = build_cameras()
    scene = bpy.context.scene
    timings = {}
    for name, (cam, size) in cameras.items():
        if args.only and name not in args.only:
            continue
        scene.camera = cam
        scene.render.resolution_x = max(1, round(size[0] * args.scale))
        scene.render.resolution_y = max(1, round(size[1] * args.scale))
        # The panorama is taken at the ball's centre: hide the ball from camera rays only, so
        # it still shadows and reflects for the rest of the light transport as in the photos.
        ball.visible_camera = name != "equirect"
        scene.render.filepath = os.path.join(os.path.abspath(args.out), name + ".exr")
        start = time.time()
        bpy.ops.render.render(write_still=True)
        timings[name] = round(time.time() - start, 1)
        print("rendered %s in %.1f s" % (name, timings[name]), flush=True)

    forward, right, up = ball_camera_axis()
    # probe_from_mapping: columns are the mirror-ball native axes (+X image right, +Y the
    # camera's view direction, +Z image up) in the probe frame, which is Blender's world frame.
    def clean(v):  # exact axes: drop float noise such as -4.4e-8 from cos(90 degrees)
        return [round(float(x), 6) + 0.0 for x in v]
    native_axes = [clean(right), clean(forward), clean(up)]
    alpha = math.asin(SPHERE_RADIUS / PERSP_DISTANCE)
    persp_radius_px = (math.tan(alpha) / math.tan(math.radians(PERSP_FOV_Y_DEG) / 2)
                       * PERSP_SIZE / 2)
    s = args.scale
    sidecar = {
        "generator": "tools/blender/make_probe_fixtures.py",
        "blender_version": bpy.app.version_string,
        "units": "metres; Blender world frame, Z up",
        "frames": {
            "probe_from_world": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
            "note": ("The probe frame of reconstruct/probe/latlong.h is Blender's world frame: "
                     "equirect.exr is directly a Relume lat-long map (centre column +Y, "
                     "u = 0.75 is +X, top row +Z)."),
            "mirror_ball_native_axes_in_probe": {
                "x_image_right": native_axes[0], "y_view_direction": native_axes[1],
                "z_image_up": native_axes[2]},
            "probe_from_mapping_columns": native_axes,
        },
        "sphere": {"centre": list(SPHERE_CENTRE), "radius": SPHERE_RADIUS,
                   "reflectance": SPHERE_REFLECTANCE,
                   "material": "Glossy BSDF, Sharp, grey: a perfect mirror, no Fresnel term"},
        "room": {"min": list(ROOM_MIN), "max": list(ROOM_MAX),
                 "walls": {k: {"albedo": list(v[0])} for k, v in WALLS.items()},
                 "rects": [{"name": r[0], "axis": r[1], "coord": r[2], "a": list(r[3]),
                            "b": list(r[4]), "kind": r[5], "colour": list(r[6]),
                            "strength": r[7]} for r in RECTS],
                 "boxes": [{"name": b[0], "min": list(b[1]), "max": list(b[2]),
                            "albedo": list(b[3])} for b in BOXES]},
        "mirror_ortho": {
            "file": "mirror_ortho.exr", "width": round(ORTHO_SIZE * s),
            "height": round(ORTHO_SIZE * s),
            "camera_location": clean(cameras["mirror_ortho"][0].location),
            "camera_rotation_euler_xyz_deg": list(BALL_CAMERA_ROTATION),
            "ortho_scale": SPHERE_RADIUS * ORTHO_SIZE / ORTHO_BALL_RADIUS_PX,
            "circle": {"centre": [ORTHO_SIZE * s / 2, ORTHO_SIZE * s / 2],
                       "radius": ORTHO_BALL_RADIUS_PX * s}},
        "mirror_perspective": {
            "file": "mirror_perspective.exr", "width": round(PERSP_SIZE * s),
            "height": round(PERSP_SIZE * s),
            "camera_location": clean(cameras["mirror_perspective"][0].location),
            "camera_rotation_euler_xyz_deg": list(BALL_CAMERA_ROTATION),
            "fov_y_deg": PERSP_FOV_Y_DEG, "distance": PERSP_DISTANCE,
            "ball_half_angle_deg": math.degrees(alpha),
            "circle": {"centre": [PERSP_SIZE * s / 2, PERSP_SIZE * s / 2],
                       "radius": persp_radius_px * s}},
        "equirect": {
            "file": "equirect.exr", "width": round(EQUIRECT_SIZE[0] * s),
            "height": round(EQUIRECT_SIZE[1] * s),
            "camera_location": list(SPHERE_CENTRE),
            "camera_rotation_euler_xyz_deg": list(EQUIRECT_ROTATION),
            "ball_hidden_from_camera_rays": True},
        "render": {"engine": "Cycles CPU", "samples": args.samples, "denoising": False,
                   "adaptive_sampling": False, "seed": 1, "clamp": 0,
                   "diffuse_bounces": 3, "glossy_bounces": 4, "max_bounces": 8, "caustics": False,
                   "pixel_filter": "Blackman-Harris 1.5 px", "exr": "half RGB, ZIP",
                   "seconds": timings},
        "parallax": {
            "note": ("Angle between the direction a ball pixel reflects and the direction from "
                     "the ball's centre to the wall point it sees (the panorama's view), outside "
                     "the 20-degree blind spot; small boxes ignored."),
            "mirror_ortho": parallax_stats("ortho"),
            "mirror_perspective": parallax_stats("persp")},
    }
    with open(os.path.join(args.out, "probe_fixtures.json"), "w") as f:
        json.dump(sidecar, f, indent=2)
        f.write("\n")
    print("wrote", os.path.join(args.out, "probe_fixtures.json"), json.dumps(sidecar["parallax"]))


main()
