"""The class hub's spawner: each student's server as a Unix user of their own, in a view of their own home only.

:class:`ClassSpawner` (JupyterHub's ``LocalProcessSpawner``, read by
``jupyterhub_config.py``) starts ``jupyterhub-singleuser`` for student ``<name>``

* as the Unix user ``hma-hub-<name>`` (created on first log-in: a system user,
  no shell, its own group, no other group), never as root nor as the hub's user;
* with the home ``HMA_HUB_ROOT/home/<name>`` owned by that user, mode 0700;
* inside a bubblewrap sandbox (``tools/sandbox.py``'s :class:`sandbox.View`):
  read-only ``/usr`` and ``/etc``, the students' environment (``HMA_HUB_VENV``),
  the student edition's repository (``HMA_HUB_EDITION``, for nbgitpuller), the
  student's own home (writable), private ``/tmp`` and ``/dev/shm``, its own PID
  namespace (no other student's process is visible, nor the hub's) -- nothing
  else of the machine: not the instructor's workbook (its reference ``lib/``,
  ``.course-secret``), not the hub's folder (its database, cookie secret, log),
  not another student's home; the network is the machine's (the proxy and the
  hub reach the server on the loopback), and a fresh, empty session keyring.

A student's server can only be stopped by the hub (its token's scopes are its
own server's) or by a user who may signal another uid (root).  ``HMA_HUB_ROOT``
and the hub's files are root's, mode 0700/0600 (``tools/hub.py`` starts the hub
with umask 077).  Names are checked by the authenticator
(``username_pattern``, :data:`hub.USERNAME_PATTERN`): lower-case letters, digits
and ``-``, short enough that ``hma-hub-<name>`` is always a valid Unix name.
"""

from __future__ import annotations

import asyncio
import os
import pwd
import shlex
import subprocess
import sys
import time
from pathlib import Path
from subprocess import Popen

from jupyterhub.spawner import LocalProcessSpawner
from jupyterhub.utils import random_port
from traitlets import Unicode

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tools/: the grader's sandbox view, hub.py
import sandbox  # noqa: E402
from hub import unix_name  # noqa: E402

COMMENT = "HMA class hub student"  # the users this spawner made (it never takes over another user)
TMP_SIZE = 512 * 2**20  # a student's /tmp
SHM_SIZE = 64 * 2**20  # and /dev/shm


def ensure_user(student: str, home: Path) -> pwd.struct_passwd:
    """The Unix user of ``student`` (made when missing), and its home: made, theirs, mode 0700."""
    name = unix_name(student)
    try:
        entry = pwd.getpwnam(name)
    except KeyError:
        for attempt in range(10):  # useradd holds /etc/passwd's lock: two first log-ins at once wait their turn
            run = subprocess.run(["useradd", "--system", "--user-group", "--no-create-home", "--home-dir", str(home),
                                  "--shell", "/usr/sbin/nologin", "--comment", COMMENT, name],
                                 capture_output=True, text=True, timeout=60)
            if run.returncode in (0, 9):  # 9: made meanwhile by another spawn
                break
            time.sleep(0.2 * (attempt + 1))
        else:
            raise RuntimeError(f"useradd {name} failed: {run.stderr.strip()}")
        entry = pwd.getpwnam(name)
    if entry.pw_gecos.split(",")[0] != COMMENT or entry.pw_uid == 0:
        raise RuntimeError(f"the Unix user {name} exists and is not one this hub made: refusing to start as it")
    home.mkdir(parents=True, exist_ok=True)
    os.chown(home, entry.pw_uid, entry.pw_gid)
    os.chmod(home, 0o700)
    return entry


GITCONFIG = "/opt/hma-hub/gitconfig"  # where a server sees the hub's git configuration (GIT_CONFIG_SYSTEM)


def write_gitconfig(path: Path, edition: Path) -> Path:
    """The git configuration the students' git reads as its system's: the edition, a repository they do not
    own, is a safe directory (git refuses another user's repository otherwise; a protected scope, so that
    ``git`` honours it for ``file://`` clones too)."""
    path.write_text(f"[safe]\n\tdirectory = {edition}\n\tdirectory = {edition}/.git\n", encoding="utf-8")
    path.chmod(0o644)
    return path


def sandboxed(command: list[str], entry: pwd.struct_passwd, home: Path, venv: Path, edition: Path | None,
              gitconfig: Path | None = None) -> list:
    """``command`` run by bubblewrap (as root) in the student's view, as ``entry``'s user (see the module
    docstring)."""
    view = sandbox.View()
    view.args += ["--perms", "1777", "--size", str(TMP_SIZE), "--tmpfs", "/tmp"]  # first: a bind may be under /tmp
    view.made.add("/tmp")
    view.system()  # with the base interpreter of the hub's own environment, the students' (the same venv)
    view.bind("/etc")
    view.bind(venv)
    if edition is not None:
        view.bind(edition)
    if gitconfig is not None:
        view.bind(gitconfig, GITCONFIG)
    view.bind(home, writable=True)
    view.devices(SHM_SIZE)
    view.read_only("/dev", "/")
    return (["bwrap", "--unshare-pid", "--unshare-ipc", "--unshare-uts", "--unshare-cgroup-try",
             "--die-with-parent", "--new-session", "--cap-add", "CAP_SETUID", "--cap-add", "CAP_SETGID",
             *view.args, "--chdir", str(home),
             "/usr/bin/setpriv", f"--reuid={entry.pw_uid}", f"--regid={entry.pw_gid}", "--clear-groups",
             "--no-new-privs", "--inh-caps=-all", "--bounding-set=-all", "--"] + command)


class ClassSpawner(LocalProcessSpawner):
    """``LocalProcessSpawner`` with a Unix user per student and a sandbox per server (module docstring)."""

    home_dir_template = Unicode("/srv/hma-hub/home/{username}", config=True,
                                help="The student's home; {username} is their JupyterHub name.")
    venv = Unicode(config=True, help="The students' environment (its jupyterhub-singleuser runs the server).")
    edition = Unicode("", config=True, help="The student edition's git repository, seen read-only by servers.")

    @property
    def home_dir(self) -> Path:
        return Path(self.home_dir_template.format(username=self.user.name))

    def make_preexec_fn(self, name):
        return sandbox.join_fresh_session_keyring  # bwrap runs as root: setpriv drops to the student inside

    def user_env(self, env):
        env["USER"] = env["LOGNAME"] = unix_name(self.user.name)
        env["HOME"] = str(self.home_dir)
        env["SHELL"] = "/bin/bash"
        if self.edition:  # nbgitpuller clones the edition: write_gitconfig
            env["GIT_CONFIG_SYSTEM"] = GITCONFIG
        return env

    async def start(self):
        if os.geteuid() != 0:
            raise RuntimeError("the class hub gives each student a Unix user of their own: run it as root")
        entry = await asyncio.to_thread(ensure_user, self.user.name, self.home_dir)
        if self.port == 0:
            self.port = random_port()
        edition = Path(self.edition) if self.edition else None
        gitconfig = write_gitconfig(self.home_dir.parent.parent / "student-gitconfig", edition) if edition else None
        command = sandboxed([*self.cmd, *self.get_args()], entry, self.home_dir, Path(self.venv), edition, gitconfig)
        self.log.info("Spawning %s as %s", " ".join(shlex.quote(s) for s in command), entry.pw_name)
        self.proc = Popen(command, env=self.get_env(), preexec_fn=self.make_preexec_fn(entry.pw_name),
                          start_new_session=True, cwd="/")
        self.pid = self.proc.pid
        return (self.ip or "127.0.0.1", self.port)
