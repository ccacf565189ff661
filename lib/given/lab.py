"""``make lab``: JupyterLab at the workbook's folder, notebook 01 open, and a link that works where it runs.

``python -m lib.given.lab`` (what ``make lab`` runs; the README gives the same line without make):

1. brings each notebook and its ``.py`` in line (:mod:`lib.given.pairs`);
2. starts ``jupyter lab`` with the workbook's folder as its root (``lib/``, ``data/``,
   ``notebooks/`` in the file browser; no ``*.egg-info``), notebook 01 open and the
   file browser at the root (:data:`OPEN`);
3. prints one link that works: ``…/lab/tree/notebooks/01_rotation_formulas.ipynb?file-browser-path=/&token=…``.
   Jupyter's own lines print the token after a second ``?`` (``…?file-browser-path=/?token=…``),
   which a browser without the server's cookie takes for no token at all (``302 → /login``); those
   lines are passed on mended.

Where it runs decides the rest (:func:`place`):

* on a laptop: the browser opens by itself, as ``jupyter lab`` does;
* in a container (``/.dockerenv``, ``/run/.containerenv``): the server listens on all of the
  container's interfaces (``0.0.0.0``, so a published port reaches it) and opens no browser; the link
  says ``127.0.0.1`` and the port to publish (``docker run -p 8888:8888 …``);
* over SSH without a display: no browser; the ``ssh -L`` line that carries the port home;
* on the course's JupyterHub (``JUPYTERHUB_SERVICE_PREFIX``): no second server; the link of notebook 01
  in the Lab already running.

``HMA_LAB_IP`` sets the address to listen on (the tests: ``127.0.0.1``); any further
arguments go to ``jupyter lab`` (``python -m lib.given.lab --port 9999``).
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from urllib.parse import quote

NOTEBOOK = "notebooks/01_rotation_formulas.ipynb"
#: what Lab opens: notebook 01, the file browser at the workbook's root
OPEN = f"/lab/tree/{NOTEBOOK}?file-browser-path=/"
#: build litter kept out of the file browser (besides Jupyter's own list)
HIDDEN = ("*.egg-info",)
#: Jupyter's link with the token after a second "?": the token becomes part of the first parameter
SECOND_QUERY = re.compile(r"(\?[^\s?#]*)\?token=")


def place(env=os.environ) -> str:
    """Where Lab runs: ``hub``, ``container``, ``ssh`` (a remote shell, no display) or ``local``."""
    if env.get("JUPYTERHUB_SERVICE_PREFIX"):
        return "hub"
    if Path("/.dockerenv").exists() or Path("/run/.containerenv").exists() or env.get("container"):
        return "container"
    if (env.get("SSH_CONNECTION") or env.get("SSH_CLIENT")) and not (env.get("DISPLAY") or env.get("WAYLAND_DISPLAY")):
        return "ssh"
    return "local"


def mend(line: str) -> str:
    """One line of Jupyter's output, its links' token after ``&`` (``?a=1?token=x`` -> ``?a=1&token=x``)."""
    return SECOND_QUERY.sub(r"\1&token=", line)


def link(host: str, port: int, token: str, base_url: str = "/") -> str:
    """The link of notebook 01 with the token that lets any browser in."""
    url = f"http://{host}:{port}{base_url.rstrip('/')}{OPEN}"
    return url + (f"&token={quote(token)}" if token else "")


def command(where: str, extra: list[str], env=os.environ) -> list[str]:
    """The ``jupyter lab`` command line for ``where`` (see the module docstring)."""
    from jupyter_server.services.contents.filemanager import FileContentsManager

    hidden = list(dict.fromkeys(FileContentsManager().hide_globs + list(HIDDEN)))
    cmd = [sys.executable, "-m", "jupyterlab", "--ServerApp.root_dir=.", f"--LabApp.default_url={OPEN}",
           f"--ContentsManager.hide_globs={json.dumps(hidden)}"]
    ip = env.get("HMA_LAB_IP") or ("0.0.0.0" if where == "container" else None)
    if ip:
        cmd.append(f"--ServerApp.ip={ip}")
    if where in ("container", "ssh"):
        cmd.append("--no-browser")
    if hasattr(os, "geteuid") and os.geteuid() == 0 and "--allow-root" not in extra:
        cmd.append("--allow-root")  # as root (a container, a VM's only user) Lab refuses to start without it
    return cmd + extra


def hub_link(env=os.environ, cwd: Path | None = None) -> str:
    """On a hub: the path of notebook 01 in the Lab already running (the server's root is the home folder)."""
    cwd = (cwd or Path.cwd()).resolve()
    home = Path(env.get("HOME", str(Path.home()))).resolve()
    folder = cwd.relative_to(home).as_posix() if cwd.is_relative_to(home) else ""
    path = "/".join(p for p in (folder, NOTEBOOK) if p)
    return f"{env['JUPYTERHUB_SERVICE_PREFIX'].rstrip('/')}/lab/tree/{quote(path)}"


def advice(where: str, url: str, port: int) -> list[str]:
    """The lines printed once the server is up (zh-TW)."""
    lines = ["", "JupyterLab 已啟動。在瀏覽器打開這個連結(整行複製,token 也要):", f"    {url}"]
    if where == "container":
        lines.append(f"在容器 (container) 裡:請在主機 (host) 的瀏覽器打開它;容器的連接埠要發布出來,"
                     f"例如 docker run -p {port}:{port} …(主機上的埠號不同時,把連結裡的 {port} 換成它)。")
    elif where == "ssh":
        lines.append(f"在遠端 (SSH) 的機器上:先在你自己的電腦執行 ssh -N -L {port}:127.0.0.1:{port} 使用者@這台機器,"
                     "再在自己的瀏覽器打開上面的連結。")
    lines += ["結束:在這個終端機按 Ctrl+C,再按 y。", ""]
    return lines


def _server_info(runtime: Path, pid: int) -> dict | None:
    info = runtime / f"jpserver-{pid}.json"
    try:
        return json.loads(info.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def main(argv=None) -> int:
    extra = list(sys.argv[1:] if argv is None else argv)
    from lib.given.pairs import PairError, sync

    try:
        sync(Path.cwd())
    except PairError as exc:
        print(f"make lab: {exc}", file=sys.stderr)
        return 2
    where = place()
    if where == "hub":
        print(f"你已經在課程的 JupyterHub 上,不必再開一個 JupyterLab:在左邊的檔案瀏覽器打開 {NOTEBOOK},"
              f"或在瀏覽器的網址列把 {os.environ['JUPYTERHUB_SERVICE_PREFIX']} 之後的部分換成:\n    {hub_link()}")
        return 0
    from jupyter_core.paths import jupyter_runtime_dir

    runtime = Path(jupyter_runtime_dir())
    proc = subprocess.Popen(command(where, extra), stderr=subprocess.PIPE, text=True, encoding="utf-8",
                            errors="replace", bufsize=1)
    # Ctrl+C reaches JupyterLab too (it asks before it stops); this process waits for it
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "SIGTERM"):
        signal.signal(signal.SIGTERM, lambda *_: proc.terminate())

    banner = threading.Event()  # Jupyter has printed its "copy and paste one of these URLs" lines

    def pump():
        seen = False
        for line in proc.stderr:
            sys.stderr.write(mend(line))
            sys.stderr.flush()
            seen = seen or "copy and paste" in line
            if seen and "token=" in line:
                banner.set()

    reader = threading.Thread(target=pump, daemon=True)
    reader.start()
    while proc.poll() is None:
        info = _server_info(runtime, proc.pid)
        if info:
            host = "127.0.0.1" if where == "container" or info.get("hostname") in ("0.0.0.0", "", "localhost") \
                else info.get("hostname", "127.0.0.1")
            url = link(host, info["port"], info.get("token", ""), info.get("base_url", "/"))
            banner.wait(timeout=5)  # after Jupyter's own lines, not among them
            print("\n".join(advice(where, url, info["port"])), flush=True)
            break
        time.sleep(0.2)
    code = proc.wait()
    reader.join(timeout=5)
    return code


if __name__ == "__main__":
    sys.exit(main())
