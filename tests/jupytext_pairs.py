"""Whether JupyterLab opens a paired notebook: jupytext's own contents manager, with the folder's jupytext.toml.

A notebook newer than its ``.py`` (``make notebooks`` and ``make student`` write it last; a clone's times are
arbitrary) opens only when both files hold the same inputs once jupytext's filters are applied; otherwise
JupyterLab shows "File Load Error ... is more recent than ...".
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from pathlib import Path


def load_error(root: Path, notebook: Path) -> str | None:
    """The error JupyterLab would show opening ``notebook`` (under ``root``, which holds jupytext.toml) when the
    ``.ipynb`` is newer than its ``.py``; None when it opens."""
    from jupyter_server.services.contents.largefilemanager import LargeFileManager
    from jupytext.sync_contentsmanager import build_sync_jupytext_contents_manager_class

    rel = notebook.relative_to(root)
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp)
        for path in (root / "jupytext.toml", notebook, notebook.with_suffix(".py")):
            (copy / path.relative_to(root)).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(path, copy / path.relative_to(root))
        now = time.time()
        os.utime(copy / rel.with_suffix(".py"), (now - 60, now - 60))
        os.utime(copy / rel, (now, now))
        manager = build_sync_jupytext_contents_manager_class(LargeFileManager)(root_dir=str(copy))
        try:
            manager.get(rel.as_posix())
        except Exception as exc:  # tornado's HTTPError: the File Load Error's text
            return str(exc)
    return None
