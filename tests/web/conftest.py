"""Browser tests: the real `kerf serve` (embedded SQLite, serverless broker, its supervised
worker) as a subprocess, driven by Debian's chromium through Playwright's sync API.

Fixtures:

- ``server``: base URL of a `kerf serve` started once per session on a free port with a
  temporary ``KERF_DATA_DIR``; its log is kept under ``test-artifacts/web/``
  (``KerfServer`` starts others, e.g. one that requires tokens).
- ``browser``: one headless chromium (``/usr/bin/chromium`` or ``KERF_TEST_CHROMIUM``).
- ``page``: a fresh 1280×800 page that records every console error and page error; the test
  fails at teardown if there was any it did not declare with ``page.console.allow(regex)``.
- ``shoot(page, name)``: full-page screenshots at 1280×800 and 390×844 into
  ``test-artifacts/screenshots/``.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import urllib.error
import urllib.request
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = REPO_ROOT / "test-artifacts"
SCREENSHOTS = ARTIFACTS / "screenshots"
CHROMIUM = os.environ.get("KERF_TEST_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
DESKTOP = {"width": 1280, "height": 800}
PHONE = {"width": 390, "height": 844}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _get_json(url: str, timeout: float = 2.0):
    with urllib.request.urlopen(url, timeout=timeout) as res:  # noqa: S310 (loopback only)
        return json.loads(res.read().decode())


def _kerf_command() -> list[str]:
    exe = REPO_ROOT / ".venv" / "bin" / "kerf"
    return [str(exe)] if exe.exists() else [shutil.which("kerf") or "kerf"]


class KerfServer:
    """One `kerf serve` subprocess with its own data directory."""

    def __init__(self, name: str, extra_env: dict[str, str] | None = None, *args: str) -> None:
        self.port = _free_port()
        self.base = f"http://127.0.0.1:{self.port}"
        self.data_dir = Path(tempfile.mkdtemp(prefix=f"kerf-{name}-"))
        (ARTIFACTS / "web").mkdir(parents=True, exist_ok=True)
        self.log_path = ARTIFACTS / "web" / f"{name}.log"
        env = {k: v for k, v in os.environ.items() if not k.startswith("KERF_")}
        env.update(
            KERF_DATA_DIR=str(self.data_dir),
            # the editable install maps the packages as namespaces; the checkout must win
            PYTHONPATH=os.pathsep.join(filter(None, [str(REPO_ROOT), env.get("PYTHONPATH")])),
            NUMBA_CACHE_DIR=os.environ.get(
                "NUMBA_CACHE_DIR", str(REPO_ROOT / ".venv" / "numba-cache")
            ),
        )
        env.update(extra_env or {})
        self.env = env
        self.log = open(self.log_path, "w")  # noqa: SIM115 (closed in stop())
        self.proc = subprocess.Popen(
            [*_kerf_command(), "serve", "--host", "127.0.0.1", "--port", str(self.port), *args],
            cwd=REPO_ROOT,
            env=env,
            stdout=self.log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )

    def wait_healthy(self, timeout_s: float = 90) -> None:
        deadline = time.monotonic() + timeout_s
        last = None
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                self.log.flush()
                tail = self.log_path.read_text()[-3000:]
                self.stop()
                pytest.fail(f"kerf serve exited with {self.proc.returncode}:\n{tail}")
            try:
                health = _get_json(f"{self.base}/health")
                if health.get("status") == "ok":
                    return
                last = health
            except (urllib.error.URLError, OSError, ValueError) as exc:
                last = exc
            time.sleep(0.3)
        self.stop()
        pytest.fail(f"kerf serve not healthy in {timeout_s} s (last: {last}); see {self.log_path}")

    def kerf(self, *args: str) -> str:
        """Run another `kerf` command against this server's data directory; its stdout."""
        done = subprocess.run(
            [*_kerf_command(), *args],
            cwd=REPO_ROOT,
            env=self.env,
            capture_output=True,
            text=True,
            timeout=60,
            check=True,
        )
        return done.stdout

    def stop(self) -> None:
        # the server and its supervised worker share the session it was started in
        if self.proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(timeout=10)
        if not self.log.closed:
            self.log.close()
        shutil.rmtree(self.data_dir, ignore_errors=True)


