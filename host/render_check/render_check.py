# lightcap render check: the Python that runs inside Blender (docs/exports.md "Render check in Blender").
#
#   blender -b --factory-startup --python render_check.py -- JOB.json
#
# JOB.json (lightcap.render_check_job/1, written by `lightcap render-check`) names the light sets (each a glTF
# file, imported with Blender's own glTF importer, and optionally an IES folder), the reference set (a diffuse floor
# of known albedo, a grey ball, a chrome ball) and the views: `floor`, an orthographic camera straight down on the
# floor, one pixel per floor cell, and optionally a camera node of the first glTF (the principal camera's view).
# For every set, path and light it renders one linear EXR with only that light on (one light at a time: Cycles 3.4
# picks one light per sample, so several lights in one render add light-selection noise; one point light on a
# Lambertian floor with the pixel filter at its minimum is noise-free). Paths:
#   gltf  the lights exactly as Blender's glTF importer makes them, except their radius: KHR_lights_punctual
#         lights are points and the importer leaves Blender's default 0.25 m sphere (set to `light_radius_m`)
#   ies   the same imported lights (position, orientation, energy) as point lights shaped by the IES file
#         <ies_dir>/<name>.ies through Cycles' IES texture node
# Writes <out_dir>/result.json: what the importer made of every light (position, beam axis, cone, energy), the
# views (the floor camera's footprint, the balls' circles in the view camera's pixels) and every EXR written.
# Any failure: one line "render_check.py: ..." on stderr and exit 1 (Blender's own exit code stays 0 otherwise).
import json
import math
import os
import sys
import traceback

import bpy
from mathutils import Vector

FORMAT = "lightcap.render_check_job/1"


def fail(message):
    sys.stderr.write("render_check.py: " + message + "\n")
    sys.stderr.flush()
    os._exit(1)


def reset_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.world = bpy.data.worlds.new("black")
    scene.world.use_nodes = True
    scene.world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    return scene


def configure_render(scene, job):
    c = scene.cycles
    c.samples = int(job["samples"])
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.seed = int(job.get("seed", 0))
    # Direct light on diffuse surfaces, one mirror bounce (the chrome ball reflects the lit floor and the grey
    # ball); no diffuse inter-reflection: deterministic, the quantity lightcap's illuminance model predicts.
    c.max_bounces = 1
    c.diffuse_bounces = 0
    c.glossy_bounces = 1
    c.transmission_bounces = 0
    c.transparent_max_bounces = 0
    c.volume_bounces = 0
    c.caustics_reflective = False
    c.caustics_refractive = False
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 0.0
    c.light_sampling_threshold = 0.0  # never drop a dim light sample at random
    c.pixel_filter_type = "BOX"
    c.filter_width = 0.01  # the pixel centre: the floor pixel is the floor point it names
    scene.render.film_transparent = False
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_mode = "RGB"
    scene.render.image_settings.color_depth = "32"
    scene.render.image_settings.exr_codec = "ZIP"
    scene.render.use_compositing = False
    scene.render.use_sequencer = False


