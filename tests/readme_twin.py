"""The README's commands without make (the PowerShell path), run as their POSIX twin on a fresh clone.

Usage: ``python -m tests.readme_twin`` (``make readme-twin``; ``.ci/run`` runs it).  Not a
pytest test: it creates two environments from the package registry (about a
minute each), which the test suite does not do.

For each edition -- the workbook (a fresh ``git clone`` of this checkout's HEAD)
and its student edition (built in the clone, with the solution's two modules
copied in, as a finished homework) -- the first ``powershell`` block of its
README is read and each line run with ``.venv\\Scripts\\`` -> ``.venv/bin/``,
``py -3.11`` -> ``python3.11`` and ``\\`` -> ``/``.  The ``lib.given.lab`` line
(``make lab``) is started with a throwaway config and checked through the server's API (the
workbook's root is served, notebook 01 is what it opens), then shut down; the
self-check must end with ``public checks: Y/Y``; ``lib.given.submission`` must
write the zip.  Prints what ran and how long it took; exits 1 on a failure.
"""

from __future__ import annotations

import json
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request
import zipfile
from pathlib import Path

from lib.given.course import FILES
from lib.given.messages import read
from tests.browser import jupyter_lab

ROOT = Path(__file__).resolve().parents[1]


def powershell_lines(readme: Path) -> list[str]:
    """The lines of the first ```powershell block of a README."""
    text = readme.read_text(encoding="utf-8")
    block = re.search(r"```powershell\n(.*?)```", text, flags=re.S)
    if not block:
        raise SystemExit(f"{readme}: no powershell block")
    return [line for line in block.group(1).splitlines() if line.strip()]


def posix(line: str) -> list[str]:
    """The POSIX twin of one PowerShell line, as an argument list."""
    line = line.replace(".venv\\Scripts\\", ".venv/bin/").replace("py -3.11", "python3.11")
    return shlex.split(line.replace("\\", "/"))


def check_lab(command: list[str], cwd: Path, tmp: Path) -> str:
    with jupyter_lab(command, cwd, tmp, timeout=120) as url:
        token = re.search(r"token=([^&]+)", url).group(1)
        base = url.split("/lab", 1)[0]
        with urllib.request.urlopen(f"{base}/api/contents?token={token}", timeout=30) as reply:
            names = {item["name"] for item in json.load(reply)["content"]}
    missing = {"lib", "data", "notebooks"} - names
    if missing or "/lab/tree/notebooks/01_rotation_formulas.ipynb" not in url:
        raise AssertionError(f"jupyter lab: root holds {sorted(names)}, opens {url}")
    return "serves the workbook's root, opens notebooks/01_rotation_formulas.ipynb"


def run_readme(folder: Path, tmp: Path) -> None:
    print(f"== {folder}")
    for line in powershell_lines(folder / "README.md"):
        command = posix(line)
        start = time.perf_counter()
        if "lib.given.lab" in command:  # make lab's launcher
            note = check_lab(command, folder, tmp / f"lab-{len(list(tmp.iterdir()))}")
        else:
            run = subprocess.run(command, cwd=folder, capture_output=True, text=True, timeout=1800)
            if run.returncode != 0:
                raise AssertionError(f"{' '.join(command)}: exit {run.returncode}\n{run.stdout[-3000:]}{run.stderr[-3000:]}")
            note = (run.stdout.strip().splitlines() or [""])[-1][:100]
            if "lib.given.selfcheck" in command and len(command) == 3:
                score = read("selfcheck.summary", run.stdout)  # its last line, in the edition's language
                if not score or score["passed"] != score["total"]:
                    raise AssertionError(f"self-check: {score}\n{run.stdout[-3000:]}")
                note = f"public checks: {score['passed']}/{score['total']}"
            if "lib.given.submission" in command:
                student_id = command[command.index("--id") + 1]
                with zipfile.ZipFile(folder / "build" / f"hw2-{student_id}.zip") as zf:
                    note = f"build/hw2-{student_id}.zip: {len(zf.namelist())} files"
        print(f"  {time.perf_counter() - start:6.1f} s  {line}\n            -> {note}")


def main() -> int:
    tmp = Path(tempfile.mkdtemp(prefix="readme-twin-"))
    try:
        clone = tmp / "clone"
        subprocess.run(["git", "clone", "--quiet", str(ROOT), str(clone)], check=True)
        run_readme(clone, tmp)
        subprocess.run([str(clone / ".venv/bin/python"), "tools/make_student.py", "--out", "build/student"],
                       cwd=clone, check=True, capture_output=True, timeout=900)
        edition = clone / "build" / "student"
        for name in FILES:  # a finished homework
            shutil.copy2(clone / name, edition / name)
        run_readme(edition, tmp)
    except AssertionError as exc:
        print(f"FAILED: {exc}")
        return 1
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("the README's commands without make work for both editions")
    return 0


if __name__ == "__main__":
    sys.exit(main())
