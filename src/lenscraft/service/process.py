"""``lenscraft serve`` in a child process on a free loopback port: for tests, benchmarks
and scripts that need a real server (not an in-process app).

>>> with served() as url:  # doctest: +SKIP
...     urllib.request.urlopen(url + "/health").read()
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from typing import Iterator

from lenscraft.errors import LensCraftError


def free_port() -> int:
    """A TCP port free on 127.0.0.1 right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def serve_command(port: int, host: str = "127.0.0.1", workers: int = 1) -> list[str]:
    """The ``lenscraft serve`` command line (the installed script, else ``python -m lenscraft``)."""
    exe = shutil.which("lenscraft")
    head = [exe] if exe else [sys.executable, "-m", "lenscraft"]
    return head + ["serve", "--host", host, "--port", str(port)] + (
        ["--workers", str(workers)] if workers > 1 else [])


def wait_healthy(url: str, proc: subprocess.Popen | None = None, timeout: float = 60.0) -> dict:
    """Poll ``url``/health until it answers; ``LensCraftError`` if the process dies first or
    nothing answers within ``timeout`` seconds."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if proc is not None and proc.poll() is not None:
            raise LensCraftError(f"lenscraft serve exited with {proc.returncode} before answering")
        try:
            with urllib.request.urlopen(url + "/health", timeout=2) as res:
                return json.loads(res.read())
        except (urllib.error.URLError, ConnectionError, OSError):
            time.sleep(0.1)
    raise LensCraftError(f"{url}/health did not answer within {timeout:g} s")


class ServedURL(str):
    """The base URL of a started server, with the server's process id as ``.pid``."""

    pid: int


@contextlib.contextmanager
def served(port: int | None = None, timeout: float = 60.0, workers: int = 1) -> Iterator[str]:
    """Start ``lenscraft serve`` on ``port`` (default: a free one) with ``workers``
    processes, yield its base URL (a ``ServedURL``: ``.pid`` is the process) once /health
    answers, and stop it with SIGTERM at the end."""
    port = free_port() if port is None else port
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(serve_command(port, workers=workers), env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    url = ServedURL(f"http://127.0.0.1:{port}")
    url.pid = proc.pid
    try:
        wait_healthy(url, proc, timeout)
        yield url
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