def diffuse_material(name, albedo):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    nodes = m.node_tree.nodes
    nodes.clear()
    bsdf = nodes.new("ShaderNodeBsdfDiffuse")
    bsdf.inputs["Color"].default_value = (albedo, albedo, albedo, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.0  # Lambertian
    out = nodes.new("ShaderNodeOutputMaterial")
    m.node_tree.links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    return m


def mirror_material(name, reflectance):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    nodes = m.node_tree.nodes
    nodes.clear()
    bsdf = nodes.new("ShaderNodeBsdfGlossy")
    bsdf.distribution = "SHARP"
    bsdf.inputs["Color"].default_value = (reflectance, reflectance, reflectance, 1.0)
    out = nodes.new("ShaderNodeOutputMaterial")
    m.node_tree.links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    return m


def build_reference_set(scene, job):
    floor = job["floor"]
    cx, cy = floor["centre_m"]
    w, h = floor["size_m"]
    bpy.ops.mesh.primitive_plane_add(size=1.0, location=(cx, cy, 0.0))
    plane = bpy.context.active_object
    plane.name = "floor"
    plane.scale = (w + 2.0, h + 2.0, 1.0)  # past the floor camera's footprint
    plane.data.materials.append(diffuse_material("floor", floor["albedo"]))
    balls = []
    for b in job.get("balls", []):
        bpy.ops.mesh.primitive_uv_sphere_add(segments=96, ring_count=48, radius=b["radius_m"],
                                             location=tuple(b["centre_m"]))
        ball = bpy.context.active_object
        ball.name = "ball_" + b["id"]
        bpy.ops.object.shade_smooth()
        if b["material"] == "diffuse":
            ball.data.materials.append(diffuse_material(ball.name, b["albedo"]))
        else:
            ball.data.materials.append(mirror_material(ball.name, b["albedo"]))
        balls.append(ball)
    return balls


def floor_camera(scene, job):
    floor = job["floor"]
    cx, cy = floor["centre_m"]
    w, h = floor["size_m"]
    nx, ny = floor["pixels"]
    cam = bpy.data.cameras.new("floor_camera")
    cam.type = "ORTHO"
    cam.ortho_scale = max(w, h)
    cam.sensor_fit = "AUTO"
    cam.clip_start = 0.1
    cam.clip_end = 100.0
    obj = bpy.data.objects.new("floor_camera", cam)
    obj.location = (cx, cy, 20.0)  # looking down −Z: image x = world x, image up = world y
    obj.rotation_euler = (0.0, 0.0, 0.0)
    scene.collection.objects.link(obj)
    return obj, (nx, ny)


def import_gltf(path):
    before = set(bpy.data.objects)
    result = bpy.ops.import_scene.gltf(filepath=path)
    if "FINISHED" not in result:
        fail(path + ": Blender's glTF importer failed (" + str(result) + ")")
    return [o for o in bpy.data.objects if o not in before]


def beam_axis(obj):
    m = obj.matrix_world.to_3x3()
    return (m @ Vector((0.0, 0.0, -1.0))).normalized()


def light_record(obj):
    light = obj.data
    rec = {
        "name": obj.name,
        "type": light.type,
        "position_m": list(obj.matrix_world.translation),
        "direction": list(beam_axis(obj)),
        "energy_w": light.energy,
        "imported_radius_m": light.shadow_soft_size,
        "color": list(light.color),
    }
    if light.type == "SPOT":
        rec["spot_size_deg"] = math.degrees(light.spot_size)
        rec["spot_blend"] = light.spot_blend
        rec["outer_cone_deg"] = math.degrees(light.spot_size) / 2.0
        rec["inner_cone_deg"] = rec["outer_cone_deg"] * (1.0 - light.spot_blend)
    return rec


def ies_peak_candela(path):
    """I(0) of an IES LM-63 file with TILT=NONE: the first candela value times the multiplier."""
    with open(path) as f:
        text = f.read()
    at = text.find("TILT=NONE")
    if at < 0:
        fail(path + ": no TILT=NONE line")
    numbers = [float(x) for x in text[at + len("TILT=NONE"):].split()]
    multiplier, n_vertical, n_horizontal = numbers[2], int(numbers[3]), int(numbers[4])
    first_value = 10 + 3 + n_vertical + n_horizontal
    return multiplier * numbers[first_value]


def measure_ies_scale(job):
    """Cycles' IES texture output per candela of the file: a point light of 1 cd (4π/683 W) 1 m above the floor,
    shaped by an isotropic 1 cd IES file, one pixel straight below it; the floor's radiance ρ·E/π with E = Fac·1 lx
    gives Fac per candela (Blender: 683 lm per W, measured in docs/exports.md). 0.07066 in Blender 3.4.1
    (docs/exports.md): measured here so that the IES path gives the light the file's own candela whatever the
    Blender version does."""
    scene = reset_scene()
    configure_render(scene, job)
    albedo = 0.5
    bpy.ops.mesh.primitive_plane_add(size=4.0, location=(0.0, 0.0, 0.0))
    bpy.context.active_object.data.materials.append(diffuse_material("floor", albedo))
    ies_file = os.path.join(job["out_dir"], "isotropic_1cd.ies")
    with open(ies_file, "w") as f:
        f.write("IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 3 1 1 2 0 0 0\n1 1 0\n0 90 180\n0\n1 1 1\n")
    data = bpy.data.lights.new("unit", type="POINT")
    data.energy = 4.0 * math.pi / 683.0
    data.shadow_soft_size = 0.0
    shape_with_ies(data, ies_file, 1.0)
    light = bpy.data.objects.new("unit", data)
    light.location = (0.0, 0.0, 1.0)
    scene.collection.objects.link(light)
    cam = bpy.data.cameras.new("c")
    cam.type = "ORTHO"
    cam.ortho_scale = 0.01
    cam_obj = bpy.data.objects.new("c", cam)
    cam_obj.location = (0.0, 0.0, 5.0)
    scene.collection.objects.link(cam_obj)
    file = os.path.join(job["out_dir"], "ies_scale.exr")
    render(scene, cam_obj, (1, 1), file)
    image = bpy.data.images.load(file)
    radiance = image.pixels[0]
    os.remove(file)
    os.remove(ies_file)
    scale = radiance * math.pi * 683.0 / albedo  # E in W/m², ×683 lm/W: lux of a 1 cd light at 1 m
    if not scale > 0:
        fail("Cycles' IES texture gave no light (Fac per candela " + str(scale) + ")")
    return scale


def shape_with_ies(data, ies_file, strength):
    """The light's emission strength = strength × Cycles' IES texture of ies_file (oriented along its −Z)."""
    data.use_nodes = True
    tree = data.node_tree
    emission = tree.nodes.get("Emission")
    ies = tree.nodes.new("ShaderNodeTexIES")
    ies.mode = "EXTERNAL"
    ies.filepath = ies_file
    ies.inputs["Strength"].default_value = strength
    tree.links.new(ies.outputs["Fac"], emission.inputs["Strength"])


def ies_light(scene, spot_obj, ies_file, fac_per_candela):
    """A point light at spot_obj's place and orientation (IES nadir = the light's −Z = the spot's beam axis), its
    energy the spot's, its emission shaped by the IES file and scaled to 1 at the file's peak: the light then sends
    the file's candela (I(0) = the glTF intensity, the same number in lightcap's exports)."""
    data = bpy.data.lights.new(spot_obj.name + "_ies", type="POINT")
    data.energy = spot_obj.data.energy
    data.shadow_soft_size = spot_obj.data.shadow_soft_size
    data.color = spot_obj.data.color
    shape_with_ies(data, ies_file, 1.0 / (fac_per_candela * ies_peak_candela(ies_file)))
    obj = bpy.data.objects.new(spot_obj.name + "_ies", data)
    obj.matrix_world = spot_obj.matrix_world.copy()
    scene.collection.objects.link(obj)
    return obj


def ball_circles(scene, cam_obj, balls, width, height):
    """Each ball's silhouette in the view camera's pixels (x right, y down from the top-left corner): the centre
    and the radius of the circle through the projected limb (exact for a sphere seen on the axis, an ellipse
    elsewhere: `radius_px` is the smallest semi-axis, so a disc of that radius lies inside the silhouette)."""
    from bpy_extras.object_utils import world_to_camera_view
    out = []
    cam_pos = cam_obj.matrix_world.translation
    for ball in balls:
        c = ball.matrix_world.translation
        r = ball.dimensions.x / 2.0
        p = world_to_camera_view(scene, cam_obj, c)
        to_cam = (cam_pos - c).normalized()
        side = to_cam.cross(Vector((0.0, 0.0, 1.0)))
        if side.length < 1e-6:
            side = to_cam.cross(Vector((1.0, 0.0, 0.0)))
        side.normalize()
        up = side.cross(to_cam).normalized()
        radii = []
        for axis in (side, up):
            q = world_to_camera_view(scene, cam_obj, c + axis * r)
            radii.append(math.hypot((q.x - p.x) * width, (q.y - p.y) * height))
        out.append({"id": ball.name[len("ball_"):], "centre_px": [p.x * width, (1.0 - p.y) * height],
                    "radius_px": min(radii), "distance_m": (cam_pos - c).length})
    return out


def render(scene, cam_obj, size, path):
    scene.camera = cam_obj
    scene.render.resolution_x, scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    scene.render.pixel_aspect_x = scene.render.pixel_aspect_y = 1.0
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    if not os.path.isfile(path):
        fail(path + ": Cycles wrote no image")


def run_set(job, light_set, result):
    scene = reset_scene()
    configure_render(scene, job)
    balls = build_reference_set(scene, job)
    floor_cam, floor_size = floor_camera(scene, job)
    imported = import_gltf(light_set["gltf"])
    lights = sorted([o for o in imported if o.type == "LIGHT"], key=lambda o: o.name)
    cameras = {o.name: o for o in imported if o.type == "CAMERA"}
    radius = job.get("light_radius_m")
    records = [light_record(o) for o in lights]
    if radius is not None:
        for o in lights:
            o.data.shadow_soft_size = radius
    entry = {"id": light_set["id"], "gltf": light_set["gltf"], "lights": records, "cameras": sorted(cameras),
             "renders": []}
    views = [("floor", floor_cam, floor_size)]
    view = job.get("view")
    if view and balls:
        cam = cameras.get(view["camera"])
        if cam is None:
            fail(light_set["gltf"] + ": no camera node '" + view["camera"] + "' (cameras: " +
                 ", ".join(sorted(cameras)) + ")")
        # The importer sets the vertical field of view (sensor fit VERTICAL); the job's size keeps the camera's
        # aspect ratio.
        w, h = int(view["size_px"][0]), int(view["size_px"][1])
        views.append((view["camera"], cam, (w, h)))
        scene.render.resolution_x, scene.render.resolution_y = w, h
        entry["view"] = {"camera": view["camera"], "size_px": [w, h], "yfov_deg": math.degrees(cam.data.angle_y),
                         "sensor_fit": cam.data.sensor_fit, "position_m": list(cam.matrix_world.translation),
                         "balls": ball_circles(scene, cam, balls, w, h)}
    paths = light_set.get("paths", ["gltf"])
    shaped = {}
    if "ies" in paths:
        for o in lights:
            ies_file = os.path.join(light_set["ies_dir"], o.name + ".ies")
            if not os.path.isfile(ies_file):
                fail(ies_file + ": no IES file for light " + o.name)
            shaped[o.name] = ies_light(scene, o, ies_file, result["ies_fac_per_candela"])
    all_lights = lights + list(shaped.values())
    for path in paths:
        for o in lights:
            on = shaped[o.name] if path == "ies" else o
            for x in all_lights:
                x.hide_render = x is not on
            for view_name, cam, size in views:
                for b in balls:  # the floor view sees the floor alone (no ball, no ball's shadow)
                    b.hide_render = view_name == "floor"
                file = os.path.join(job["out_dir"], "%s_%s_%s_%s.exr" % (light_set["id"], path, view_name, o.name))
                render(scene, cam, size, file)
                entry["renders"].append({"path": path, "view": view_name, "light": o.name, "file": file,
                                         "size_px": list(size)})
    result["sets"].append(entry)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 1:
        fail("usage: blender -b --factory-startup --python render_check.py -- JOB.json")
    try:
        with open(argv[0]) as f:
            job = json.load(f)
    except (OSError, ValueError) as e:
        fail(argv[0] + ": " + str(e))
    if job.get("format") != FORMAT:
        fail(argv[0] + ": format: expected " + FORMAT)
    os.makedirs(job["out_dir"], exist_ok=True)
    result = {"format": "lightcap.render_check_result/1", "blender_version": bpy.app.version_string,
              "usd_available": bool(bpy.app.build_options.usd), "sets": []}
    floor = job["floor"]
    result["floor"] = {"centre_m": floor["centre_m"], "size_m": floor["size_m"], "pixels": floor["pixels"]}
    if any("ies" in s.get("paths", []) for s in job["sets"]):
        result["ies_fac_per_candela"] = measure_ies_scale(job)
    for light_set in job["sets"]:
        run_set(job, light_set, result)
    tmp = os.path.join(job["out_dir"], "result.json.tmp")
    with open(tmp, "w") as f:
        json.dump(result, f, indent=1)
    os.replace(tmp, os.path.join(job["out_dir"], "result.json"))


try:
    main()
except SystemExit:
    raise
except Exception as e:  # one line for the C++ caller; the trace for a bug report
    traceback.print_exc()
    fail("internal error: " + type(e).__name__ + ": " + str(e).splitlines()[0] if str(e) else type(e).__name__)
