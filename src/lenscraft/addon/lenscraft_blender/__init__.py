"""LensCraft for Blender: import a lenscraft.trajectory file as an animated camera, or film a
shot with a running ``lenscraft serve`` and key the answer. Blender's Python has no
lenscraft (nor torch): this add-on never imports it and talks to the service over HTTP.

Axes: LensCraft's world is +Y up; Blender's is Z up. A point (x, y, z) goes to (x, -z, y)
(``lenscraft.formats.conventions.ZUP_FROM_WORLD``); a camera's rotation is turned with the
world (both cameras look down local -Z with +Y up). Frame i of the file is Blender frame
i + 1; the scene's fps is ``fps / fps_base`` exactly; keys are LINEAR.
"""

import json
import urllib.error
import urllib.request

import bpy
from bpy.props import (
    BoolProperty,
    EnumProperty,
    FloatProperty,
    IntProperty,
    PointerProperty,
    StringProperty,
)
from bpy_extras.io_utils import ImportHelper
from mathutils import Euler, Matrix, Quaternion, Vector

bl_info = {
    "name": "LensCraft",
    "author": "LensCraft",
    "version": (0, 1, 0),
    "blender": (4, 2, 0),
    "location": "View3D > Sidebar > LensCraft; File > Import > LensCraft trajectory",
    "description": "Camera trajectories from shot descriptions: import lenscraft.trajectory files "
                   "or film a shot with a running `lenscraft serve`",
    "category": "Animation",
}

FORMAT_NAME = "lenscraft.trajectory"
FRAME_START = 1
CAMERA_NAME = "LensCraftCamera"
SUBJECT_NAME = "LensCraftSubject"
MARKER_PREFIX = "LensCraft "
DEFAULT_URL = "http://127.0.0.1:8765"
#: our +Y-up world -> Blender's Z-up world: (x, y, z) -> (x, -z, y)
ZUP_FROM_WORLD = Matrix(((1.0, 0.0, 0.0), (0.0, 0.0, -1.0), (0.0, 1.0, 0.0)))


# --- the conversion (the same math as lenscraft.formats.conventions) ------------------------


def blender_point(p):
    """A point [x, y, z] of our world -> Blender's."""
    return Vector((p[0], -p[2], p[1]))


def world_point(v):
    """A Blender point -> ours: (x, y, z) -> (x, z, -y)."""
    return [v[0], v[2], -v[1]]


def blender_rotation(quat_xyzw):
    """A world_from_camera quaternion [x, y, z, w] -> the rotation matrix in Blender's world."""
    x, y, z, w = quat_xyzw
    return ZUP_FROM_WORLD @ Quaternion((w, x, y, z)).normalized().to_matrix()


def _fcurves(idblock):
    """The F-curves animating ``idblock`` (legacy actions before Blender 4.4, slotted after)."""
    ad = idblock.animation_data
    if ad is None or ad.action is None:
        return []
    if not getattr(ad.action, "is_action_layered", False) and hasattr(ad.action, "fcurves"):
        return list(ad.action.fcurves)
    from bpy_extras import anim_utils

    bag = anim_utils.action_get_channelbag_for_slot(ad.action, ad.action_slot)
    return list(bag.fcurves) if bag else []


def _key(idblock, values, frame):
    for path, value in values.items():
        setattr(idblock, path, value)
        idblock.keyframe_insert(data_path=path, frame=frame)


def _linear(*idblocks, held=()):
    """LINEAR keys, except CONSTANT on the Blender frames in ``held`` (the last frame before
    a cut: the camera jumps there, it must not slide through the scene between frames)."""
    held = set(held)
    for idblock in idblocks:
        for fc in _fcurves(idblock):
            for key in fc.keyframe_points:
                key.interpolation = "CONSTANT" if int(round(key.co[0])) in held else "LINEAR"


def _cut_frames(doc, t):
    """Blender frames of the last frame before each cut of the file's segment table."""
    segments = doc.get("segments") or []
    return [FRAME_START + int(seg["first"]) - 1 for seg in segments
            if seg.get("cut") and 0 < int(seg["first"]) < t]


class TrajectoryError(ValueError):
    pass


def _check(doc):
    if not isinstance(doc, dict) or doc.get("format") != FORMAT_NAME:
        raise TrajectoryError(f'not a {FORMAT_NAME} document (missing "format": "{FORMAT_NAME}")')
    cam = doc.get("camera")
    if not isinstance(cam, dict):
        raise TrajectoryError("camera: missing")
    t = len(cam.get("position") or [])
    if t < 1:
        raise TrajectoryError("camera.position: no frames")
    for key in ("rotation", "focal_length_mm"):
        if len(cam.get(key) or []) != t:
            raise TrajectoryError(f"camera.{key}: expected {t} entries, one a frame")
    fps = doc.get("fps", 30.0)
    if not isinstance(fps, (int, float)) or not fps > 0:
        raise TrajectoryError(f"fps: expected a positive number, got {fps!r}")
    return t


