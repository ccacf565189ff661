"""Helpers of the browser tests: Debian's Chromium driven by Playwright, a throwaway JupyterLab.

Nothing here installs anything: where Chromium is absent (a student's laptop)
the tests that need it are skipped with a message; ``.ci/run`` installs it.
"""

from __future__ import annotations

import contextlib
import html
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import time
import urllib.request
from pathlib import Path

import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="headless Chromium not found: install Debian's 'chromium' to run the browser checks"
)
# Chromium as root, headless, with no background traffic (this machine has no network)
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
                 "--no-first-run", "--disable-sync"]


@contextlib.contextmanager
def browser():
    """A Playwright Chromium browser (Debian's binary)."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            yield b
        finally:
            b.close()


def open_laid_out(page, url: str, timeout: float = 60000) -> None:
    """Open ``url`` in ``page`` and wait until it is laid out: loaded, MathJax's first typesetting done and
    book.js's marks made after it (book.js then sets ``data-laid-out`` on the page's root)."""
    page.goto(url)
    page.wait_for_load_state("load")
    page.wait_for_function("document.documentElement.getAttribute('data-laid-out') === '1'", timeout=timeout)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def jupyter_lab(command: list[str], cwd: Path, tmp: Path, env: dict | None = None, timeout: float = 60):
    """Start ``command`` (e.g. ``make -s lab``) with a throwaway Jupyter config; yield the URL it would open.

    The config sets a free port, a token, no browser, and no news pop-up; the
    server's own "open this in a browser" file gives the URL (so the test opens
    exactly what ``make lab`` opens).  The server is shut down through its API
    (that ends its kernels), then its process group is killed if still there.
    """
    port, token = free_port(), "hw2-test-token"
    config, runtime, settings = tmp / "config", tmp / "runtime", tmp / "settings"
    config.mkdir(parents=True)
    (settings / "@jupyterlab" / "apputils-extension").mkdir(parents=True)
    (settings / "@jupyterlab" / "apputils-extension" / "notification.jupyterlab-settings").write_text(
        json.dumps({"fetchNews": "false", "checkForUpdates": False}))
    (config / "jupyter_server_config.py").write_text(
        f"c.ServerApp.port = {port}\nc.ServerApp.port_retries = 0\nc.IdentityProvider.token = '{token}'\n"
        "c.ServerApp.open_browser = False\nc.ServerApp.allow_root = True\nc.ServerApp.ip = '127.0.0.1'\n"
        f"c.LabApp.news_url = None\nc.LabApp.user_settings_dir = {str(settings)!r}\n"
        f"c.LabApp.workspaces_dir = {str(tmp / 'workspaces')!r}\n")
    # HMA_LAB_IP: make lab's launcher listens on loopback only, in a container too (lib/given/lab.py)
    run_env = {**os.environ, **(env or {}), "JUPYTER_CONFIG_DIR": str(config), "JUPYTER_RUNTIME_DIR": str(runtime),
               "HMA_LAB_IP": "127.0.0.1"}
    log = open(tmp / "lab.log", "wb")
    proc = subprocess.Popen(command, cwd=cwd, env=run_env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + timeout
        while True:
            found = [p for p in runtime.glob("jpserver-*-open.html") if "file-to-run" not in p.name]
            link = re.search(r'href="([^"]+)"', found[0].read_text()) if found else None  # written, not just made
            if link:
                break
            if proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"JupyterLab did not start: {(tmp / 'lab.log').read_text()[-2000:]}")
            time.sleep(0.2)
        url = html.unescape(link.group(1))
        yield url
    finally:
        with contextlib.suppress(OSError):
            request = urllib.request.Request(f"http://127.0.0.1:{port}/api/shutdown", method="POST",
                                             headers={"Authorization": f"token {token}"})
            urllib.request.urlopen(request, timeout=10)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        log.close()
