"""The HTTP app behind ``lenscraft serve`` (DESIGN.md §7): FastAPI routes over the library.

Every route is a thin wrapper: parse, call one library function, answer JSON. The numpy and
torch work runs in the thread pool (sync route functions), so the event loop keeps
answering while a shot is filmed. Models load once per process, on first use: the
translator through ``text.translator.load_translator``, the learned engine through
``model.pipeline.load_model`` (both cached there).

Errors: ``InputError`` and request-shape errors -> 422 ``{"detail": "field: message"}``, a
body over ``MAX_BODY_BYTES`` -> 413, a missing optional part -> 503, anything else -> 500
with a one-line message (the traceback goes to the server's log, never to the client).
"""

from __future__ import annotations

import html
import json
import logging
import math
import re
import tempfile
import threading
import time
import warnings
import zipfile
from importlib import resources
from pathlib import Path
from typing import Any, Optional

from fastapi import Body, FastAPI, Query, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse, Response
from fastapi_offline import FastAPIOffline
from pydantic import BaseModel, ConfigDict, Field

import lenscraft
from lenscraft.errors import InputError, LensCraftError, MissingDependencyError

log = logging.getLogger("lenscraft.service")

#: the largest request body accepted (a 10,000-frame trajectory document is about 2 MB)
MAX_BODY_BYTES = 8 * 1024 * 1024
#: the most frames one request may film, inspect or export (5.5 minutes at 30 fps)
MAX_FRAMES = 10_000
#: the most translator readings /translate lists
MAX_TOP_K = 50

#: export format -> the media type of the file it writes (COLMAP's folder comes zipped)
MEDIA_TYPES = {
    "gltf": "model/gltf-binary", "usd": "model/vnd.usda", "blender": "text/x-python",
    "re10k": "text/plain", "motionctrl": "application/json", "nerfstudio": "application/json",
    "colmap": "application/zip", "chan": "text/plain", "csv": "text/csv", "kitti": "text/plain",
}


class ShootRequest(BaseModel):
    """POST /shoot: a spec (SCD v1/v2 + subject, frames, fps, duration_s), an optional
    prompt (the spec's fields win over the prompt's), the engine and the seed."""

    model_config = ConfigDict(extra="forbid")
    spec: dict[str, Any] = Field(default_factory=dict)
    prompt: Optional[str] = None
    engine: str = "simulator"
    seed: int = 0


class TranslateRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    prompt: str
    top_k: int = 5


# --- limits ---------------------------------------------------------------------------


class BodyLimit:
    """ASGI middleware: 413 for a body over ``limit`` bytes, by its Content-Length or, for a
    chunked body, as soon as the bytes received pass the limit (the rest is never read)."""

    def __init__(self, app, limit: int = MAX_BODY_BYTES):
        self.app, self.limit = app, limit

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        length = dict(scope.get("headers") or []).get(b"content-length")
        if length is not None:
            if length.isdigit() and int(length) > self.limit:
                return await _too_large(self.limit, send)
            return await self.app(scope, receive, send)
        # No length given: read the body here (every route reads all of it anyway), up to
        # the limit, then hand it on in one piece.
        parts, seen, more = [], 0, True
        while more:
            message = await receive()
            if message["type"] != "http.request":
                return
            parts.append(message.get("body", b""))
            seen += len(parts[-1])
            if seen > self.limit:
                return await _too_large(self.limit, send)
            more = message.get("more_body", False)
        body, done = b"".join(parts), False

        async def replay():
            nonlocal done
            if done:
                return await receive()
            done = True
            return {"type": "http.request", "body": body, "more_body": False}

        await self.app(scope, replay, send)


async def _too_large(limit: int, send) -> None:
    body = json.dumps({"detail": f"body: more than {limit // (1024 * 1024)} MB; send a smaller "
                                 "document (fewer frames)"}).encode()
    await send({"type": "http.response.start", "status": 413,
                "headers": [(b"content-type", b"application/json"),
                            (b"content-length", str(len(body)).encode())]})
    await send({"type": "http.response.body", "body": body})


