"""``import lib`` from this folder with nothing installed: it is the workbook's ``lib/``, one folder up.

Jupyter starts a notebook's kernel in the notebook's folder, and Python looks in that
folder first. So a notebook here finds this small file before anything installed, on a
JupyterHub (nbgitpuller), on Binder, in nbconvert or in JupyterLab alike. It loads the
real package, ``../lib`` (the files you edit), under the name ``lib`` and steps aside:
afterwards ``lib`` *is* ``../lib`` (``lib.__file__`` says so) and ``lib.rotations``,
``lib.given``, ... are its files. Nothing else lives here.
"""

import importlib.util
import sys
from pathlib import Path

_REAL = Path(__file__).resolve().parents[2] / "lib"
if not (_REAL / "__init__.py").is_file():
    raise ImportError(f"the workbook's lib/ was expected at {_REAL} (beside this notebooks/ folder) and is not "
                      "there: open the notebook inside the workbook's folder (unzip the whole edition)")
_spec = importlib.util.spec_from_file_location(__name__, _REAL / "__init__.py", submodule_search_locations=[str(_REAL)])
_module = importlib.util.module_from_spec(_spec)
sys.modules[__name__] = _module  # the import system hands back what sys.modules holds once this file has run
_spec.loader.exec_module(_module)
