"""The studio (GET / of `lenscraft serve`) in headless Chromium, as a user drives it: type a
prompt and film it, see the 3D views and "N frames"; edit a field and the shot changes;
pick another reading, step back through the takes, upload and download a spec; export a
.glb the Khronos validator passes. Nothing leaves the machine and the console stays clean.

Set LENSCRAFT_STUDIO_SCREENSHOT=docs/img/studio.png to write the docs' screenshot."""

import io
import json
import os
import re
import shutil
import subprocess
from pathlib import Path
from urllib.parse import urlparse

import numpy as np
import pytest

from lenscraft.service.process import served
from lenscraft.viewer.browser import find_chromium, headless_browser

pytest.importorskip("playwright.sync_api", reason="Playwright absent: pip install -e '.[dev]'")
if find_chromium() is None:
    pytest.skip("no system Chromium (apt-get install chromium); .ci/run installs it",
                allow_module_level=True)

from PIL import Image

REPO = Path(__file__).resolve().parents[1]
STATUS = re.compile(r"take (\d+) · (\d+) frames")


@pytest.fixture(scope="module")
def studio():
    with served() as url, headless_browser() as context:
        page = context.new_page()
        page.set_viewport_size({"width": 1400, "height": 860})
        messages, outside = [], []
        page.on("console", lambda m: messages.append((m.type, m.text)))
        page.on("pageerror", lambda e: messages.append(("pageerror", str(e))))
        here = urlparse(url).netloc

        def guard(route):  # every request must go to the server that served the page
            parsed = urlparse(route.request.url)
            if parsed.scheme in ("data", "blob") or parsed.netloc == here:
                route.continue_()
            else:
                outside.append(route.request.url)
                route.abort()

        page.route("**/*", guard)
        page.goto(url + "/")
        page.wait_for_selector("body[data-studio=ready]", timeout=60_000)
        yield page, messages, outside, url


def _take(page, n: int, timeout=120_000) -> int:
    """Wait until the status shows take ``n``; its frame count."""
    from playwright.sync_api import TimeoutError as Timeout

    try:
        page.wait_for_function(
            f"(document.querySelector('[data-testid=status]').textContent.match(/take (\\d+) · /) || [])[1] === '{n}'",
            timeout=timeout)
    except Timeout:
        pytest.fail(f"no take {n}; the status says {page.get_by_test_id('status').inner_text()!r}")
    m = STATUS.search(page.get_by_test_id("status").inner_text())
    assert m and int(m.group(1)) == n
    return int(m.group(2))


def _img(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), float)


def _drawn(page) -> dict:
    return json.loads(page.locator("#lenscraft-data").text_content())


