"""JupyterHub's configuration for a class on this machine (``make hub``, ``tests/test_hub.py``); read by JupyterHub.

Everything that varies comes from ``HMA_HUB_*`` variables set by ``tools/hub.py``:
the folder (``HMA_HUB_ROOT``: database, cookie secret, the students' homes), the
ports, the shared password, the proxy's command and the single-user environment.

- Log-in: one shared password, any name (``SharedPasswordAuthenticator``): fine on
  loopback for a demonstration or a test, never for a class (the README's
  production recipe uses the university's log-in).
- Spawner: ``class_spawner.ClassSpawner`` (beside this file): each student's server
  runs as a Unix user of their own (``hma-hub-<name>``, made on first log-in), in
  their own home ``HMA_HUB_ROOT/home/<name>`` (theirs, mode 0700), inside a
  bubblewrap view holding only the system, the students' environment, the student
  edition's repository and that home: apart by permission and by what each sees
  (not the instructor's workbook, not the hub's files, not another student).
  Log-in names are lower-case letters, digits and ``-`` (``hub.USERNAME_PATTERN``).
- Single-user servers: the environment of ``HMA_HUB_VENV`` (what students run,
  JupyterHub, nbgitpuller; not the workbook: ``import lib`` finds the student's own
  copy), opening JupyterLab.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # class_spawner.py beside this file
from class_spawner import ClassSpawner  # noqa: E402
from hub import USERNAME_PATTERN  # noqa: E402 - tools/hub.py (class_spawner puts tools/ on the path)

c = get_config()  # noqa: F821 - provided by JupyterHub when it loads this file

root = os.environ["HMA_HUB_ROOT"]
venv = os.environ["HMA_HUB_VENV"]

c.JupyterHub.bind_url = f"http://127.0.0.1:{os.environ['HMA_HUB_PORT']}"
c.JupyterHub.hub_bind_url = f"http://127.0.0.1:{os.environ['HMA_HUB_API_PORT']}"
c.ConfigurableHTTPProxy.api_url = f"http://127.0.0.1:{os.environ['HMA_HUB_PROXY_API_PORT']}"
c.ConfigurableHTTPProxy.command = [os.environ["HMA_HUB_PROXY"]]
c.ConfigurableHTTPProxy.pid_file = os.path.join(root, "proxy.pid")
c.JupyterHub.db_url = "sqlite:///" + os.path.join(root, "jupyterhub.sqlite")
c.JupyterHub.cookie_secret_file = os.path.join(root, "jupyterhub_cookie_secret")
c.JupyterHub.cleanup_servers = True  # the students' servers end with the hub
c.JupyterHub.cleanup_proxy = True

c.JupyterHub.authenticator_class = "shared-password"
c.SharedPasswordAuthenticator.user_password = os.environ["HMA_HUB_PASSWORD"]
c.Authenticator.allow_all = True  # any student name with the class password
c.Authenticator.username_pattern = USERNAME_PATTERN

c.JupyterHub.spawner_class = ClassSpawner
c.ClassSpawner.home_dir_template = os.path.join(root, "home", "{username}")
c.ClassSpawner.venv = venv
c.ClassSpawner.edition = os.environ.get("HMA_HUB_EDITION", "")
c.Spawner.cmd = [os.path.join(venv, "bin", "jupyterhub-singleuser")]
c.Spawner.default_url = "/lab"
c.Spawner.http_timeout = 120
c.Spawner.start_timeout = 120
c.Spawner.environment = {"PATH": os.path.join(venv, "bin") + os.pathsep + os.environ.get("PATH", "")}

if os.environ.get("HMA_HUB_SERVICE_TOKEN"):  # bench/bench_hub.py starts students' servers through the REST API
    c.JupyterHub.services = [{"name": "course-bench", "api_token": os.environ["HMA_HUB_SERVICE_TOKEN"]}]
    c.JupyterHub.load_roles = [{"name": "course-bench", "scopes": ["admin:users", "admin:servers"],
                                "services": ["course-bench"]}]
