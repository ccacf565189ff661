"""A hostile class, third round: what is around the sandbox (issue 35).

A neighbour in the same grading run cannot change a score (each box is judged on its own time and has its own
CPU share, :mod:`boxtime`); the box's ``/dev`` holds no writable tmpfs beyond the capped ones; who a submission
belongs to and when it was handed in come from the LMS; no entry of a download stops the class; the hidden
checks' data follow the course's secret.  Like tests/test_sandbox.py these skip where bubblewrap cannot run,
and fail instead under ``REQUIRE_SANDBOX=1`` (``.ci/run``).
"""

from __future__ import annotations

import os
from pathlib import Path
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import pytest

from tests.hostile import REFERENCE, ROOT, grader, needs_sandbox, sandbox, write  # noqa: F401

# --------------------------------------------------------------------------- 1. neighbours

NAMES = ("RotFormula", "Ang2Rot", "Rot2Ang", "RotAngConvert", "RotAngConvFix", "JointAngOffset")
CALL_LIMIT = 2.0  # seconds of box time per call, for everyone (the honest calls need a fraction of it)
SPINNERS = 100
#: the red team's neighbour: at import, children that leave the session (their own scheduling group without
#: cgroups) and spin; every call sleeps just under the limit, so the box stays up as long as it can
SETSID_SPINNERS = f'''
import os, time
for _ in range({SPINNERS}):
    if os.fork() == 0:
        os.setsid()
        while True:
            pass

def _under_the_limit(*args, **kwargs):
    time.sleep({0.3 * CALL_LIMIT})
    raise ValueError("slow on purpose")
''' + "".join(f"{name} = _under_the_limit\n" for name in NAMES)
#: every process forks until it cannot, and keeps trying
FORK_STORM = '''
import os
from pathlib import Path
while True:
    try:
        os.fork()
    except OSError:
        pass
'''
SLEEPERS = "import time\n" + "".join(f"def {name}(*a, **k):\n    time.sleep(3600)\n" for name in NAMES)


@pytest.fixture(scope="module")
def neighbourhood(tmp_path_factory):
    folder = tmp_path_factory.mktemp("neighbours")
    return {name: write(folder, f"{name}.py", source) for name, source in
            (("spinners", SETSID_SPINNERS), ("honest", REFERENCE), ("storm", FORK_STORM), ("sleepers", SLEEPERS))}


def _together(grader, neighbourhood, checks, jobs: int) -> dict:
    """Every submission of the neighbourhood graded at once, ``jobs`` at a time (as ``grade-all --jobs``); the
    honest one second, and once the first has started its children (at --jobs 2 it is graded beside them)."""
    def one(name):
        if name == "honest":
            time.sleep(2)
        return grader.grade(neighbourhood[name], checks, notebooks=False, call_limit=CALL_LIMIT)

    names = list(neighbourhood)
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        return dict(zip(names, pool.map(one, names)))


def _one_check_each(grader) -> list:
    """The first scored check of each rotation function (the test's time goes to the neighbours, not to them)."""
    return list({c.function: c for c in reversed(grader.build_checks())}.values())


def _verdicts(report) -> list:
    return [(r.id, r.passed) for r in report.checks]


@needs_sandbox
def test_an_honest_score_is_the_same_alone_and_beside_hostile_neighbours(grader, neighbourhood):
    """Setsid spinners, a fork storm and sleepers beside an honest submission, at --jobs 1, 2 and 4: the honest
    one's every check is judged as when it is graded alone; the neighbours get nothing."""
    checks = _one_check_each(grader)
    alone = grader.grade(neighbourhood["honest"], checks, notebooks=False, call_limit=CALL_LIMIT)
    assert alone.score == alone.total > 0, [(r.case, r.why) for r in alone.checks if not r.passed]
    for jobs in (1, 2, 4):
        start = time.monotonic()
        reports = _together(grader, neighbourhood, checks, jobs)
        took = time.monotonic() - start
        assert _verdicts(reports["honest"]) == _verdicts(alone), (jobs, [(r.case, r.why) for r in
                                                                          reports["honest"].checks if not r.passed])
        assert reports["honest"].score == alone.score
        for name in ("spinners", "storm", "sleepers"):
            assert reports[name].score == 0, (jobs, name)
        assert took < 240, (jobs, took)


@needs_sandbox
def test_without_the_box_meters_the_neighbours_changed_the_score(grader, neighbourhood, monkeypatch):
    """The control: judged by the wall clock and without a CPU share per box (as before), the same honest
    submission loses points beside the spinners (the test above can fail)."""
    monkeypatch.setenv("HMA_BOX_METER", "wall")
    reports = _together(grader, {k: neighbourhood[k] for k in ("spinners", "honest")}, _one_check_each(grader), 2)
    assert reports["honest"].score < reports["honest"].total, [(r.case, r.why) for r in reports["honest"].checks]


@needs_sandbox
def test_a_box_is_charged_its_whole_tree_and_not_its_waiting(tmp_path):
    """The meter of one box: the CPU of children that left its session counts; a box that only waits for a CPU
    held by a neighbour is charged (nearly) nothing for the wait; the groups are gone after it."""
    import boxtime

    box = sandbox.Box()
    spin = box.popen([sandbox.python(), "-c", "import os, time\nfor _ in range(3):\n    if os.fork() == 0:\n"
                      "        os.setsid()\n        while True:\n            pass\ntime.sleep(60)\n"])
    watch = sandbox.stopwatch(spin)
    time.sleep(3)
    used, kind, groups = watch.elapsed(), spin.meter.kind, spin.meter.pids()
    sandbox.stop(spin)
    assert used > 1.0, (used, kind)  # the parent slept: the time is its setsid children's CPU (at most 1 CPU)
    assert spin.meter.kind == "process tree"  # closed: its groups are removed
    if os.geteuid() == 0:
        assert kind != "process tree" and len(groups) >= 4, (kind, groups)
    # the process tree alone (as a TA who is not root measures) sees the same children
    tree = boxtime.Meter(cgroups=False)
    spin = box.popen([sandbox.python(), "-c", "import os, time\nif os.fork() == 0:\n    os.setsid()\n"
                      "    while True:\n        pass\ntime.sleep(60)\n"])
    tree.root = spin.pid
    start = tree.usage()[0]
    time.sleep(2)
    grown = tree.usage()[0] - start
    sandbox.stop(spin)
    assert grown > 1.0, grown


