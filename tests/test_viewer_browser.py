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


def test_camera_view_projects_like_the_lens_module(browser, tmp_path):
    """The page's camera (pose, focal length, sensor aspect) puts the attention box centre
    where geometry/lens.py's project() does, at every frame tried."""
    from lenscraft.geometry.lens import project
    from lenscraft.geometry.rotations import look_at_quat, rotate_about_axis
    from lenscraft.preview.geometry import attention_box

    traj = demo_trajectory(48)
    u = np.linspace(0, 1, 48)
    # aim off the head, roll, and use a non-16:9 sensor, so nothing sits at the centre
    target = traj.subject.center + np.stack([0.4 * np.sin(6 * u), 0.5 - 0.6 * u, 0.2 * u], -1)
    traj.rotation = rotate_about_axis(look_at_quat(traj.position, target), [0, 0, 1], 0.3 * u)
    traj.sensor_mm = np.array([24.0, 18.0])
    page, messages = open_viewer(browser, write_page(traj, tmp_path / "p.html"))
    seen = []
    for i in (0, 11, 30, 47):
        set_frame(page, i)
        lines = page.evaluate("""() => [...document.querySelectorAll('#guides line')].slice(-2)
            .map(l => ['x1', 'x2', 'y1', 'y2'].map(a => Number(l.getAttribute(a))))""")
        x = (lines[0][0] + lines[0][1]) / 2
        y = -(lines[1][2] + lines[1][3]) / 2  # SVG y runs down
        center, _, _ = attention_box(traj.subject, i)
        ndc, _ = project(center[None], traj.position[i], traj.rotation[i],
                         traj.focal_length_mm[i], traj.sensor_mm)
        np.testing.assert_allclose([x, y], ndc[0], atol=1e-4)
        seen.append(ndc[0])
    assert np.ptp(np.array(seen), axis=0).min() > 0.2  # the centre really moved about
    assert _errors(messages) == []


def test_timeline_shows_segments_as_bands(browser, tmp_path):
    """A three-beat sequence with a cut: one band a segment, in order and in proportion to
    its frames, labelled with its movement (tooltip: frames and times), a cut marker where
    the cut starts; clicking a band goes to its first frame; a one-segment shot has none."""
    from lenscraft.preview.demo import demo_sequence
    from lenscraft.preview.segments import segment_rows

    traj = demo_sequence(24.0)
    rows = segment_rows(traj)
    page, messages = open_viewer(browser, write_page(traj, tmp_path / "seq.html"))
    bands = page.locator("#segments .band")
    assert bands.count() == len(rows) == 3
    boxes = [bands.nth(k).bounding_box() for k in range(3)]
    timeline = page.locator("#segments").bounding_box()
    for k, (box, row) in enumerate(zip(boxes, rows)):
        assert row["label"] in bands.nth(k).get_attribute("title")
        assert bands.nth(k).inner_text().startswith(f"{k + 1} ")
        assert f"frames {row['first']}–{row['last']}" in bands.nth(k).get_attribute("title")
        # the band starts where its first frame sits on the timeline
        assert box["x"] - timeline["x"] == pytest.approx(
            timeline["width"] * row["first"] / (traj.n_frames - 1), abs=2)
    assert boxes[0]["x"] < boxes[1]["x"] < boxes[2]["x"]
    assert "truckRight + dollyIn" in bands.nth(0).inner_text()
    cuts = page.locator("#segments .cut")
    assert cuts.count() == 1
    cut_x = cuts.first.bounding_box()["x"] + cuts.first.bounding_box()["width"] / 2
    assert cut_x == pytest.approx(boxes[2]["x"], abs=2)
    # the bands are drawn in their segments' colours, not left blank
    strip = _img(page.locator("#segments").screenshot())
    assert _n_colors(strip) > 20
    bands.nth(2).click(position={"x": 3, "y": 3})
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
    assert page.evaluate("window.lenscraft.frame") == rows[2]["first"]
    assert "segment 3/3" in page.locator("#frame-label").inner_text()
    assert "now" in bands.nth(2).get_attribute("class")
    set_frame(page, rows[1]["first"])
    assert "segment 2/3" in page.locator("#frame-label").inner_text()
    assert _errors(messages) == []
    page.close()

    single, messages = open_viewer(browser, write_page(demo_trajectory(20), tmp_path / "one.html"))
    assert single.locator("#segments .band").count() == 0
    assert "segment" not in single.locator("#frame-label").inner_text()
    assert _errors(messages) == []