def check_frames(spec: dict[str, Any]) -> None:
    """422 (``InputError``) before any work for a spec that would film more than
    ``MAX_FRAMES`` frames: by ``frames``, or by its duration (``duration_s`` or the
    segments' durations) at its fps."""
    frames, fps = spec.get("frames"), spec.get("fps", 30.0)
    if isinstance(frames, (int, float)) and not isinstance(frames, bool) and frames > MAX_FRAMES:
        raise InputError(f"spec.frames: {frames} frames is more than this service films "
                         f"({MAX_FRAMES}); ask for fewer frames or a lower fps")
    if frames is None and isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0:
        seconds = spec.get("duration_s")
        segs = spec.get("segments")
        if seconds is None and isinstance(segs, list):
            seconds = sum(s.get("duration_s") or 0 for s in segs if isinstance(s, dict)
                          and isinstance(s.get("duration_s") or 0, (int, float)))
        if isinstance(seconds, (int, float)) and math.isfinite(seconds) and seconds * fps > MAX_FRAMES:
            raise InputError(f"spec.duration_s: {seconds:g} s at {fps:g} fps is more than "
                             f"{MAX_FRAMES} frames; shorten the shot or lower the fps")


def _trajectory(doc: Any):
    from lenscraft.trajectory import Trajectory

    cam = doc.get("camera") if isinstance(doc, dict) else None
    pos = cam.get("position") if isinstance(cam, dict) else None
    if isinstance(pos, list) and len(pos) > MAX_FRAMES:
        raise InputError(f"camera.position: {len(pos)} frames is more than this service reads "
                         f"({MAX_FRAMES})")
    return Trajectory.from_dict(doc)


# --- errors ---------------------------------------------------------------------------


def _field(loc) -> str:
    parts = [str(p) for p in loc if p not in ("body", "query")]
    return ".".join(parts) or "body"


def _validation_message(err: RequestValidationError) -> str:
    first = err.errors()[0]
    if first.get("type") == "json_invalid":
        return f"body: not JSON ({first.get('ctx', {}).get('error', 'invalid')})"
    msg = first.get("msg", "invalid")
    if first.get("type") == "extra_forbidden":
        msg = "unknown field"
    return f"{_field(first.get('loc', ()))}: {msg}"


def _install_errors(app: FastAPI) -> None:
    @app.exception_handler(RequestValidationError)
    async def _shape(request: Request, err: RequestValidationError):
        return JSONResponse({"detail": _validation_message(err)}, status_code=422)

    @app.exception_handler(InputError)
    async def _input(request: Request, err: InputError):
        return JSONResponse({"detail": str(err)}, status_code=422)

    @app.exception_handler(MissingDependencyError)
    async def _missing(request: Request, err: MissingDependencyError):
        return JSONResponse({"detail": str(err)}, status_code=503)

    @app.exception_handler(LensCraftError)
    async def _ours(request: Request, err: LensCraftError):
        return JSONResponse({"detail": str(err)}, status_code=500)

    @app.exception_handler(Exception)
    async def _any(request: Request, err: Exception):
        log.exception("%s %s failed", request.method, request.url.path)
        return JSONResponse({"detail": f"internal error: {type(err).__name__}: {err}"[:500]},
                            status_code=500)


_LOCAL = threading.local()


def _install_warning_sink() -> None:
    """Route warnings raised while a request runs to that request (``_warned``); others go
    where they went before. Thread-local, unlike ``warnings.catch_warnings``."""
    if getattr(warnings.showwarning, "_lenscraft_sink", False):
        return
    previous = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        sink = getattr(_LOCAL, "sink", None)
        if sink is None:
            return previous(message, category, filename, lineno, file, line)
        sink.append(str(message))

    show._lenscraft_sink = True
    warnings.showwarning = show


def _warned(call):
    """Run ``call()``; return (its value, the warnings it raised as one-line strings)."""
    _LOCAL.sink = []
    try:
        value = call()
    finally:
        notes, _LOCAL.sink = _LOCAL.sink, None
    return value, notes