def _object(scene, name, data):
    obj = bpy.data.objects.get(name)
    if obj is None or obj.type != ("CAMERA" if isinstance(data, bpy.types.Camera) else "MESH"):
        obj = bpy.data.objects.new(name, data)
    if obj.name not in scene.collection.objects:
        scene.collection.objects.link(obj)
    return obj


def key_trajectory(context, doc, name=CAMERA_NAME):
    """Create or update the camera ``name`` (and the subject proxy) from a trajectory
    document: keyed location, rotation and lens every frame (held across each cut), the sensor,
    the scene's fps and frame range, a timeline marker per segment. Returns the camera object."""
    t = _check(doc)
    scene = context.scene
    cam_doc = doc["camera"]
    fps = float(doc.get("fps", 30.0))
    scene.render.fps = max(1, int(round(fps)))
    scene.render.fps_base = scene.render.fps / fps
    scene.frame_start = FRAME_START
    scene.frame_end = FRAME_START + t - 1

    obj = bpy.data.objects.get(name)
    lens = obj.data if obj is not None and obj.type == "CAMERA" else bpy.data.cameras.new(name)
    obj = _object(scene, name, lens)
    for idblock in (obj, lens):
        idblock.animation_data_clear()
    sensor = cam_doc.get("sensor_mm") or [36.0, 20.25]
    lens.lens_unit = "MILLIMETERS"
    lens.sensor_fit = "VERTICAL"  # LensCraft's field of view is the sensor height's
    lens.sensor_width, lens.sensor_height = float(sensor[0]), float(sensor[1])
    lens.clip_start = 0.01
    scene.render.resolution_x = 1920
    scene.render.resolution_y = int(round(1920 * sensor[1] / sensor[0]))
    scene.camera = obj
    obj.rotation_mode = "XYZ"
    prev = None
    for i in range(t):
        euler = blender_rotation(cam_doc["rotation"][i]).to_euler("XYZ", prev) if prev else \
            blender_rotation(cam_doc["rotation"][i]).to_euler("XYZ")
        prev = euler  # each Euler the closest to the last: interpolation never spins
        frame = FRAME_START + i
        _key(obj, {"location": blender_point(cam_doc["position"][i]), "rotation_euler": euler}, frame)
        _key(lens, {"lens": float(cam_doc["focal_length_mm"][i])}, frame)
    _linear(obj, lens, held=_cut_frames(doc, t))

    subject = doc.get("subject")
    if isinstance(subject, dict) and subject.get("center"):
        _key_subject(scene, subject, t)
    _markers(scene, doc, t)
    scene.frame_set(FRAME_START)
    return obj


def _key_subject(scene, s, t):
    mesh = bpy.data.meshes.get(SUBJECT_NAME)
    if mesh is None:
        mesh = bpy.data.meshes.new(SUBJECT_NAME)
        verts = [(x, y, z) for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)]
        faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
        mesh.from_pydata(verts, [], faces)
        mesh.update()
    box = _object(scene, SUBJECT_NAME, mesh)
    box.animation_data_clear()
    box.display_type = "WIRE"
    box.hide_render = True
    box.rotation_mode = "XYZ"
    size, yaw = s.get("size") or [[1.0, 1.0, 1.0]], s.get("yaw") or [0.0]
    prev = None
    for i in range(t):
        sz = size[min(i, len(size) - 1)]
        # our yaw turns about +Y, which is Blender's +Z; width x, depth (our z) y, height z
        euler = Euler((0.0, 0.0, float(yaw[min(i, len(yaw) - 1)])), "XYZ")
        if prev is not None:
            euler.make_compatible(prev)
        prev = euler
        _key(box, {"location": blender_point(s["center"][min(i, len(s["center"]) - 1)]),
                   "rotation_euler": euler, "scale": (sz[0], sz[2], sz[1])}, FRAME_START + i)
    _linear(box)


def _markers(scene, doc, t):
    for m in [m for m in scene.timeline_markers if m.name.startswith(MARKER_PREFIX)]:
        scene.timeline_markers.remove(m)
    segments = doc.get("segments") or [{"first": 0, "last": t - 1, "cut": False}]
    for k, seg in enumerate(segments):
        label = f"{MARKER_PREFIX}{k + 1}" + (" cut" if seg.get("cut") else "")
        scene.timeline_markers.new(label, frame=FRAME_START + int(seg["first"]))


