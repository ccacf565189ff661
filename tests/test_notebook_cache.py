"""make student's notebook runs are read back only when nothing a run reads has changed (tools/notebook_cache.py)."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import notebook_cache  # noqa: E402 - tools/ is not a package


def _edition(tmp_path: Path) -> Path:
    """A small edition: lib/ with one module, data/ with one file, notebooks/ to run in."""
    root = tmp_path / "edition"
    (root / "lib").mkdir(parents=True)
    (root / "lib" / "__init__.py").write_text("")
    (root / "lib" / "answer.py").write_text("VALUE = 41\n")
    (root / "data").mkdir()
    (root / "data" / "trial.txt").write_text("1 2 3\n")
    (root / "notebooks").mkdir()
    return root


def _notebook(source: str = "from lib.answer import VALUE\nprint(VALUE + 1)") -> nbformat.NotebookNode:
    return nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(source)])


def test_the_key_holds_what_a_run_reads_and_not_the_cells_ids(tmp_path):
    root = _edition(tmp_path)
    nb = _notebook()
    first = notebook_cache.key(nb, root / "notebooks", root)
    other_ids = nbformat.from_dict(nb)
    other_ids.cells[0].id = "another-id"
    assert notebook_cache.key(other_ids, root / "notebooks", root) == first
    assert notebook_cache.key(_notebook("print(1)"), root / "notebooks", root) != first
    (root / "lib" / "answer.py").write_text("VALUE = 42\n")
    second = notebook_cache.key(nb, root / "notebooks", root)
    (root / "data" / "trial.txt").write_text("1 2 4\n")
    third = notebook_cache.key(nb, root / "notebooks", root)
    assert len({first, second, third}) == 3
    moved = tmp_path / "moved"
    shutil.copytree(root, moved)  # the same contents elsewhere: the same key
    assert notebook_cache.key(nb, moved / "notebooks", moved) == third


def test_a_run_is_read_back_a_broken_entry_run_again_and_off_is_off(tmp_path, monkeypatch, runs_notebooks):
    root = _edition(tmp_path)
    monkeypatch.setenv("HMA_NOTEBOOK_CACHE", str(tmp_path / "cache"))
    ran, reused = notebook_cache.run(_notebook(), root / "notebooks", root)
    assert not reused and ran.cells[0].outputs[0]["text"] == "42\n"
    again, reused = notebook_cache.run(_notebook(), root / "notebooks", root)
    assert reused and again.cells[0].outputs == ran.cells[0].outputs
    (entry,) = (tmp_path / "cache").iterdir()
    entry.write_text("{not a notebook")
    ran, reused = notebook_cache.run(_notebook(), root / "notebooks", root)
    assert not reused and ran.cells[0].outputs[0]["text"] == "42\n"
    assert nbformat.reads(entry.read_text(), as_version=4).cells[0].outputs == ran.cells[0].outputs  # written anew
    (root / "lib" / "answer.py").write_text("VALUE = 1\n")
    ran, reused = notebook_cache.run(_notebook(), root / "notebooks", root)
    assert not reused and ran.cells[0].outputs[0]["text"] == "2\n"
    monkeypatch.setenv("HMA_NOTEBOOK_CACHE", "off")
    shutil.rmtree(tmp_path / "cache")
    ran, reused = notebook_cache.run(_notebook(), root / "notebooks", root)
    assert not reused and not (tmp_path / "cache").exists()


def test_a_graded_run_is_kept_under_every_byte_it_reads_and_only_when_it_ended_by_itself(tmp_path, monkeypatch):
    monkeypatch.setenv("HMA_NOTEBOOK_CACHE", str(tmp_path / "cache"))
    root = _edition(tmp_path)
    notebook = root / "notebooks" / "01.ipynb"
    nbformat.write(_notebook(), notebook)
    reads = {"lib": root / "lib", "data": root / "data"}
    key = notebook_cache.graded_keys(notebook_cache.graded_inputs(reads, "sandboxed"), [notebook], 180)[0]
    assert notebook_cache.graded(key) is None
    ran = _notebook()
    ran.cells[0].outputs = [nbformat.v4.new_output("stream", text="42\n")]
    notebook_cache.keep_graded(key, ran, {"ran": True, "errors": [], "timed_out": False})
    nb, status = notebook_cache.graded(key)
    assert nb.cells[0].outputs[0]["text"] == "42\n" and status == {"ran": True, "errors": [], "timed_out": False}
    others = []
    (root / "lib" / "answer.py").write_text("VALUE = 1\n")  # another student's file
    others.append(notebook_cache.graded_keys(notebook_cache.graded_inputs(reads, "sandboxed"), [notebook], 180)[0])
    nbformat.write(_notebook("print(0)"), notebook)  # another notebook
    others.append(notebook_cache.graded_keys(notebook_cache.graded_inputs(reads, "sandboxed"), [notebook], 180)[0])
    others.append(notebook_cache.graded_keys(notebook_cache.graded_inputs(reads, "sandboxed"), [notebook], 90)[0])  # limit
    others.append(notebook_cache.graded_keys(notebook_cache.graded_inputs(reads, "unsandboxed"), [notebook], 90)[0])
    more = {**reads, "course.toml": root / "data" / "trial.txt"}  # one more file read
    others.append(notebook_cache.graded_keys(notebook_cache.graded_inputs(more, "unsandboxed"), [notebook], 90)[0])
    first = root / "notebooks" / "00.ipynb"  # a notebook run before it in the same kernel
    nbformat.write(_notebook("x = 1"), first)
    others += notebook_cache.graded_keys(notebook_cache.graded_inputs(more, "unsandboxed"), [first, notebook], 90)
    assert len({key, *others}) == 8 and all(notebook_cache.graded(k) is None for k in others)
    for status in ({"ran": False, "errors": [], "timed_out": True},
                   {"ran": False, "errors": [], "timed_out": False, "failure": "the sandbox ended"}):
        notebook_cache.keep_graded(others[0], ran, status)  # a limit reached, a sandbox failed: run again
        assert notebook_cache.graded(others[0]) is None
    (tmp_path / "cache" / "graded" / f"{key}.json").write_text("{broken")
    assert notebook_cache.graded(key) is None