def _json(value: Any, notes: list[str] | None = None, elapsed: float | None = None) -> Response:
    headers = {}
    if notes:  # ASCII-escaped JSON: header values must be Latin-1
        headers["X-LensCraft-Warnings"] = json.dumps(notes)
    if elapsed is not None:
        headers["Server-Timing"] = f"lenscraft;dur={elapsed * 1e3:.2f}"
    text = value if isinstance(value, str) else json.dumps(value, separators=(",", ":"),
                                                            allow_nan=False)
    return Response(text, media_type="application/json", headers=headers)


# --- the app --------------------------------------------------------------------------


def create_app() -> FastAPI:
    """The FastAPI app of DESIGN.md §7 (plus /schema and /view, which the studio reads)."""
    _install_warning_sink()
    # FastAPIOffline: the same FastAPI, with the /docs and /redoc assets served by the app
    # (plain FastAPI's docs load them from a CDN, so they are blank offline)
    app = FastAPIOffline(title="LensCraft", version=lenscraft.__version__,
                  description="Describe a shot, get a camera trajectory. The studio is at /.")
    _install_errors(app)

    @app.get("/health")
    def health() -> dict:
        return {"status": "ok", "version": lenscraft.__version__}

    @app.post("/shoot", summary="Film a shot: a lenscraft.trajectory document")
    def shoot(req: ShootRequest) -> Response:
        from lenscraft.language.schema import parse_spec

        t0 = time.perf_counter()
        check_frames(req.spec)
        traj, notes = _warned(lambda: lenscraft.shoot(parse_spec(req.spec), prompt=req.prompt,
                                                      engine=req.engine, seed=req.seed))
        return _json(traj.to_dict(), notes, time.perf_counter() - t0)

    @app.post("/translate", summary="A prompt's most probable shot descriptions")
    def translate(req: TranslateRequest) -> Response:
        from lenscraft.text.translator import translate as run

        if not 1 <= req.top_k <= MAX_TOP_K:
            raise InputError(f"top_k: expected 1..{MAX_TOP_K}, got {req.top_k}")
        cands, notes = _warned(lambda: run(req.prompt, req.top_k))
        return _json({"candidates": [c.to_dict() for c in cands]}, notes)

    @app.post("/inspect", summary="What a trajectory shows (lenscraft inspect --json)")
    def inspect(doc: Any = Body(...), scene_depth: Optional[float] = Query(
            None, description="a path without a subject: how far away what it films is, in its "
                              "units (lenscraft inspect --scene-depth)")) -> Response:
        from lenscraft.inspect import inspect_trajectory

        reading, notes = _warned(lambda: inspect_trajectory(_trajectory(doc), scene_depth=scene_depth))
        return _json(reading.to_json(indent=None), notes)

    @app.post("/export", summary="A trajectory in another tool's format, as a file")
    def export(doc: Any = Body(...), format: str = Query(..., description="an export format"),
               relative: Optional[bool] = None, unit_scale: float = 1.0) -> Response:
        from lenscraft.formats import _EXPORTERS, _check_format
        from lenscraft.formats import export as write

        try:
            key = _check_format(format, tuple(_EXPORTERS), "export")
        except InputError as err:
            raise InputError(str(err).replace("--format", "format", 1)) from None
        if not (math.isfinite(unit_scale) and unit_scale > 0):
            raise InputError(f"unit_scale: expected a positive number, got {unit_scale}")
        traj = _trajectory(doc)
        suffix = _EXPORTERS[key][3]
        with tempfile.TemporaryDirectory(prefix="lenscraft-export-") as tmp:
            name = "shot" if suffix == "/" else f"shot{suffix}"
            (written, notes) = _warned(lambda: write(traj, key, Path(tmp) / name, relative=relative,
                                                     unit_scale=unit_scale))
            if suffix == "/":
                data, name = _zip(Path(tmp) / name, written), "shot_colmap.zip"
            else:
                data = Path(written[0]).read_bytes()
        headers = {"Content-Disposition": f'attachment; filename="{name}"'}
        if notes:
            headers["X-LensCraft-Warnings"] = json.dumps(notes)
        return Response(data, media_type=MEDIA_TYPES[key], headers=headers)

    @app.get("/schema", summary="What the studio's editor is built from")
    def schema() -> dict:
        from lenscraft.api import ENGINES
        from lenscraft.formats import EXPORT_FORMATS
        from lenscraft.language.schema import Spec
        from lenscraft.subject.classes import SUBJECT_CLASSES

        return {"spec": Spec.model_json_schema(by_alias=True), "engines": list(ENGINES),
                "subject_classes": list(SUBJECT_CLASSES), "export_formats": list(EXPORT_FORMATS),
                "limits": {"max_frames": MAX_FRAMES, "max_body_bytes": MAX_BODY_BYTES}}

    @app.post("/view", summary="The viewer's drawing data for a trajectory (the studio's)")
    def view(doc: Any = Body(...)) -> Response:
        from lenscraft.viewer.page import payload

        return _json(payload(_trajectory(doc)))

    _install_studio(app)
    return app