# --- the service --------------------------------------------------------------------------


def post_json(url, body, timeout=120.0):
    """POST ``body`` as JSON; the answer's JSON. Errors carry the service's own message."""
    req = urllib.request.Request(url, data=json.dumps(body).encode("utf-8"), method="POST",
                                 headers={"content-type": "application/json"})
    try:
        with urllib.request.urlopen(req, timeout=timeout) as res:
            return json.loads(res.read().decode("utf-8"))
    except urllib.error.HTTPError as err:
        try:
            detail = json.loads(err.read().decode("utf-8")).get("detail", err.reason)
        except (ValueError, AttributeError):
            detail = err.reason
        raise TrajectoryError(f"the service answered {err.code}: {detail}") from None
    except (urllib.error.URLError, OSError) as err:
        raise TrajectoryError(f"no LensCraft service at {url} ({getattr(err, 'reason', err)}); "
                              "start one with `lenscraft serve`") from None


def selection_subject(context):
    """The selected object's world bounding box as a LensCraft subject (size and ground
    point in LensCraft's +Y-up metres), or None when nothing usable is selected."""
    obj = context.active_object
    if obj is None or not obj.select_get() or obj.type == "CAMERA" or obj.name == SUBJECT_NAME:
        return None
    corners = [obj.matrix_world @ Vector(c) for c in obj.bound_box]
    lo = [min(c[k] for c in corners) for k in range(3)]
    hi = [max(c[k] for c in corners) for k in range(3)]
    size = [hi[0] - lo[0], hi[2] - lo[2], hi[1] - lo[1]]  # our width, height, depth
    if min(size) <= 1e-6:
        return None
    base = world_point(((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]))
    return {"size": size, "position": base}


SHOT_FIELDS = (  # (section, field): the shot fields the panel offers
    ("initial", "shot_size"), ("initial", "camera_angle"), ("initial", "subject_view"),
    ("initial", "subject_framing"), ("movement", "type"), ("movement", "speed"),
    ("movement", "pace"), ("final", "shot_size"), ("final", "camera_angle"),
)
_SCHEMA = {}


def _vocabulary(url, section, field):
    """The values a shot field takes, read once from the service's /schema."""
    if url not in _SCHEMA:
        try:
            with urllib.request.urlopen(url.rstrip("/") + "/schema", timeout=2) as res:
                _SCHEMA[url] = json.loads(res.read().decode("utf-8"))["spec"]
        except (OSError, ValueError, KeyError):
            return []
    defs = _SCHEMA[url].get("$defs", {})
    part = {"initial": "Setup", "final": "Setup", "movement": "Movement"}[section]
    prop = defs.get(part, {}).get("properties", {}).get(field, {})
    for variant in prop.get("anyOf", [prop]):
        if "enum" in variant:
            return list(variant["enum"])
    return []


def _search(section, field):
    def search(self, context, edit_text):
        return [v for v in _vocabulary(self.url, section, field) if edit_text.lower() in v.lower()]
    return search


def _spec_from_settings(settings):
    spec = {"frames": settings.frames, "fps": settings.fps,
            "subject": {"class": settings.subject_class or "human"}}
    for section, field in SHOT_FIELDS:
        value = getattr(settings, f"{section}_{field}").strip()
        if value:
            spec.setdefault(section, {})[field] = value
    return spec


# --- Blender's side: settings, operators, panel -------------------------------------------


def _settings_class():
    ann = {
        "url": StringProperty(name="Service", default=DEFAULT_URL,
                              description="The running `lenscraft serve`"),
        "prompt": StringProperty(name="Prompt", description="The shot in words"),
        "engine": EnumProperty(name="Engine", items=[("simulator", "Simulator", "Rule-based, fast"),
                                                     ("model", "Model", "The learned engine")]),
        "frames": IntProperty(name="Frames", default=60, min=2, max=10000),
        "fps": FloatProperty(name="FPS", default=30.0, min=1.0, max=240.0),
        "subject_class": StringProperty(name="Subject", default="human",
                                        description="The subject's class when none is selected"),
        "use_selection": BoolProperty(name="Selected object is the subject", default=True,
                                      description="Use the selected object's bounding box as the subject"),
    }
    for section, field in SHOT_FIELDS:
        ann[f"{section}_{field}"] = StringProperty(
            name=f"{section} {field.replace('_', ' ')}", search=_search(section, field),
            description=f"{section}.{field} of the shot description (empty: the prompt's or the default)")
    return type("LensCraftSettings", (bpy.types.PropertyGroup,), {"__annotations__": ann})


