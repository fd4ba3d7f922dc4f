"""`lenscraft serve` as a user meets it: the real server in a child process on a free
loopback port, driven over HTTP. Every route of DESIGN.md §7 answers what the library (and
the CLI) would; bad input is a 422 naming the field; limits are 413/422; 200 concurrent
shots are all answered; SIGTERM and SIGINT end it cleanly."""

import io
import json
import signal
import subprocess
import time
import warnings
import zipfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import lenscraft
from lenscraft.errors import InputError
from lenscraft.formats import EXPORT_FORMATS, export, import_file
from lenscraft.language import vocabulary as V
from lenscraft.service import MAX_BODY_BYTES, MAX_FRAMES
from lenscraft.service.app import MEDIA_TYPES
from lenscraft.service.process import free_port, serve_command, served, wait_healthy
from lenscraft.trajectory import Trajectory

THIRDPARTY = Path(__file__).resolve().parents[1] / ".." / "shared" / "thirdparty"

httpx = pytest.importorskip("httpx", reason="httpx is in the dev extra: pip install -e '.[dev]'")


@pytest.fixture(scope="module")
def url():
    with served() as base:
        yield base


@pytest.fixture(scope="module")
def client(url):
    with httpx.Client(base_url=url, timeout=120) as c:
        yield c


def _same_trajectory(a: Trajectory, b: Trajectory) -> None:
    assert a.n_frames == b.n_frames and a.fps == b.fps
    np.testing.assert_allclose(a.position, b.position, atol=1e-12)
    np.testing.assert_allclose(a.rotation, b.rotation, atol=1e-12)
    np.testing.assert_allclose(a.focal_length_mm, b.focal_length_mm, atol=1e-12)
    assert a.shot == b.shot and a.engine == b.engine


def _random_specs(n: int, seed: int) -> list[dict]:
    """Sampled specs over the whole v1 vocabulary, some of which cannot be filmed."""
    rng = np.random.default_rng(seed)
    pick = lambda values: str(values[rng.integers(len(values))])  # noqa: E731
    out = []
    for _ in range(n):
        spec = {"initial": {"shot_size": pick(V.SHOT_SIZES), "camera_angle": pick(V.CAMERA_ANGLES)},
                "movement": {"type": pick(V.MOVEMENT_TYPES), "speed": pick(V.MOVEMENT_SPEEDS)},
                "frames": int(rng.integers(2, 90)), "fps": float(rng.choice([24, 30, 60])),
                "subject": {"class": "human", "motion": pick(("static", "linear", "circular"))}}
        if rng.random() < 0.5:
            spec["final"] = {"shot_size": pick(V.SHOT_SIZES)}
        out.append(spec)
    return out


# --- the routes ---------------------------------------------------------------------------


def test_health_and_the_pages(client):
    assert client.get("/health").json() == {"status": "ok", "version": lenscraft.__version__}
    page = client.get("/")
    assert page.status_code == 200 and page.headers["content-type"].startswith("text/html")
    for testid in ("prompt", "shoot", "scd", "viewer", "status"):
        assert f'data-testid="{testid}"' in page.text
    for asset in ("/viewer/viewer.js", "/viewer/three.module.js", "/studio/studio.js", "/studio/studio.css"):
        assert client.get(asset).status_code == 200, asset
    assert client.get("/viewer/page.py").status_code == 404  # only the listed assets
    docs = client.get("/docs")
    assert docs.status_code == 200
    # the docs' assets come from the server itself (offline), never from a CDN
    import re

    assets = re.findall(r'(?:src|href)="([^"]+)"', docs.text)
    assert assets and all(a.startswith("/") for a in assets), assets
    assert all(client.get(a).status_code == 200 for a in assets)
    paths = client.get("/openapi.json").json()["paths"]
    assert {"/health", "/shoot", "/translate", "/inspect", "/export"} <= set(paths)


def test_shoot_answers_what_the_library_films(client):
    """Over sampled specs, /shoot is lenscraft.shoot: the same trajectory, or a 422 with the
    library's own message when the spec cannot be filmed."""
    from lenscraft.language.schema import parse_spec

    failed = 0
    for spec in _random_specs(40, seed=3):
        res = client.post("/shoot", json={"spec": spec})
        try:
            want = lenscraft.shoot(parse_spec(spec))
        except InputError as err:
            failed += 1
            assert res.status_code == 422 and res.json() == {"detail": str(err)}
            continue
        assert res.status_code == 200, res.text
        assert res.headers["content-type"] == "application/json"
        _same_trajectory(Trajectory.from_dict(res.json()), want)
    assert failed < 40


