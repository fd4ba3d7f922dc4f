"""The viewer in headless Chromium (Debian's package, driven by Playwright): the page
renders, scrubbing changes the camera view, playing advances frames, no console errors,
nothing fetched from the network, hostile text stays text."""

import io

import numpy as np
import pytest

from lenscraft.preview.demo import demo_trajectory
from lenscraft.viewer import write_page
from lenscraft.viewer.browser import find_chromium, headless_browser, open_viewer, set_frame

pytest.importorskip("playwright.sync_api", reason="Playwright absent: pip install -e '.[dev]'")
if find_chromium() is None:
    pytest.skip("no system Chromium (apt-get install chromium); .ci/run installs it",
                allow_module_level=True)

from PIL import Image


@pytest.fixture(scope="module")
def browser():
    with headless_browser() as context:
        yield context


def _img(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), float)


def _errors(messages):
    return [(t, m) for t, m in messages if t in ("error", "pageerror")]


def _offline(page, requests):
    """Record every request that is not the page itself or an inlined data: URL."""
    page.on("request", lambda r: requests.append(r.url)
            if not (r.url.startswith("data:") or r.url.startswith("file:")) else None)


def test_renders_scrubs_and_plays(browser, tmp_path):
    traj = demo_trajectory(48)
    page, messages = open_viewer(browser, write_page(traj, tmp_path / "view.html"))
    whole = _img(page.screenshot())
    assert whole.std() > 25  # a drawn page, not blank
    world = _img(page.locator("#world-stage canvas").screenshot())
    shot0 = _img(page.locator("#shot-frame").screenshot())
    for view in (world, shot0):
        assert view.std() > 10 and _n_colors(view) > 50
    # the subject's (translucent) blue is in the camera view, near the frame's centre
    bluish = shot0[..., 2] - shot0[..., 0] > 25
    h, w = bluish.shape
    assert bluish.mean() > 0.01 and bluish[h // 4: 3 * h // 4, w // 3: 2 * w // 3].mean() > 0.05

    # scrub with the keyboard on the slider, as a user would
    page.locator("#scrub").focus()
    page.keyboard.press("End")
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
    assert page.evaluate("window.lenscraft.frame") == traj.n_frames - 1
    assert "frame 47 / 47" in page.locator("#frame-label").inner_text()
    shot_end = _img(page.locator("#shot-frame").screenshot())
    assert shot_end.shape == shot0.shape
    assert np.abs(shot_end - shot0).mean() > 5  # the camera view changed
    set_frame(page, 0)
    again = _img(page.locator("#shot-frame").screenshot())
    assert np.abs(again - shot0).mean() < 1.0  # and frame 0 looks as it did

    page.locator("#play").click()
    page.wait_for_function("window.lenscraft.frame > 3", timeout=10_000)
    assert page.evaluate("window.lenscraft.playing")
    page.locator("#play").click()
    assert not page.evaluate("window.lenscraft.playing")
    assert _errors(messages) == []


def test_offline_and_no_errors_without_subject(browser, tmp_path):
    page = browser.new_page()
    requests, messages = [], []
    _offline(page, requests)
    page.on("console", lambda m: messages.append((m.type, m.text)))
    page.on("pageerror", lambda e: messages.append(("pageerror", str(e))))
    page.goto(write_page(demo_trajectory(20, subject=False), tmp_path / "p.html").as_uri())
    page.wait_for_function("window.lenscraft && window.lenscraft.ready === true", timeout=60_000)
    a = _img(page.locator("#shot-frame").screenshot())
    set_frame(page, 19)
    b = _img(page.locator("#shot-frame").screenshot())
    assert a.std() > 5 and np.abs(a - b).mean() > 2
    assert requests == []
    assert _errors(messages) == []
    assert page.locator("#scd-details").is_hidden()
    page.close()


def test_hostile_text_stays_text(browser, tmp_path):
    traj = demo_trajectory(6)
    nasty = '</script><script>window.pwned=1</script><img src=x onerror="window.pwned=2">'
    traj.subject.class_name = nasty
    traj.shot = {"movement": {"type": "dollyIn"}, "note": nasty}
    page, messages = open_viewer(browser, write_page(traj, tmp_path / "p.html"))
    assert page.evaluate("window.pwned") is None
    assert nasty in page.locator("#world-legend").inner_text()
    assert page.locator("#world-legend img").count() == 0
    assert _errors(messages) == []


def _n_colors(px):
    """Number of distinct RGB colours of an image (H, W, 3)."""
    rgb = px.astype(np.int64).reshape(-1, 3)
    return len(np.unique(rgb[:, 0] << 16 | rgb[:, 1] << 8 | rgb[:, 2]))
