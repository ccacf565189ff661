"""What a student hands in, read safely: a ``make submit`` zip, an unpacked folder, or one ``.py``.

:func:`open_submission` copies what the grader needs into a fresh temporary
folder and nothing else: ``lib/rotations.py``, ``lib/segments.py``,
``notebooks/*.ipynb``, ``manifest.json`` (the layout of :mod:`lib.submission`),
or the one ``.py`` file.  A zip is refused -- with a message naming the file and
the entry (control characters escaped) and why -- when it is not a zip, holds an
absolute path, a ``..`` component, a backslash, a control character, the same
name twice (after normalising ``./`` and ``//``) or a symbolic link, has more
than :data:`MAX_ENTRIES` entries, or would unpack to more than :data:`MAX_BYTES`
(counted while reading, not taken from the headers, so a zip bomb stops at the
limit).  Nothing is ever written outside the temporary folder.  A submission's
name is always its file's (:func:`name_of`), never what its manifest says.

:func:`rotation_imports` finds the rotation libraries a submission's code imports
(:data:`ROTATION_LIBRARIES`): the homework is to write these functions, so the
grader flags such a submission without changing its score.
"""

from __future__ import annotations

import ast
import json
import re
import shutil
import stat
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath

from lib.submission import FILES, MANIFEST
from untrusted import clean

MAX_ENTRIES = 200
MAX_BYTES = 64 * 1024 * 1024  # everything unpacked
MAX_FILE_BYTES = 32 * 1024 * 1024  # one file unpacked

#: Packages that do the homework's work: a submission importing one is flagged (its score is unchanged).
ROTATION_LIBRARIES = ("scipy.spatial.transform", "transforms3d", "pytransform3d", "kineticstoolkit",
                      "quaternion", "pyquaternion", "quaternionic", "numpy_quaternion", "spatialmath", "roma")


def name_of(path: Path) -> str:
    """A submission's name from its path: ``hw2-<id>.zip`` gives ``<id>``, a folder its name, a file its stem."""
    stem = path.name if path.is_dir() else path.stem
    # a file name is the student's too: only letters, digits, '.', '_', '-' reach a report's path or a terminal
    safe = re.sub(r"[^A-Za-z0-9._-]", "_", stem.removeprefix("hw2-"))[:64].lstrip(".")
    return safe or "unnamed"


class SubmissionError(ValueError):
    """A submission refused, with the file's name and the reason."""


@dataclass
class Submission:
    """A submission copied into ``folder`` (a fresh temporary folder, removed by :meth:`close`)."""

    source: Path
    kind: str  # 'zip', 'folder' or 'file'
    folder: Path
    modules: dict = field(default_factory=dict)  # 'lib/rotations.py' -> path in folder; 'file' -> the one .py
    notebooks: dict = field(default_factory=dict)  # notebook stem -> path in folder
    manifest: dict | None = None
    ignored: list = field(default_factory=list)  # entries of the zip or folder the grader does not read
    sandboxed: bool = True  # the grader ran its code in a sandbox

    @property
    def name(self) -> str:
        """:func:`name_of` the file or folder (the manifest's id only raises a flag when it differs)."""
        return name_of(self.source)

    @property
    def packed(self) -> dict:
        """Relative path -> copy, of every file of the layout the grader took from the submission."""
        found = {rel: p for rel, p in self.modules.items() if rel != "file"}
        return found | {f"notebooks/{p.name}": p for p in self.notebooks.values()}

    def close(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)


def _wanted(name: str) -> bool:
    """Whether a relative posix path is part of the submission's layout."""
    return name in FILES or name == MANIFEST or (
        name.startswith("notebooks/") and name.endswith(".ipynb") and name.count("/") == 1)


def _check_entry(zip_name: str, info: zipfile.ZipInfo) -> str:
    """The entry's safe relative path, or a SubmissionError saying why it is refused."""
    name = info.filename
    shown = clean(repr(name), 120)
    if any(ord(ch) < 32 or 127 <= ord(ch) < 160 for ch in name):
        raise SubmissionError(f"{zip_name}: refused: entry {shown} has a control character in its name")
    if "\\" in name:
        raise SubmissionError(f"{zip_name}: refused: entry {shown} has a backslash in its name "
                              "(pack it with make submit)")
    path = PurePosixPath(name)
    if name.startswith("/") or re.match(r"^[A-Za-z]:", name) or path.is_absolute():
        raise SubmissionError(f"{zip_name}: refused: entry {shown} is an absolute path")
    if ".." in path.parts:
        raise SubmissionError(f"{zip_name}: refused: entry {shown} leaves the submission's folder ('..')")
    mode = info.external_attr >> 16
    if stat.S_ISLNK(mode):
        raise SubmissionError(f"{zip_name}: refused: entry {shown} is a symbolic link")
    return str(path)


