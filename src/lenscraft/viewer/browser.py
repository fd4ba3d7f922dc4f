"""Drive the viewer page in headless Chromium (Debian's ``chromium`` package) through
Playwright, for tests and for screenshots in the docs:

    python -m lenscraft.viewer.browser TRAJ.json OUT.png [--frame N]

Playwright comes with the ``dev`` extra and never downloads a browser here: it launches
the system Chromium at ``CHROMIUM``. WebGL runs on SwiftShader, Chromium's software
renderer, so no GPU is needed.
"""

from __future__ import annotations

import contextlib
import shutil
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

from lenscraft.errors import MissingDependencyError

#: Flags for Chromium as root in a container, offline, with software WebGL.
CHROMIUM_ARGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
)
VIEWPORT = {"width": 1400, "height": 860}


def find_chromium() -> str | None:
    """Path of the system Chromium, or None."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


@contextlib.contextmanager
def headless_browser() -> Iterator[object]:
    """A Playwright ``Browser`` on the system Chromium, with a fresh profile folder."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        raise MissingDependencyError(
            "the headless browser needs Playwright: pip install 'lenscraft[dev]' (or playwright)"
        ) from None
    exe = find_chromium()
    if exe is None:
        raise MissingDependencyError("no Chromium found: apt-get install chromium")
    with tempfile.TemporaryDirectory(prefix="lenscraft-chromium-") as profile, sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            profile, executable_path=exe, headless=True, args=list(CHROMIUM_ARGS),
            viewport=VIEWPORT,
        )
        try:
            yield context
        finally:
            context.close()


def open_viewer(context, html_path: str | Path, timeout_ms: float = 60_000):
    """Open a written viewer page in a new tab and wait until it has drawn. Returns
    (page, messages), messages being the console's and uncaught errors as
    ``(type, text)`` pairs, filled as they come."""
    page = context.new_page()
    messages: list[tuple[str, str]] = []
    page.on("console", lambda m: messages.append((m.type, m.text)))
    page.on("pageerror", lambda e: messages.append(("pageerror", str(e))))
    page.goto(Path(html_path).resolve().as_uri())
    page.wait_for_function("window.lenscraft && window.lenscraft.ready === true",
                           timeout=timeout_ms)
    return page, messages


def set_frame(page, frame: int) -> None:
    """Show ``frame`` and wait for the next two paints."""
    page.evaluate("(i) => window.lenscraft.setFrame(i)", frame)
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


def screenshot(traj_path: str | Path, out_png: str | Path, frame: int | None = None) -> Path:
    """Write the viewer page of a trajectory file and save a screenshot of it."""
    from lenscraft.trajectory import Trajectory
    from lenscraft.viewer.page import write_page

    traj = Trajectory.load(traj_path)
    with tempfile.TemporaryDirectory() as tmp, headless_browser() as context:
        html = write_page(traj, Path(tmp) / "view.html")
        page, _ = open_viewer(context, html)
        set_frame(page, traj.n_frames // 2 if frame is None else frame)
        page.screenshot(path=str(out_png))
    return Path(out_png)


def main(argv: list[str] | None = None) -> int:
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("trajectory")
    ap.add_argument("out_png")
    ap.add_argument("--frame", type=int, default=None)
    a = ap.parse_args(sys.argv[1:] if argv is None else argv)
    screenshot(a.trajectory, a.out_png, a.frame)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