def _zip(folder: Path, files: list[Path]) -> bytes:
    out = folder.with_suffix(".zip")
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zf:
        for f in files:
            zf.write(f, Path(f).name)
    return out.read_bytes()


# --- the studio -----------------------------------------------------------------------

#: viewer assets the studio may load (the three.js files, the app, its CSS)
_VIEWER_FILES = ("viewer.js", "viewer.css", "three.module.js", "three.core.js", "OrbitControls.js")
_STUDIO_FILES = ("studio.js", "studio.css")
_TYPES = {".js": "text/javascript; charset=utf-8", ".css": "text/css; charset=utf-8"}


def _studio_file(name: str) -> Path:
    return Path(str(resources.files("lenscraft.service").joinpath("studio", name)))


def _viewer_file(name: str) -> Path:
    return Path(str(resources.files("lenscraft.viewer").joinpath("assets", name)))


def viewer_markup() -> str:
    """The viewer page's body (its panels and timeline) without its scripts: the studio
    shows the same elements, so the viewer's own code draws into them."""
    page = _viewer_file("viewer.html").read_text(encoding="utf-8")
    body = page.split("<body>", 1)[1].split("</body>", 1)[0]
    return re.sub(r"<script\b.*?</script>", "", body, flags=re.S).strip()


def studio_page() -> str:
    from lenscraft.viewer.page import three_manifest

    imports = {info["import_name"]: f"/viewer/{name}"
               for name, info in three_manifest()["files"].items()}
    parts = {
        "@@VERSION@@": html.escape(lenscraft.__version__),
        "@@IMPORTMAP@@": json.dumps({"imports": imports}),
        "@@VIEWER@@": viewer_markup(),
    }
    text = _studio_file("studio.html").read_text(encoding="utf-8")
    return re.sub(r"@@(?:VERSION|IMPORTMAP|VIEWER)@@", lambda m: parts[m.group(0)], text)


def _install_studio(app: FastAPI) -> None:
    @app.get("/", response_class=HTMLResponse, include_in_schema=False)
    def studio() -> HTMLResponse:
        return HTMLResponse(studio_page())

    @app.get("/viewer/{name}", include_in_schema=False)
    def viewer_asset(name: str):
        if name not in _VIEWER_FILES:
            return JSONResponse({"detail": f"{name}: no such viewer asset"}, status_code=404)
        return FileResponse(_viewer_file(name), media_type=_TYPES[Path(name).suffix])

    @app.get("/studio/{name}", include_in_schema=False)
    def studio_asset(name: str):
        if name not in _STUDIO_FILES:
            return JSONResponse({"detail": f"{name}: no such studio asset"}, status_code=404)
        return FileResponse(_studio_file(name), media_type=_TYPES[Path(name).suffix])

    @app.get("/favicon.ico", include_in_schema=False)
    def favicon() -> Response:
        return Response(status_code=204)


def build_app(limit: int = MAX_BODY_BYTES):
    """The ASGI app ``lenscraft serve`` runs: the FastAPI app behind the body limit. Every
    warning is shown every time (not once per place), so each request hears its own."""
    warnings.simplefilter("always")
    return BodyLimit(create_app(), limit)
