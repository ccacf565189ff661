"""The READMEs' course facts, generated from the spec (``lib/given/course.py``, ``course.toml``).

A README holds generated blocks between ``<!-- course:NAME -->`` and
``<!-- /course:NAME -->``; :func:`render` fills each from the course:

* ``title``: the workbook README's heading, with the course's name, assignment and term (English);
* ``title-zh``: the student README's heading (zh-TW);
* ``points``: a table of the graded functions with their exercise and points,
  the written answers' points, and the totals (English, for the instructor);
* ``points-zh``: the same in one zh-TW paragraph (the student edition's README);
* ``limits-zh``: the notebooks handed in and the time each may take (zh-TW);
* ``graded-zh``: every check the grader runs, by function, with its points (what ``make check`` prints of it);
* ``tags-zh``: every diagnosis tag of the catalogue (:data:`lib.given.catalogue.TAGS`, a function's own sentence
  too) and what it means, and how tags combine (``a+b``, a callee's ``Ang2Rot:radians``, a joint's ``pair:...``).

``make student`` writes the student README filled in, under ``build/`` only.  The
workbook's own ``README.md`` is tracked and no build rewrites it:
``make readme`` (``python tools/course_docs.py --write README.md``) refreshes it after
an edit of ``course.toml``, ``make student`` says when it is due, and
``tests/test_course_docs.py`` fails until it is done.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from lib.given import course as lib_course
from lib.given.course import number

BLOCK = re.compile(r"(<!-- course:(?P<name>[\w-]+) -->\n)(?P<body>.*?)(<!-- /course:(?P=name) -->)", re.S)


def _functions_by_exercise(spec) -> dict:
    out: dict = {}
    for check in spec.checks:
        if spec.points.get(check.function, 0) > 0:
            out.setdefault(check.exercise, [])
            if check.function not in out[check.exercise]:
                out[check.exercise].append(check.function)
    return out


def points_table(spec) -> str:
    rows = ["| exercise | function | points |", "|---|---|---:|"]
    for exercise, functions in _functions_by_exercise(spec).items():
        rows += [f"| {exercise} | `{f}` | {number(spec.points[f])} |" for f in functions]
    rows.append(f"| **checked functions** | | **{number(spec.graded_total)}** |")
    if spec.written:
        rows.append(f"| ✏️ written answers (marked by the TA, `[written]`) | {len(spec.written)} exercises | "
                    f"{number(spec.written_total)} |")
        rows.append(f"| **total** | | **{number(spec.graded_total + spec.written_total)}** |")
    return "\n".join(rows) + "\n"


def points_zh(spec) -> str:
    parts = "、".join(f"{ex} {number(p)} 分" for ex, p in spec.exercise_points().items())
    text = (f"**評分方式**:每個人的函式部分都是 {number(spec.graded_total)} 分——{parts},"
            "由公開檢查與不公開的檢查 (hidden checks) 決定")
    if spec.written:
        text += f";✏️ 的文字與計算由助教閱讀並給分(共 {number(spec.written_total)} 分)"
    return text + "。\n"


def limits_zh(spec) -> str:
    minutes = spec.limits.notebook_seconds / 60
    return (f"繳交的筆記本:{'、'.join(f'`{n}`' for n in lib_course.NOTEBOOKS)}"
            f"(共 {len(lib_course.NOTEBOOKS)} 本,`make submit` 與評分時每本最多 {number(minutes)} 分鐘)。\n")


def _cell(text: str) -> str:
    """``text`` fit for a cell of a Markdown table (a ``|`` of the text, as in ``|after - before|``, escaped)."""
    return text.replace("|", "\\|")


def graded_zh(spec) -> str:
    rows = ["| 函式 | 檢查(`make check` 印出的說明) | 分數 |", "|---|---|---:|"]
    for check in spec.checks:
        points = "0(工作簿的慣例,不計分)" if check.advisory else number(spec.points_of(check.id))
        rows.append(f"| `{check.function}` | {_cell(check.what)} | {points} |")
    return "\n".join(rows) + "\n"


def tags_zh(spec) -> str:
    """Every tag :func:`lib.given.catalogue.sentence` can say, with its sentence: each tag of the catalogue (and
    where a function says it in its own words, that sentence too), then the three ways tags combine."""
    from lib.given.catalogue import JOINT_NAMES, SEGMENT_NAMES, SENTENCES, TAGS

    rows = ["| 標籤 | 意思 |", "|---|---|"]
    for tag, text in TAGS.items():
        rows.append(f"| `[{tag}]` | {_cell(text)} |")
        rows += [f"| `[{tag}]`,在 `{function}` | {_cell(own)} |" for (function, t), own in SENTENCES.items() if t == tag]
    rows.append("| `[甲+乙]`,例如 `[radians+transposed]` | 兩個錯同時發生:兩句依序印出,以「同時,」連接。 |")
    for caller, callees in lib_course.CALLS.items():
        for callee in callees:
            rows.append(f"| `[{callee}:…]`,在 `{caller}`,例如 `[{callee}:transposed]` | "
                        f"`{caller}` 的結果就是 `{callee}` 有冒號後那個錯時的結果(`{caller}` 可能呼叫 `{callee}`)。 |")
    joints = "、".join(f"`{k}` {v}" for k, v in JOINT_NAMES.items())
    segments = "、".join(f"`{k}` {v}" for k, v in SEGMENT_NAMES.items())
    rows.append(f"| `[pair:關節:肢段-肢段]`,例如 `[pair:knee:pelvis-shank]` | 那個關節的矩陣是另外兩個肢段之間的相對旋轉:"
                f"它的近端或遠端肢段不對(關節:{joints};肢段:{segments})。 |")
    return "\n".join(rows) + "\n"



def title(spec) -> str:
    names = " · ".join(p for p in (f"**{spec.name}:{spec.assignment}**", spec.name_en, spec.assignment_en, spec.term)
                       if p and p != "**:**")
    return f"# {spec.name_en or spec.name} {spec.short} — the course workbook\n\n{names}\n"


def title_zh(spec) -> str:
    return f"# {spec.name}:{spec.assignment} — 學生版工作簿\n\n{spec.header()}\n"


RENDERERS = {"title": title, "title-zh": title_zh, "points": points_table, "points-zh": points_zh,
             "limits-zh": limits_zh, "graded-zh": graded_zh, "tags-zh": tags_zh}


def stale(path: Path, spec=None) -> bool:
    """True when ``path``'s generated blocks differ from what the course gives (``make readme`` is due)."""
    text = path.read_text(encoding="utf-8")
    return render(text, spec) != text


def render(text: str, spec=None) -> str:
    """``text`` with every generated block filled from the course (unknown block names are an error)."""
    spec = spec or lib_course.current()

    def fill(match: re.Match) -> str:
        name = match.group("name")
        if name not in RENDERERS:
            raise ValueError(f"unknown generated block course:{name}; known: {', '.join(RENDERERS)}")
        return match.group(1) + RENDERERS[name](spec) + match.group(4)

    return BLOCK.sub(fill, text)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", type=Path, nargs="+", metavar="README", help="refresh these files in place")
    args = parser.parse_args(argv)
    for path in args.write or []:
        text = path.read_text(encoding="utf-8")
        new = render(text)
        if new != text:
            path.write_text(new, encoding="utf-8")
            print(f"{path}: refreshed from course.toml")
    return 0


if __name__ == "__main__":
    sys.exit(main())