LensCraftSettings = _settings_class()


class LENSCRAFT_OT_import_trajectory(bpy.types.Operator, ImportHelper):
    """Import a lenscraft.trajectory file as an animated camera (no service needed)"""

    bl_idname = "lenscraft.import_trajectory"
    bl_label = "Import LensCraft trajectory"
    bl_options = {"REGISTER", "UNDO"}
    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json", options={"HIDDEN"})

    def execute(self, context):
        try:
            with open(self.filepath, encoding="utf-8") as f:
                doc = json.load(f)
            cam = key_trajectory(context, doc)
        except (OSError, ValueError, TrajectoryError) as err:
            self.report({"ERROR"}, f"{self.filepath}: {err}")
            return {"CANCELLED"}
        self.report({"INFO"}, f"{cam.name}: {len(doc['camera']['position'])} frames")
        return {"FINISHED"}


class LENSCRAFT_OT_shoot(bpy.types.Operator):
    """Film a shot with the running LensCraft service and key it on the camera"""

    bl_idname = "lenscraft.shoot"
    bl_label = "Film with LensCraft"
    bl_options = {"REGISTER", "UNDO"}
    prompt: StringProperty(name="Prompt", description="Empty: the panel's prompt")
    spec_json: StringProperty(name="Spec (JSON)", description="A whole spec; empty: the panel's fields")
    engine: StringProperty(name="Engine", description="Empty: the panel's engine")
    url: StringProperty(name="Service", description="Empty: the panel's service address")

    def execute(self, context):
        settings = context.scene.lenscraft
        try:
            spec = json.loads(self.spec_json) if self.spec_json else _spec_from_settings(settings)
            if not isinstance(spec, dict):
                raise TrajectoryError("spec_json: expected a JSON object")
        except ValueError as err:
            self.report({"ERROR"}, f"spec_json: not JSON ({err})")
            return {"CANCELLED"}
        picked = selection_subject(context) if settings.use_selection else None
        if picked:
            spec["subject"] = {**(spec.get("subject") or {}), **picked}
        body = {"spec": spec, "engine": self.engine or settings.engine}
        prompt = self.prompt or settings.prompt
        if prompt.strip():
            body["prompt"] = prompt
        url = (self.url or settings.url or DEFAULT_URL).rstrip("/")
        try:
            doc = post_json(url + "/shoot", body)
            cam = key_trajectory(context, doc)
        except TrajectoryError as err:
            self.report({"ERROR"}, str(err))
            return {"CANCELLED"}
        self.report({"INFO"}, f"{cam.name}: {len(doc['camera']['position'])} frames from {url}")
        return {"FINISHED"}


class LENSCRAFT_PT_panel(bpy.types.Panel):
    bl_label = "LensCraft"
    bl_idname = "LENSCRAFT_PT_panel"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "LensCraft"

    def draw(self, context):
        s = context.scene.lenscraft
        col = self.layout.column()
        col.prop(s, "prompt")
        box = col.box()
        box.label(text="Shot (empty fields: the prompt's)")
        for section, field in SHOT_FIELDS:
            box.prop(s, f"{section}_{field}")
        col.prop(s, "engine")
        row = col.row(align=True)
        row.prop(s, "frames")
        row.prop(s, "fps")
        col.prop(s, "subject_class")
        col.prop(s, "use_selection")
        picked = selection_subject(context) if s.use_selection else None
        if picked:
            col.label(text="Subject: {} ({:.2f} x {:.2f} x {:.2f} m)".format(
                context.active_object.name, *picked["size"]))
        col.prop(s, "url")
        col.operator(LENSCRAFT_OT_shoot.bl_idname, icon="CAMERA_DATA")
        col.operator(LENSCRAFT_OT_import_trajectory.bl_idname, icon="IMPORT")


def _menu_import(self, context):
    self.layout.operator(LENSCRAFT_OT_import_trajectory.bl_idname, text="LensCraft trajectory (.json)")


_CLASSES = (LensCraftSettings, LENSCRAFT_OT_import_trajectory, LENSCRAFT_OT_shoot, LENSCRAFT_PT_panel)


def register():
    for cls in _CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.lenscraft = PointerProperty(type=LensCraftSettings)
    bpy.types.TOPBAR_MT_file_import.append(_menu_import)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(_menu_import)
    del bpy.types.Scene.lenscraft
    for cls in reversed(_CLASSES):
        bpy.utils.unregister_class(cls)


__all__ = ["register", "unregister", "key_trajectory", "blender_point", "blender_rotation"]