@pytest.fixture(scope="session")
def make_server() -> type[KerfServer]:
    """KerfServer(name, extra_env, *serve_args) for a test that needs a server of its own."""
    return KerfServer


@pytest.fixture(scope="session")
def server() -> Iterator[str]:
    """`kerf serve` (with its worker) on a free loopback port; yields its base URL."""
    srv = KerfServer("server")
    srv.wait_healthy()
    try:
        yield srv.base
    finally:
        srv.stop()


@pytest.fixture(scope="session")
def browser():
    if not Path(CHROMIUM).exists():
        pytest.skip(
            f"the browser tests need Debian's chromium at {CHROMIUM} (apt-get install chromium)"
        )
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            yield b
        finally:
            b.close()


class ConsoleWatch:
    """Every console error/warning and uncaught page error of one page."""

    def __init__(self) -> None:
        self.problems: list[str] = []
        self.allowed: list[re.Pattern[str]] = []

    def on_console(self, msg) -> None:
        if msg.type in ("error", "warning"):
            loc = msg.location or {}
            self.problems.append(
                f"console.{msg.type}: {msg.text} ({loc.get('url', '')}:{loc.get('lineNumber', '')})"
            )

    def on_pageerror(self, err) -> None:
        self.problems.append(f"pageerror: {err}")

    def allow(self, pattern: str) -> None:
        """Declare an expected message (e.g. the 422 a test provokes on purpose)."""
        self.allowed.append(re.compile(pattern))

    def unexpected(self) -> list[str]:
        return [p for p in self.problems if not any(a.search(p) for a in self.allowed)]


@pytest.fixture(scope="session")
def open_page(browser, server) -> Callable:
    """open_page(base_url=server) → (context, page, watch): a watched 1280×800 page."""

    def _open(base_url: str | None = None):
        context = browser.new_context(viewport=DESKTOP, base_url=base_url or server)
        pg = context.new_page()
        watch = ConsoleWatch()
        pg.on("console", watch.on_console)
        pg.on("pageerror", watch.on_pageerror)
        pg.set_default_timeout(15000)
        return context, pg, watch

    return _open


@pytest.fixture
def page(open_page):
    context, pg, watch = open_page()
    pg.console = watch  # type: ignore[attr-defined]
    try:
        yield pg
    finally:
        problems = watch.unexpected()
        context.close()
    assert not problems, "browser console errors:\n" + "\n".join(problems)


@pytest.fixture(scope="session")
def shoot() -> Callable:
    """shoot(page, name): full-page PNGs at 1280×800 and 390×844."""
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)

    def _shoot(pg, name: str) -> None:
        for label, size in (("1280x800", DESKTOP), ("390x844", PHONE)):
            pg.set_viewport_size(size)
            pg.wait_for_timeout(700)  # plotly's responsive relayout after the resize
            pg.evaluate("() => window.scrollTo(0, 0)")  # the sticky top bar stays on top
            pg.screenshot(path=str(SCREENSHOTS / f"{name}-{label}.png"), full_page=True)
        pg.set_viewport_size(DESKTOP)
        pg.wait_for_timeout(300)

    return _shoot


@pytest.fixture(scope="session")
def api_json(server) -> Callable:
    """api_json(path, method="GET", body=None): a plain HTTP call for set-up and checks."""

    def _call(path: str, method: str = "GET", body=None):
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(
            f"{server}/api/v1{path}",
            data=data,
            method=method,
            headers={"Content-Type": "application/json", "Accept": "application/json"},
        )
        with urllib.request.urlopen(req, timeout=10) as res:  # noqa: S310 (loopback only)
            text = res.read().decode()
        return json.loads(text) if text else None

    return _call