def _unzip(path: Path, dest: Path, sub: Submission) -> None:
    shown = clean(path.name, 120)
    try:
        zf = zipfile.ZipFile(path)
    except (zipfile.BadZipFile, OSError) as exc:
        raise SubmissionError(f"{shown}: refused: not a zip file ({clean(str(exc))})") from None
    with zf:
        infos = zf.infolist()
        if len(infos) > MAX_ENTRIES:
            raise SubmissionError(f"{shown}: refused: {len(infos)} entries, more than the limit of {MAX_ENTRIES}")
        names = [_check_entry(shown, info) for info in infos]  # every entry, before anything is written
        seen = set()
        for info, name in zip(infos, names):
            if name in seen:
                raise SubmissionError(f"{shown}: refused: entry {clean(repr(name), 120)} is in the zip twice "
                                      "(which copy is the work?)")
            seen.add(name)
        total = 0
        for info, name in zip(infos, names):
            if info.is_dir():
                continue
            if not _wanted(name):
                sub.ignored.append(name)
                continue
            target = dest / name
            target.parent.mkdir(parents=True, exist_ok=True)
            written = 0
            try:
                with zf.open(info) as src, open(target, "wb") as out:
                    while chunk := src.read(1 << 16):
                        written += len(chunk)
                        total += len(chunk)
                        if written > MAX_FILE_BYTES or total > MAX_BYTES:
                            raise SubmissionError(f"{shown}: refused: {clean(repr(name), 120)} unpacks to more than "
                                                  f"{min(MAX_FILE_BYTES, MAX_BYTES) // 2**20} MiB (a zip bomb?)")
                        out.write(chunk)
            except (zipfile.BadZipFile, RuntimeError, EOFError, OSError) as exc:  # corrupt or encrypted entries
                raise SubmissionError(f"{shown}: refused: entry {clean(repr(name), 120)} cannot be read "
                                      f"({clean(str(exc))})") from None


def _copy_folder(path: Path, dest: Path, sub: Submission) -> None:
    for item in sorted(path.rglob("*")):
        rel = item.relative_to(path).as_posix()
        if item.is_symlink():
            if _wanted(rel):
                raise SubmissionError(f"{path.name}: refused: {rel} is a symbolic link")
            continue
        if item.is_file():
            if _wanted(rel):
                if item.stat().st_size > MAX_FILE_BYTES:
                    raise SubmissionError(f"{path.name}: refused: {rel} is larger than {MAX_FILE_BYTES // 2**20} MiB")
                (dest / rel).parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(item, dest / rel)
            elif not any(part.startswith(".") or part in ("__pycache__", "build") for part in Path(rel).parts):
                sub.ignored.append(rel)


def open_submission(path: Path) -> Submission:
    """Copy the submission at ``path`` into a fresh temporary folder (see the module docstring)."""
    path = Path(path)
    if not path.exists():
        raise SubmissionError(f"{path}: no such file or folder")
    folder = Path(tempfile.mkdtemp(prefix="submission-"))
    kind = "folder" if path.is_dir() else "zip" if path.suffix.lower() == ".zip" else "file"
    sub = Submission(path, kind, folder)
    try:
        if kind == "file":
            if path.suffix != ".py":
                raise SubmissionError(f"{path.name}: refused: expected a .zip from make submit, a folder, or a .py file")
            shutil.copyfile(path, folder / "submission.py")
            sub.modules["file"] = folder / "submission.py"
            return sub
        (_unzip if kind == "zip" else _copy_folder)(path, folder, sub)
        sub.modules = {name: folder / name for name in FILES if (folder / name).is_file()}
        sub.notebooks = {p.stem: p for p in sorted((folder / "notebooks").glob("*.ipynb"))}
        if (folder / MANIFEST).is_file():
            try:
                sub.manifest = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
            except (ValueError, UnicodeDecodeError):
                sub.manifest = None
                sub.ignored.append(f"{MANIFEST} (unreadable)")
        if not sub.modules:
            raise SubmissionError(f"{path.name}: refused: it holds neither {' nor '.join(FILES)}")
        return sub
    except BaseException:
        sub.close()
        raise


def imported_modules(source: str) -> set[str]:
    """Dotted names a piece of Python imports (``from a import b`` gives ``a`` and ``a.b``)."""
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return set()
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            found.add(node.module)
            found |= {f"{node.module}.{alias.name}" for alias in node.names}
    return found


def notebook_code(path: Path) -> str:
    """The code cells of a notebook, IPython magics and shell lines removed."""
    try:
        cells = json.loads(path.read_text(encoding="utf-8")).get("cells", [])
    except (ValueError, UnicodeDecodeError):
        return ""
    lines = []
    for cell in cells:
        if cell.get("cell_type") == "code":
            source = cell.get("source", "")
            source = "".join(source) if isinstance(source, list) else source
            lines += [ln for ln in source.splitlines() if not ln.lstrip().startswith(("%", "!"))]
    return "\n".join(lines)


def rotation_imports(sub: Submission) -> list[str]:
    """The rotation libraries imported by the submission's code: ``'<file>: <module>'`` each."""
    flags = []
    sources = {(sub.source.name if key == "file" else key): p.read_text(encoding="utf-8", errors="replace")
               for key, p in sub.modules.items()}
    sources |= {f"notebooks/{stem}.ipynb": notebook_code(p) for stem, p in sub.notebooks.items()}
    for name, source in sources.items():
        imported = imported_modules(source)
        flags += [f"{name}: {lib}" for lib in ROTATION_LIBRARIES
                  if any(m == lib or m.startswith(lib + ".") for m in imported)]
    return flags