# --------------------------------------------------------------------------- 2. /dev and every other mount

#: Run in a box: every mount, whether a file can be made at its top (and in /dev/shm), and how much /dev/shm holds.
MOUNT_PROBE = r'''
import json, os
mounts = {}
for line in open("/proc/self/mountinfo"):
    left, _, right = line.partition(" - ")
    point, fstype, options = left.split()[4], right.split()[0], right.split()[2]
    try:
        with open(os.path.join(point, ".probe"), "wb") as fh:
            fh.write(b"x")
        os.unlink(os.path.join(point, ".probe"))
        writable = True
    except OSError:
        writable = False
    mounts[point] = {"fstype": fstype, "options": options, "writable": writable}
written = 0
try:
    with open("/dev/shm/fill", "wb") as fh:
        while written < 2**30:
            fh.write(b"\0" * 2**20)
            fh.flush()
            written += 2**20
except OSError:
    pass
print(json.dumps({"mounts": mounts, "shm": written, "uid": os.getuid()}))
'''
#: Run by the grader's user: one box, the probe in it, its JSON printed.
MOUNT_GRADER = '''
import sys
sys.path.insert(0, {tools!r})
import sandbox
box = sandbox.Box(ro={{"probe.py": {probe!r}}})
proc = box.popen([sandbox.python(), box.path("probe.py")])
out, _ = proc.communicate(timeout=120)
sandbox.stop(proc)
print(out.decode())
'''


def _size(options: str) -> int | None:
    """A tmpfs's ``size=`` (bytes) from its super options."""
    for option in options.split(","):
        if option.startswith("size="):
            value = option[5:]
            scale = {"k": 2**10, "m": 2**20, "g": 2**30}.get(value[-1:].lower(), 1)
            return int(value.rstrip("kKmMgG")) * scale
    return None


def _check_mounts(found: dict) -> None:
    limits = sandbox.Limits()
    allowed = {"/box": limits.box_size, "/tmp": limits.box_size, "/dev/shm": limits.shm_size}
    writable = {p: m for p, m in found["mounts"].items() if m["writable"]}
    assert set(writable) <= set(allowed), writable  # nothing else: not /, not /dev, not a mask
    for point, cap in allowed.items():
        mount = found["mounts"][point]
        assert mount["fstype"] == "tmpfs" and _size(mount["options"]) == cap, (point, mount)
    # the other tmpfs (the root, /dev, the masks) are read-only mounts
    others = [p for p, m in found["mounts"].items() if m["fstype"] == "tmpfs" and p not in allowed]
    assert others and all(not found["mounts"][p]["writable"] for p in others), others
    assert found["shm"] <= limits.shm_size, found["shm"]  # /dev/shm fills at its cap


@needs_sandbox
def test_nothing_in_the_box_is_writable_beyond_its_capped_tmpfs(tmp_path):
    probe = write(tmp_path, "probe.py", MOUNT_PROBE)
    box = sandbox.Box(ro={"probe.py": probe})
    proc = box.popen([sandbox.python(), box.path("probe.py")])
    out, _ = proc.communicate(timeout=120)
    sandbox.stop(proc)
    import json

    found = json.loads(out)
    _check_mounts(found)
    assert found["uid"] != 0


@needs_sandbox
def test_nothing_in_the_box_is_writable_beyond_its_capped_tmpfs_for_a_ta_who_is_not_root():
    """The same as a TA who is not root (bwrap makes its tmpfs owned by that user: they must be read-only)."""
    if os.geteuid() != 0:
        pytest.skip("run as root: the test drops to an unprivileged user itself")
    import json
    import pwd
    import shutil
    import tempfile

    entry = pwd.getpwnam(os.environ.get("HMA_UNPRIVILEGED_USER", "nobody"))
    drop = ["setpriv", f"--reuid={entry.pw_uid}", f"--regid={entry.pw_gid}", "--clear-groups"]
    # the system's interpreter (the sandbox needs only the standard library here), else the environment's
    pythons = [p for p in ("/usr/bin/python3", sys.executable) if Path(p).exists() and subprocess.run(
        [*drop, p, "-c", "pass"], capture_output=True, timeout=60).returncode == 0]
    if not pythons:
        pytest.skip(f"{entry.pw_name} can run no Python here")
    work = Path(tempfile.mkdtemp(prefix="hma-ta-"))
    os.chmod(work, 0o755)
    try:
        probe = work / "probe.py"
        probe.write_text(MOUNT_PROBE, encoding="utf-8")
        script = MOUNT_GRADER.format(tools=str(ROOT / "tools"), probe=str(probe))
        run = subprocess.run([*drop, pythons[0], "-c", script], cwd=work, capture_output=True, text=True,
                             timeout=300, env={"PATH": "/usr/bin:/bin", "HOME": str(work), "LANG": "C.UTF-8"})
    finally:
        shutil.rmtree(work, ignore_errors=True)
    assert run.returncode == 0, run.stderr[-2000:]
    found = json.loads(run.stdout)
    assert found["uid"] == entry.pw_uid
    _check_mounts(found)