def test_shoot_with_a_prompt_seed_and_v2_fields(client):
    res = client.post("/shoot", json={"spec": {"frames": 40}, "prompt": "a slow dolly in to a close-up"})
    assert res.status_code == 200, res.text
    doc = res.json()
    assert doc["prompt"] == "a slow dolly in to a close-up" and doc["translation"]["rank"] >= 1
    assert len(doc["camera"]["position"]) == 40
    # v2 fields pass through to the library: the same answer (or the same refusal)
    spec = {"movement": {"type": "panLeft", "pace": "fast", "amount": "large"}, "style": "handheld",
            "frames": 30}
    res = client.post("/shoot", json={"spec": spec, "seed": 7})
    from lenscraft.language.schema import parse_spec

    try:
        want = lenscraft.shoot(parse_spec(spec), seed=7)
    except InputError as err:
        assert res.status_code == 422 and res.json()["detail"] == str(err)
    else:
        _same_trajectory(Trajectory.from_dict(res.json()), want)


def test_model_engine(client):
    spec = {"initial": {"shot_size": "mediumShot"}, "movement": {"type": "dollyIn"}, "frames": 32}
    first = client.post("/shoot", json={"spec": spec, "engine": "model"})
    assert first.status_code == 200, first.text
    again = client.post("/shoot", json={"spec": spec, "engine": "model"})
    assert again.json()["camera"] == first.json()["camera"] and again.json()["engine"] == "model"
    assert len(first.json()["camera"]["position"]) == 32


def test_translate_is_the_cli_json(client):
    prompt = "start wide and push in to a close-up from a low angle"
    res = client.post("/translate", json={"prompt": prompt, "top_k": 4})
    assert res.status_code == 200, res.text
    cli = subprocess.run(["lenscraft", "translate", prompt, "--top-k", "4", "--json"],
                         capture_output=True, text=True, timeout=300)
    assert cli.returncode == 0, cli.stderr
    assert res.json() == json.loads(cli.stdout)
    assert len(res.json()["candidates"]) == 4


def test_inspect_is_the_cli_json(client, tmp_path):
    traj = lenscraft.shoot({"initial": {"shot_size": "fullShot"}, "movement": {"type": "arcRight"}})
    path = traj.save(tmp_path / "t.json")
    res = client.post("/inspect", json=traj.to_dict())
    assert res.status_code == 200, res.text
    cli = subprocess.run(["lenscraft", "inspect", str(path), "--json"], capture_output=True, text=True, timeout=120)
    assert cli.returncode == 0, cli.stderr
    assert res.json() == json.loads(cli.stdout)


