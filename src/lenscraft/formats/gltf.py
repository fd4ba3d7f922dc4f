"""glTF 2.0 binary (.glb) through pygltflib.

glTF's axes are ours (right-handed, +Y up, metres, camera looks down -Z, quaternions xyzw),
so no axis change is needed. The camera node's translation and rotation are animated (LINEAR,
times in seconds); its ``yfov`` through ``KHR_animation_pointer`` (``/cameras/0/perspective/yfov``);
``aspectRatio`` from the sensor. The subject's box is a unit cube mesh node whose translation,
rotation (its heading) and scale (its size) are animated. Floats are 32-bit, as glTF requires.
A shot of several segments (DESIGN.md §6) lists them in the camera node's ``extras`` as
``lenscraft_segments``: ``[{"number", "first", "last", "cut", "start_s", "end_s", "label"}]``,
frames from 0 and times in seconds on the animation's clock; a one-segment shot has none.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lenscraft.errors import InputError
from lenscraft.formats import conventions as cv
from lenscraft.formats._common import Scene, build_trajectory, check_fps, check_options, snap_fps
from lenscraft.geometry.lens import DEFAULT_SENSOR_MM, focal_from_vertical_fov
from lenscraft.preview.segments import export_rows
from lenscraft.trajectory import SubjectTrack, check_segments, write_text_atomic

YFOV_POINTER = "/cameras/0/perspective/yfov"
SEGMENTS_KEY = "lenscraft_segments"
_FLOAT, _USHORT = 5126, 5123
_TYPES = {1: "SCALAR", 3: "VEC3", 4: "VEC4"}

# unit cube, 8 corners, 12 triangles (outward winding)
_CUBE_V = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)], np.float32)
_CUBE_I = np.array([0, 1, 3, 0, 3, 2, 4, 6, 7, 4, 7, 5, 0, 4, 5, 0, 5, 1,
                    2, 3, 7, 2, 7, 6, 0, 2, 6, 0, 6, 4, 1, 5, 7, 1, 7, 3], np.uint16)


class _Builder:
    """Accumulates one binary buffer with its views and accessors."""

    def __init__(self, g):
        self.g, self.blob = g, bytearray()

    def add(self, data: np.ndarray, *, minmax: bool = False, target=None) -> int:
        import pygltflib as gl

        data = np.ascontiguousarray(data)
        while len(self.blob) % 4:
            self.blob.append(0)
        offset = len(self.blob)
        self.blob += data.tobytes()
        self.g.bufferViews.append(gl.BufferView(buffer=0, byteOffset=offset, byteLength=data.nbytes, target=target))
        width = 1 if data.ndim == 1 else data.shape[1]
        acc = gl.Accessor(bufferView=len(self.g.bufferViews) - 1, componentType=_FLOAT if data.dtype == np.float32 else _USHORT,
                          count=len(data), type=_TYPES[width])
        if minmax:
            flat = data.reshape(len(data), -1)
            acc.min = [float(v) for v in flat.min(0)]
            acc.max = [float(v) for v in flat.max(0)]
        self.g.accessors.append(acc)
        return len(self.g.accessors) - 1


def write_gltf(scene: Scene, path: Path) -> list[Path]:
    """One .glb: scene nodes ``camera`` (and ``subject``), one animation ``shot``."""
    import pygltflib as gl

    g = gl.GLTF2(asset=gl.Asset(generator="LensCraft", version="2.0"), scene=0)
    g.extensionsUsed = ["KHR_animation_pointer"]
    b = _Builder(g)
    yfov = scene.vertical_fov_rad
    q = cv.continuous_quats(cv.quats_from_rotations(scene.world_from_camera))
    g.cameras.append(gl.Camera(type="perspective", name="lens", perspective=gl.Perspective(
        yfov=float(yfov[0]), aspectRatio=scene.aspect, znear=0.01 * scene.unit_scale)))
    extras = {"lenscraft": {"fps": scene.fps, "sensor_mm": scene.sensor_mm.tolist(),
                            "unit_scale": scene.unit_scale, "relative": scene.relative}}
    rows = export_rows(scene)
    if rows:
        extras[SEGMENTS_KEY] = [{k: r[k] for k in ("number", "first", "last", "cut", "start_s", "end_s", "label")}
                                for r in rows]
    g.nodes.append(gl.Node(name="camera", camera=0, translation=[float(v) for v in scene.position[0]],
                           rotation=[float(v) for v in q[0]], extras=extras))
    anim = gl.Animation(name="shot")
    times = b.add(scene.times.astype(np.float32), minmax=True)

    def channel(node, path_, values):
        anim.samplers.append(gl.AnimationSampler(input=times, output=b.add(values.astype(np.float32)), interpolation="LINEAR"))
        anim.channels.append(gl.AnimationChannel(sampler=len(anim.samplers) - 1, target=gl.AnimationChannelTarget(node=node, path=path_)))

    channel(0, "translation", scene.position)
    channel(0, "rotation", q)
    anim.samplers.append(gl.AnimationSampler(input=times, output=b.add(yfov.astype(np.float32)), interpolation="LINEAR"))
    anim.channels.append(gl.AnimationChannel(sampler=len(anim.samplers) - 1, target=gl.AnimationChannelTarget(
        path="pointer", extensions={"KHR_animation_pointer": {"pointer": YFOV_POINTER}})))
    roots = [0]
    if scene.subject_center is not None:
        pos = b.add(_CUBE_V, minmax=True, target=34962)
        idx = b.add(_CUBE_I, target=34963)
        g.materials.append(gl.Material(name="subject", doubleSided=True, pbrMetallicRoughness=gl.PbrMetallicRoughness(
            baseColorFactor=[0.95, 0.55, 0.15, 1.0], metallicFactor=0.0, roughnessFactor=0.9)))
        g.meshes.append(gl.Mesh(name="subject_box", primitives=[gl.Primitive(attributes=gl.Attributes(POSITION=pos), indices=idx, material=0)]))
        sq = cv.continuous_quats(cv.quats_from_rotations(scene.subject_rotation))
        g.nodes.append(gl.Node(name="subject", mesh=0, translation=[float(v) for v in scene.subject_center[0]],
                               rotation=[float(v) for v in sq[0]], scale=[float(v) for v in scene.subject_size[0]],
                               extras={"lenscraft": {"class": scene.trajectory.subject.class_name}}))
        channel(1, "translation", scene.subject_center)
        channel(1, "rotation", sq)
        channel(1, "scale", scene.subject_size)
        roots.append(1)
    g.animations.append(anim)
    g.scenes.append(gl.Scene(name="lenscraft", nodes=roots))
    g.buffers.append(gl.Buffer(byteLength=len(b.blob)))
    g.set_binary_blob(bytes(b.blob))
    return [write_text_atomic(path, b"".join(g.save_to_bytes()))]


# --- reading ---------------------------------------------------------------------------------


def _read_accessor(g, blob: bytes, index: int) -> np.ndarray:
    acc = g.accessors[index]
    if acc.componentType != _FLOAT or acc.bufferView is None:
        raise InputError(f"glTF accessor {index}: only float accessors are read (got componentType {acc.componentType})")
    view = g.bufferViews[acc.bufferView]
    width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}.get(acc.type)
    if width is None:
        raise InputError(f"glTF accessor {index}: unsupported type {acc.type}")
    stride = view.byteStride or 4 * width
    start = (view.byteOffset or 0) + (acc.byteOffset or 0)
    raw = np.frombuffer(blob, dtype=np.uint8, count=stride * (acc.count - 1) + 4 * width, offset=start)
    out = np.lib.stride_tricks.as_strided(raw, shape=(acc.count, 4 * width), strides=(stride, 1)).copy()
    vals = out.view(np.float32).reshape(acc.count, width).astype(float)
    return vals[:, 0] if width == 1 else vals


def read_gltf(path: Path, **opts):
    """A .glb (or .gltf with embedded buffers) holding a camera node: its animation (the first
    animation with channels on that node) gives the frames; yfov through KHR_animation_pointer
    if present. A mesh node named ``subject`` becomes the subject box. Options: fps (default:
    from the key times), unit_scale (default: the file's own, else 1)."""
    import pygltflib as gl

    check_options("gltf", opts, ("fps", "unit_scale"))
    try:
        g = gl.GLTF2().load(str(path))
    except Exception as err:  # pygltflib raises bare exceptions on malformed files
        raise InputError(f"{path}: not a readable glTF file ({err})") from None
    if g is None:
        raise InputError(f"{path}: not a readable glTF file")
    blob = g.binary_blob() or b""
    cam_nodes = [i for i, n in enumerate(g.nodes) if n.camera is not None]
    if not cam_nodes:
        raise InputError(f"{path}: no camera node")
    ci = cam_nodes[0]
    node = g.nodes[ci]
    meta = (node.extras or {}).get("lenscraft", {}) if isinstance(node.extras, dict) else {}
    cam = g.cameras[node.camera]
    if cam.type != "perspective" or cam.perspective is None:
        raise InputError(f"{path}: camera {node.camera} is not perspective")
    tracks = _tracks(g, blob)
    times = None
    for key in (("node", ci, "translation"), ("node", ci, "rotation")):
        if key in tracks:
            times = tracks[key][0]
    if times is None:
        times = np.zeros(1)
    n = len(times)

    def track(key, default):
        if key in tracks:
            t, v = tracks[key]
            if len(t) != n or np.max(np.abs(t - times)) > 1e-6:
                raise InputError(f"{path}: animation channels {key[2]} use other key times; resample in the tool first")
            return v
        return np.broadcast_to(np.asarray(default, float), (n,) + np.shape(default)).copy()

    position = track(("node", ci, "translation"), node.translation or [0.0, 0.0, 0.0])
    quat = track(("node", ci, "rotation"), node.rotation or [0.0, 0.0, 0.0, 1.0])
    yfov = track(("pointer", f"/cameras/{node.camera}/perspective/yfov", None), cam.perspective.yfov)
    sensor = np.asarray(meta.get("sensor_mm", [DEFAULT_SENSOR_MM[0], DEFAULT_SENSOR_MM[0] / (cam.perspective.aspectRatio or 16 / 9)]), float)
    focal = focal_from_vertical_fov(yfov, sensor[1])
    fps = check_fps(opts.get("fps"))
    if fps is None:
        fps = float(meta.get("fps", 0)) or (snap_fps((n - 1) / (times[-1] - times[0]), 1e-6) if n > 1 and times[-1] > times[0] else 30.0)
    scale = float(opts.get("unit_scale", meta.get("unit_scale", 1.0)))
    subject = None
    subj_nodes = [i for i, nd in enumerate(g.nodes) if nd.name == "subject" and nd.mesh is not None]
    if subj_nodes:
        si = subj_nodes[0]
        sn = g.nodes[si]
        center = track(("node", si, "translation"), sn.translation or [0.0, 0.0, 0.0]) / scale
        squat = track(("node", si, "rotation"), sn.rotation or [0.0, 0.0, 0.0, 1.0])
        size = track(("node", si, "scale"), sn.scale or [1.0, 1.0, 1.0]) / scale
        front = cv.rotations_from_quats(squat / np.linalg.norm(squat, axis=1, keepdims=True))[:, :, 2]
        yaw = np.unwrap(np.arctan2(front[:, 0], front[:, 2]))
        cls = (sn.extras or {}).get("lenscraft", {}).get("class", "object") if isinstance(sn.extras, dict) else "object"
        subject = SubjectTrack(center=center, size=size, yaw=yaw, class_name=cls)
    quat = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    traj = build_trajectory("gltf", path, position, cv.rotations_from_quats(quat), focal, fps=fps, sensor_mm=sensor,
                            unit_scale=scale, subject=subject)
    segs = node.extras.get(SEGMENTS_KEY) if isinstance(node.extras, dict) else None
    if segs is not None:
        try:
            table = [{"first": s["first"], "last": s["last"], "cut": s.get("cut", False)} for s in segs]
            traj.extra["segments"] = check_segments(table, traj.n_frames)
        except (KeyError, TypeError, InputError) as err:
            raise InputError(f"{path}: camera node extras.{SEGMENTS_KEY}: {err}") from None
    return traj


def _tracks(g, blob) -> dict:
    """(kind, node-or-pointer, path) -> (times (K,), values (K, ...)) of the first animation."""
    out = {}
    if not g.animations:
        return out
    anim = g.animations[0]
    for ch in anim.channels:
        s = anim.samplers[ch.sampler]
        t, v = _read_accessor(g, blob, s.input), _read_accessor(g, blob, s.output)
        if s.interpolation == "CUBICSPLINE":
            v = v.reshape(len(t), 3, -1)[:, 1]
        tgt = ch.target
        if tgt.path == "pointer":
            ptr = (tgt.extensions or {}).get("KHR_animation_pointer", {}).get("pointer")
            out[("pointer", ptr, None)] = (t, v.reshape(len(t)))
        else:
            out[("node", tgt.node, tgt.path)] = (t, v)
    return out