def test_the_studio_end_to_end(studio, tmp_path):
    page, messages, outside, url = studio
    # 1. a prompt, filmed
    page.get_by_test_id("prompt").fill("start on a close-up of her and slowly pull back to a wide shot")
    page.get_by_test_id("shoot").click()
    frames = _take(page, 1)
    assert frames == 30 and "30 frames" in page.get_by_test_id("status").inner_text()
    canvas = page.get_by_test_id("viewer").locator("canvas")
    assert canvas.count() == 2  # the world view and the camera view
    world = _img(page.locator("#world-stage canvas").screenshot())
    assert world.std() > 10
    first = _drawn(page)
    # the prompt's reading filled the editor
    assert page.locator('[data-testid=scd] [data-field="initial.shot_size"]').input_value() == "closeUp"
    assert page.locator("#readings li").count() == 5

    # 2. one field edited: the shot changes
    shot_before = _img(page.locator("#shot-frame").screenshot())
    page.locator('[data-testid=scd] [data-field="initial.camera_angle"]').select_option("high")
    assert _take(page, 2) == 30
    second = _drawn(page)
    assert second["shot"]["initial"]["camera_angle"] == "high"
    assert np.abs(np.array(second["position"]) - np.array(first["position"])).max() > 0.05
    assert np.abs(_img(page.locator("#shot-frame").screenshot()) - shot_before).mean() > 2
    raw = json.loads(page.locator("#raw").input_value())
    assert raw["initial"]["camera_angle"] == "high"
    # frames and fps are fields too
    page.locator('[data-testid=scd] [data-field="frames"]').fill("48")
    page.locator('[data-testid=scd] [data-field="frames"]').press("Tab")
    assert _take(page, 3) == 48

    # 3. export a .glb of the take: the Khronos validator passes it
    with page.expect_download() as dl:
        page.locator('button[data-export="gltf"]').click()
    glb = tmp_path / dl.value.suggested_filename
    dl.value.save_as(glb)
    assert glb.suffix == ".glb"
    _validate_glb(glb)

    # 4. download the spec, change it on disk, upload it: a take of the uploaded spec
    with page.expect_download() as dl:
        page.locator("#download-spec").click()
    spec = json.loads(Path(dl.value.path()).read_text())
    assert spec["frames"] == 48 and spec["initial"]["camera_angle"] == "high"
    for key in ("segments", "final"):  # a v1 shot now: one arc
        spec.pop(key, None)
    spec["movement"] = {"type": "arcLeft"}
    spec["frames"] = 36
    (tmp_path / "spec.json").write_text(json.dumps(spec))
    page.locator("#upload-spec").set_input_files(str(tmp_path / "spec.json"))
    assert _take(page, 4) == 36
    assert page.locator('[data-testid=scd] [data-field="movement.type"]').input_value() == "arcLeft"

    # 5. step back to take 2 in the history: its shot is drawn again, its spec is edited
    page.locator('#takes li[data-take="2"]').click()
    page.wait_for_function("document.querySelector('[data-testid=status]').textContent.startsWith('take 2 ')")
    assert _drawn(page)["position"] == second["position"]
    assert page.locator('[data-testid=scd] [data-field="frames"]').input_value() == "30"

    if os.environ.get("LENSCRAFT_STUDIO_SCREENSHOT"):
        page.locator('#takes li[data-take="1"]').click()
        page.wait_for_function("document.querySelector('[data-testid=status]').textContent.startsWith('take 1 ')")
        page.locator("#side").evaluate("el => { el.scrollTop = 0; }")
        page.evaluate("() => { window.lenscraft.setFrame(22); "
                      "return new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r))); }")
        page.screenshot(path=os.environ["LENSCRAFT_STUDIO_SCREENSHOT"])

    assert outside == []
    assert [(t, m) for t, m in messages if t in ("error", "pageerror")] == []


def test_a_v2_segment_and_the_model_engine(studio):
    page, messages, outside, url = studio
    n = int(STATUS.search(page.get_by_test_id("status").inner_text()).group(1))
    page.locator('[data-testid=scd] [data-field="segments+"]').click()  # the movement becomes segment 1
    page.wait_for_function(f"!document.querySelector('[data-testid=status]').textContent.startsWith('take {n} ')",
                           timeout=120_000)
    raw = json.loads(page.locator("#raw").input_value())
    assert "segments" in raw and "movement" not in raw
    page.locator("#engine").select_option("model")
    page.wait_for_function("document.querySelector('[data-testid=status]').textContent.includes('· model ·') "
                           "|| document.querySelector('[data-testid=status]').classList.contains('failed')",
                           timeout=180_000)
    status = page.get_by_test_id("status").inner_text()
    # the model films v1 shots; a v2 spec it cannot take is refused with the field named
    assert "· model ·" in status or "could not film" in status
    assert outside == []
    assert [(t, m) for t, m in messages if t in ("pageerror",)] == []


def _validate_glb(path: Path) -> None:
    node = shutil.which("node")
    validator = REPO / "node_modules" / "gltf-validator"
    if node is None or not validator.exists():
        pytest.skip("the Khronos glTF validator needs node and `npm ci` (package.json); .ci/run does both")
    done = subprocess.run([node, str(REPO / "tests" / "gltf_validate.cjs"), str(path)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["issues"]["numErrors"] == 0, report["issues"]["messages"][:5]
    assert report["info"]["animationCount"] >= 1  # the camera path, animated