def test_inspect_takes_the_files_scene_depth_or_the_query(client):
    """A DataDoP path (MonST3R scene units) reads its three beats against the depth its
    import records; ``?scene_depth=3`` reads it as metres, as `--scene-depth 3` does; a depth
    that is no positive number is a 422 naming it."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        doc = import_file(THIRDPARTY / "datadop" / "text_rgbd_case2_transforms_cleaning.json").to_dict()
    assert len(client.post("/inspect", json=doc).json()["shot"]["segments"]) == 3
    assert len(client.post("/inspect", params={"scene_depth": 3}, json=doc).json()["shot"]["segments"]) == 2
    for bad in (0, -1, "nan", 1e308):
        res = client.post("/inspect", params={"scene_depth": bad}, json=doc)
        assert res.status_code == 422 and "scene_depth" in res.json()["detail"], res.text


@pytest.mark.parametrize("fmt", EXPORT_FORMATS)
def test_export_every_format_is_the_library_file(client, tmp_path, fmt):
    traj = lenscraft.shoot({"movement": {"type": "craneUp"}, "frames": 24})
    res = client.post("/export", params={"format": fmt}, json=traj.to_dict())
    assert res.status_code == 200, res.text
    assert res.headers["content-type"].split(";")[0] == MEDIA_TYPES[fmt]
    assert "attachment; filename=" in res.headers["content-disposition"]
    name = res.headers["content-disposition"].split('filename="')[1].rstrip('"')
    written = export(traj, fmt, tmp_path / ("shot" if fmt == "colmap" else name))
    if fmt == "colmap":
        zf = zipfile.ZipFile(io.BytesIO(res.content))
        assert sorted(zf.namelist()) == sorted(p.name for p in written)
        for p in written:
            assert zf.read(p.name) == p.read_bytes()
    else:
        assert res.content == written[0].read_bytes()


# --- bad input and limits ------------------------------------------------------------------


@pytest.mark.parametrize("path, body, field", [
    ("/shoot", {"spec": {"initial": {"shot_size": "closeUpp"}}}, "initial.shot_size"),
    ("/shoot", {"spec": {"movement": {"type": "barrelRoll"}}}, "movement.type"),
    ("/shoot", {"spec": {"frames": 1}}, "frames"),
    ("/shoot", {"spec": {"fps": -3}}, "fps"),
    ("/shoot", {"spec": {"subject": {"class": "dragon"}}}, "subject.class"),
    ("/shoot", {"spec": {}, "engine": "warp"}, "engine"),
    ("/shoot", {"spec": {}, "seed": "x"}, "seed"),
    ("/shoot", {"spec": [1, 2]}, "spec"),
    ("/shoot", {"spec": {}, "colour": "red"}, "colour"),
    ("/shoot", {"spec": {}, "prompt": "   "}, "prompt"),
    ("/translate", {"prompt": "pan left", "top_k": 0}, "top_k"),
    ("/translate", {"top_k": 3}, "prompt"),
    ("/inspect", {"format": "lenscraft.trajectory", "version": 1}, "camera"),
    ("/inspect", {"hello": 1}, "lenscraft.trajectory"),
])
def test_bad_input_is_422_naming_the_field(client, path, body, field):
    res = client.post(path, json=body)
    assert res.status_code == 422, res.text
    detail = res.json()["detail"]
    assert isinstance(detail, str) and field in detail
    assert "Traceback" not in res.text


def test_bad_export_format_and_not_json(client):
    doc = lenscraft.shoot({"frames": 5}).to_dict()
    res = client.post("/export", params={"format": "fbx"}, json=doc)
    assert res.status_code == 422 and res.json()["detail"].startswith("format: unknown export format 'fbx'")
    res = client.post("/export", json=doc)
    assert res.status_code == 422 and res.json()["detail"].startswith("format:")
    res = client.post("/shoot", content=b'{"spec": {', headers={"content-type": "application/json"})
    assert res.status_code == 422 and res.json()["detail"].startswith("body: not JSON")


def test_oversized_bodies_are_413(client):
    big = b'{"spec": {"pad": "' + b"x" * (MAX_BODY_BYTES + 10) + b'"}}'
    res = client.post("/shoot", content=big, headers={"content-type": "application/json"})
    assert res.status_code == 413 and "MB" in res.json()["detail"]

    def chunks():  # no Content-Length: the limit is counted as the bytes arrive
        for k in range(0, len(big), 1 << 20):
            yield big[k:k + (1 << 20)]

    res = client.post("/inspect", content=chunks(), headers={"content-type": "application/json"})
    assert res.status_code == 413
    assert client.get("/health").json()["status"] == "ok"


def test_absurd_frame_counts_are_422(client):
    for spec, field in (({"frames": 10**9}, "spec.frames"), ({"frames": MAX_FRAMES + 1}, "spec.frames"),
                        ({"duration_s": 500, "fps": 1000}, "spec.duration_s")):
        res = client.post("/shoot", json={"spec": spec})
        assert res.status_code == 422 and res.json()["detail"].startswith(field), res.text
    n = MAX_FRAMES + 1
    doc = {"format": "lenscraft.trajectory", "version": 1, "fps": 30,
           "camera": {"position": [[0, 1, 0]] * n, "rotation": [[0, 0, 0, 1]] * n, "focal_length_mm": [35] * n}}
    for path in ("/inspect", "/export?format=csv", "/view"):
        res = client.post(path, json=doc)
        assert res.status_code == 422 and "camera.position" in res.json()["detail"], path
    many = [{"movement": {"type": "panLeft"}}] * 65
    res = client.post("/shoot", json={"spec": {"segments": many}})
    assert res.status_code == 422 and "segments: at most 64 segments" in res.json()["detail"]
    res = client.post("/shoot", json={"spec": {"frames": MAX_FRAMES}})  # the limit itself is filmed
    assert res.status_code == 200 and len(res.json()["camera"]["position"]) == MAX_FRAMES


def test_200_concurrent_shots_from_8_threads(client, url):
    specs = [{"frames": 30, "initial": {"shot_size": s}, "movement": {"type": m}}
             for s, m in (("closeUp", "dollyOut"), ("longShot", "dollyIn"), ("mediumShot", "arcLeft"),
                          ("fullShot", "static"))]
    want = [lenscraft.shoot(s) for s in specs]

    def worker(k: int) -> list[tuple[int, int, dict]]:
        with httpx.Client(base_url=url, timeout=120) as c:
            out = []
            for j in range(25):
                i = (k + j) % len(specs)
                res = c.post("/shoot", json={"spec": specs[i]})
                out.append((i, res.status_code, res.json()))
            return out

    with ThreadPoolExecutor(8) as pool:
        answers = [a for part in pool.map(worker, range(8)) for a in part]
    assert len(answers) == 200 and all(code == 200 for _, code, _ in answers)
    for i, _, doc in answers:
        _same_trajectory(Trajectory.from_dict(doc), want[i])
    assert client.get("/health").json()["status"] == "ok"  # alive afterwards


def test_alive_after_every_kind_of_bad_request(client):
    for body in (b"", b"null", b"[]", b"\xff\xfe", b'{"spec": null}', b'{"spec": {"frames": 1e400}}'):
        res = client.post("/shoot", content=body, headers={"content-type": "application/json"})
        assert res.status_code in (413, 422), (body, res.status_code, res.text)
        assert "Traceback" not in res.text
    assert client.post("/shoot", json={"spec": {"frames": 30}}).status_code == 200


# --- the process --------------------------------------------------------------------------


@pytest.mark.parametrize("sig, workers", [(signal.SIGTERM, 1), (signal.SIGINT, 1), (signal.SIGTERM, 2)])
def test_signal_ends_it_cleanly(sig, workers):
    port = free_port()
    proc = subprocess.Popen(serve_command(port, workers=workers), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        base = f"http://127.0.0.1:{port}"
        wait_healthy(base, proc)
        for _ in range(4):  # every worker answers shots
            assert httpx.post(base + "/shoot", json={"spec": {"frames": 10}}, timeout=60).status_code == 200
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert "stopped" in err and "Traceback" not in err


def test_sigterm_finishes_the_request_in_flight():
    """A request half-sent when SIGTERM arrives is still answered, then the server exits 0."""
    import socket

    port = free_port()
    proc = subprocess.Popen(serve_command(port), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        wait_healthy(f"http://127.0.0.1:{port}", proc)
        body = json.dumps({"spec": {"frames": 30, "movement": {"type": "arcLeft"}}}).encode()
        with socket.create_connection(("127.0.0.1", port), timeout=30) as sock:
            sock.sendall(b"POST /shoot HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                         + f"Content-Length: {len(body)}\r\n\r\n".encode() + body[:10])
            time.sleep(0.5)  # the server has the headers: the request is in flight
            proc.send_signal(signal.SIGTERM)
            time.sleep(0.5)
            sock.sendall(body[10:])
            answer = b""
            while chunk := sock.recv(65536):
                answer += chunk
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    head, _, payload = answer.partition(b"\r\n\r\n")
    assert head.startswith(b"HTTP/1.1 200"), answer[:300]
    assert len(json.loads(payload)["camera"]["position"]) == 30
    assert proc.returncode == 0 and "stopped" in err


def test_loopback_by_default_and_a_warning_for_every_interface():
    port = free_port()
    proc = subprocess.Popen(serve_command(port, host="0.0.0.0"), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        wait_healthy(f"http://127.0.0.1:{port}", proc)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert "warning: --host 0.0.0.0" in err and "network" in err
    help_text = subprocess.run(["lenscraft", "serve", "--help"], capture_output=True, text=True).stdout
    assert "127.0.0.1" in help_text


def test_a_taken_port_is_a_clear_error(url):
    port = int(url.rsplit(":", 1)[1])
    done = subprocess.run(serve_command(port), capture_output=True, text=True, timeout=60)
    assert done.returncode == 1 and f"could not serve on 127.0.0.1:{port}" in done.stderr


def test_each_request_hears_its_own_warnings(client):
    """The library's warnings reach the client (X-LensCraft-Warnings), every time, and only
    the request that raised them, even with other requests running beside it."""
    body = {"spec": {"frames": 10}, "prompt": "a bowl of soup on a table"}

    def pair(_):
        noisy = client.post("/shoot", json=body)
        quiet = client.post("/shoot", json={"spec": {"frames": 10}})
        return noisy, quiet

    with ThreadPoolExecutor(4) as pool:
        for noisy, quiet in pool.map(pair, range(8)):
            assert noisy.status_code == 200 and quiet.status_code == 200
            notes = json.loads(noisy.headers["x-lenscraft-warnings"])
            assert any("no camera direction" in n for n in notes)
            assert "x-lenscraft-warnings" not in quiet.headers
