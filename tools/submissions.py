"""What a student hands in, read safely: a ``make submit`` zip, an unpacked folder, or one ``.py``.

:func:`open_submission` copies what the grader needs into a fresh temporary
folder and nothing else: ``lib/rotations.py``, ``lib/segments.py``,
``notebooks/*.ipynb``, ``manifest.json`` (the layout of :mod:`lib.given.submission`),
or the one ``.py`` file.  A zip is refused -- with a message naming the file and
the entry (control characters escaped) and why -- when it is not a zip, holds an
absolute path, a ``..`` component, a backslash, a control character, the same
name twice (after normalising ``./`` and ``//``) or a symbolic link, has more
than :data:`MAX_ENTRIES` entries, or would unpack to more than :data:`MAX_BYTES`
(counted while reading, not taken from the headers, so a zip bomb stops at the
limit).  A submission that is, or whose folder holds on the layout's paths, a
symbolic link, a FIFO, a device or a socket is refused the same way (``lstat``,
``O_NOFOLLOW``: nothing is followed); a ``manifest.json`` that is not the JSON
object ``make submit`` writes is refused (:func:`read_manifest`).  Nothing is ever written outside the temporary folder.  A submission's
name is always its file's (:func:`name_of`), never what its manifest says.

:func:`rotation_imports` finds the rotation libraries a submission's code imports
(:data:`ROTATION_LIBRARIES`): the homework is to write these functions, so the
grader flags such a submission without changing its score.
"""

from __future__ import annotations

import ast
import json
import os
import re
import shutil
import stat
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath

from lib.given.submission import FILES, MANIFEST
from untrusted import clean

MAX_ENTRIES = 200
MAX_BYTES = 64 * 1024 * 1024  # everything unpacked
MAX_FILE_BYTES = 32 * 1024 * 1024  # one file unpacked
MAX_SCANNED = 1024 * 1024  # bytes of one source file the grader itself parses (imports, similarity)
MAX_MANIFEST = 256 * 1024  # bytes of manifest.json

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


def special(path: Path) -> str | None:
    """What a path is when it is not a plain file or folder (``lstat``: a link is never followed), else None."""
    try:
        mode = os.lstat(path).st_mode
    except OSError as exc:
        return f"unreadable ({exc.strerror})"
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    if stat.S_ISREG(mode) or stat.S_ISDIR(mode):
        return None
    return {stat.S_IFIFO: "a FIFO", stat.S_IFCHR: "a device", stat.S_IFBLK: "a device",
            stat.S_IFSOCK: "a socket"}.get(stat.S_IFMT(mode), "a special file")


def copy_regular(src: Path, dest: Path, limit: int = MAX_FILE_BYTES) -> None:
    """Copy a plain file, opened without following a link and without blocking on a FIFO; raises OSError
    (``ELOOP``, or ``EINVAL`` for anything that is not a regular file) or SubmissionError when too large."""
    fd = os.open(src, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
    with os.fdopen(fd, "rb") as fh:
        info = os.fstat(fh.fileno())
        if not stat.S_ISREG(info.st_mode):
            raise OSError(22, "not a regular file")
        if info.st_size > limit:
            raise SubmissionError(f"{src.name}: refused: larger than {limit // 2**20} MiB")
        with open(dest, "wb") as out:
            shutil.copyfileobj(fh, out)


def _copy_folder(path: Path, dest: Path, sub: Submission) -> None:
    """Copy the layout's files of an unpacked folder; a symbolic link or a special file anywhere on the
    layout's paths is refused (never followed), one elsewhere is listed as not graded."""
    for dirpath, dirs, files in os.walk(path, followlinks=False):
        for entry in sorted(dirs + files):
            item = Path(dirpath) / entry
            rel = item.relative_to(path).as_posix()
            kind = special(item)
            on_layout = _wanted(rel) or any(f.startswith(rel + "/") for f in (*FILES, "notebooks/"))
            if kind is not None:
                if on_layout:
                    raise SubmissionError(f"{clean(path.name, 120)}: refused: {clean(rel, 120)} is {kind}")
                sub.ignored.append(f"{rel} ({kind}, not followed)")
                if entry in dirs:
                    dirs.remove(entry)
                continue
            if entry in dirs:
                continue
            if _wanted(rel):
                (dest / rel).parent.mkdir(parents=True, exist_ok=True)
                try:
                    copy_regular(item, dest / rel)
                except OSError as exc:
                    raise SubmissionError(f"{clean(path.name, 120)}: refused: {clean(rel, 120)} cannot be read "
                                          f"({exc.strerror or exc})") from None
            elif not any(part.startswith(".") or part in ("__pycache__", "build") for part in Path(rel).parts):
                sub.ignored.append(rel)


def open_submission(path: Path) -> Submission:
    """Copy the submission at ``path`` into a fresh temporary folder (see the module docstring)."""
    path = Path(path)
    if not os.path.lexists(path):
        raise SubmissionError(f"{clean(str(path), 200)}: no such file or folder")
    kind = special(path)
    if kind is not None:
        raise SubmissionError(f"{clean(path.name, 120)}: refused: it is {kind} (never followed: hand in the file "
                              "itself)")
    folder = Path(tempfile.mkdtemp(prefix="submission-"))
    kind = "folder" if path.is_dir() else "zip" if path.suffix.lower() == ".zip" else "file"
    sub = Submission(path, kind, folder)
    try:
        if kind == "file":
            if path.suffix != ".py":
                raise SubmissionError(f"{path.name}: refused: expected a .zip from make submit, a folder, or a .py file")
            try:
                copy_regular(path, folder / "submission.py")
            except OSError as exc:
                raise SubmissionError(f"{clean(path.name, 120)}: refused: cannot be read ({exc.strerror or exc})") \
                    from None
            sub.modules["file"] = folder / "submission.py"
            return sub
        (_unzip if kind == "zip" else _copy_folder)(path, folder, sub)
        sub.modules = {name: folder / name for name in FILES if (folder / name).is_file()}
        sub.notebooks = {p.stem: p for p in sorted((folder / "notebooks").glob("*.ipynb"))}
        if (folder / MANIFEST).is_file():
            sub.manifest = read_manifest(folder / MANIFEST, path.name)
        if not sub.modules:
            raise SubmissionError(f"{path.name}: refused: it holds neither {' nor '.join(FILES)}")
        return sub
    except BaseException:
        sub.close()
        raise


#: manifest key -> the JSON types it may have (written by lib.given.submission.pack)
MANIFEST_KEYS = {"student_id": (str,), "created": (str,), "public_checks": (dict, type(None)),
                 "notebooks": (dict,), "files": (dict,), "untouched": (dict, list)}


def read_manifest(path: Path, shown: str) -> dict:
    """``manifest.json`` as a dict of the expected shape, or a SubmissionError naming it and saying what is wrong."""
    where = f"{clean(shown, 120)}: refused: {MANIFEST}"
    if path.stat().st_size > MAX_MANIFEST:
        raise SubmissionError(f"{where} is larger than {MAX_MANIFEST // 1024} KiB (make submit writes about 1 KiB)")
    try:
        text = path.read_text(encoding="utf-8")
        if max((len(m) for m in re.findall(r"[\[{]+", text)), default=0) > 20:
            raise RecursionError
        data = json.loads(text)
    except RecursionError:
        raise SubmissionError(f"{where} is nested too deeply to be the manifest make submit writes") from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise SubmissionError(f"{where} is not valid JSON ({clean(str(exc), 120)})") from None
    if not isinstance(data, dict):
        raise SubmissionError(f"{where} should be a JSON object (as make submit writes it), got a "
                              f"{type(data).__name__}")
    for key, kinds in MANIFEST_KEYS.items():
        if key in data and not isinstance(data[key], kinds):
            raise SubmissionError(f"{where}: {key!r} should be {' or '.join(k.__name__ for k in kinds)}, got "
                                  f"{type(data[key]).__name__}")
    files = data.get("files", {})
    if not all(isinstance(k, str) and isinstance(v, str) for k, v in files.items()):
        raise SubmissionError(f"{where}: 'files' should map file names to SHA-256 digests (text)")
    return data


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
        elif isinstance(node, ast.Attribute):  # scipy.spatial.transform.Rotation after `import scipy`
            chain, part = [node.attr], node.value
            while isinstance(part, ast.Attribute):
                chain.append(part.attr)
                part = part.value
            if isinstance(part, ast.Name):
                found.add(".".join([part.id, *reversed(chain)]))
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and len(node.value) <= 200:
            found.add(node.value.strip())  # __import__("..."), importlib.import_module("...")
    return found


def notebook_code(path: Path) -> str:
    """The code cells of a notebook, IPython magics and shell lines removed."""
    try:
        cells = json.loads(path.read_text(encoding="utf-8")).get("cells", [])
    except (ValueError, UnicodeDecodeError, RecursionError, AttributeError):
        return ""
    if not isinstance(cells, list):
        return ""
    lines = []
    for cell in cells:
        if isinstance(cell, dict) and cell.get("cell_type") == "code":
            source = cell.get("source", "")
            source = "".join(source) if isinstance(source, list) else source
            lines += [ln for ln in source.splitlines() if not ln.lstrip().startswith(("%", "!"))]
    return "\n".join(lines)


def source_text(path: Path, limit: int = MAX_SCANNED) -> tuple[str, bool]:
    """The first ``limit`` bytes of a file as text, and whether the file is longer (the grader's own scans
    never parse more than that)."""
    with open(path, "rb") as fh:
        data = fh.read(limit + 1)
    return data[:limit].decode("utf-8", errors="replace"), len(data) > limit


def uses_library(module: str, library: str) -> bool:
    """Whether an imported or named ``module`` is ``library``, inside it, or a package on its way
    (``scipy.spatial`` for ``scipy.spatial.transform``; a top-level name like ``scipy`` alone is not)."""
    return module == library or module.startswith(library + ".") or (
        "." in module and library.startswith(module + "."))


def rotation_imports(sub: Submission) -> tuple[list, list]:
    """The rotation libraries the submission's code imports or names, as ``(file, library)`` pairs; and notes
    for sources longer than :data:`MAX_SCANNED`, scanned in their first part only."""
    found, notes = [], []
    sources = {}
    for key, p in sub.modules.items():
        text, cut = source_text(p)
        name = sub.source.name if key == "file" else key
        sources[name] = text
        if cut:
            notes.append(f"{name}: larger than {MAX_SCANNED // 2**20} MiB, only its first MiB was scanned")
    sources |= {f"notebooks/{stem}.ipynb": notebook_code(p)[:MAX_SCANNED] for stem, p in sub.notebooks.items()}
    for name, source in sources.items():
        imported = imported_modules(source)
        found += [(name, lib) for lib in ROTATION_LIBRARIES if any(uses_library(m, lib) for m in imported)]
    return found, notes
