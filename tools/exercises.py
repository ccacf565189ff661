"""The exercise authoring format of the solution notebooks, and the student edition's cells made from it.

The solution notebooks are the only source (on the model of nbgrader and
otter-grader).  In a py:percent notebook, cell tags mark:

``prompt`` + ``ex-<name>``
    A Markdown cell that starts exercise ``<name>`` (``ex-q1a``): what to derive,
    compute or explain, with its sub-questions.  It stays in the student edition.
    The exercise runs to the next prompt or the next heading cell.  With
    ``in-lib`` the answer is a function the student writes in ``lib/``: the
    exercise then needs no answer cell but a ``check("...")`` cell.
``hint``
    A Markdown cell of the exercise: in the student edition it is folded into a
    ``<details>`` block (💡 提示), open on a click.
``solution``
    A Markdown cell: the instructor's answer, replaced by the exercise's answer
    box.  A code cell: replaced whole by a starter cell.
``# BEGIN SOLUTION`` ... ``# END SOLUTION``
    Lines inside any code cell of an exercise: the answer, replaced by a
    placeholder comment (with ``pass`` inside an indented block).  A line
    ``# starter: <code>`` inside the region becomes ``<code>`` in the student
    edition (scaffolding the student completes).
``instructor-only``
    Left out of the student edition (derivations beyond the handout that give an
    exercise away).
``illustration``
    A code cell whose figure or player gives nothing away: the student edition
    keeps its outputs, computed with the reference ``lib``.

Every cell of the student edition made from an answer is tagged ``exercise``,
its exercise's id ``ex-<nb>-<name>`` (``-2``, ``-3`` for further cells of the same
exercise) and ``given-<hash>`` (its text as given, so that an answer left
unchanged is known).  :func:`student_cells` refuses (``ExerciseError``) an
answer outside an exercise, an exercise without an answer, an empty prompt, a
prompt given twice, and an unbalanced region.

Given the course (``course=``, ``make student`` does), every prompt ends with its points and how it is
graded (:func:`points_line`): a written exercise's points and one-line rubric from ``course.toml
[written]`` (an exercise without an entry there is refused), an ``in-lib`` exercise's functions and
their points from ``[points]``.
"""

from __future__ import annotations

import re

import nbformat

from lib.given.submission import EXERCISE_TAG, given_tag

ANSWER_BOX = "**✏️ 你的答案**:(在這裡寫下你的推導、說明與結論,可以用 $\\LaTeX$)"
#: Words of prose that speak of a figure or a player (the student site must show it, or say why it does not)
FIGURE_WORDS = ("下圖", "上圖", "左圖", "右圖", "中圖", "圖中", "這張圖", "用圖看", "圖上", "播放器", "player",
                "紅色", "綠色", "藍色", "紫色", "虛線", "實線", "箭頭")
#: Added to such prose when the edition keeps no output of the cell it speaks of (it shows a homework result)
UNSHOWN = ("*(▶ 學生版沒有預先存好下一格的圖:它畫的是作業要你算出的結果。完成函式後在 JupyterLab 執行它,"
           "就會看到這裡描述的圖。)*")
PLACEHOLDER = "# ✏️ 你的程式"
BEGIN, END, STARTER = "# BEGIN SOLUTION", "# END SOLUTION", "# starter:"


class ExerciseError(ValueError):
    """A notebook whose exercises cannot be turned into a student edition (the message says where and why)."""


def tags(cell) -> list[str]:
    return list(cell.metadata.get("tags", []))


def exercise_name(cell) -> str | None:
    names = [t[3:] for t in tags(cell) if t.startswith("ex-")]
    return names[0] if names else None


def is_heading(cell) -> bool:
    return cell.cell_type == "markdown" and cell.source.lstrip().startswith("#")


def strip_regions(source: str, where: str) -> tuple[str, int]:
    """``source`` with its solution regions replaced (see the module docstring); and how many there were."""
    out, region, count = [], None, 0
    for line in source.splitlines():
        stripped = line.strip()
        if stripped.startswith(BEGIN):
            if region is not None:
                raise ExerciseError(f"{where}: '{BEGIN}' inside another region")
            region = line[:len(line) - len(line.lstrip())]
            starters = []
            count += 1
            continue
        if stripped.startswith(END):
            if region is None:
                raise ExerciseError(f"{where}: '{END}' without '{BEGIN}'")
            out.append(f"{region}{PLACEHOLDER}")
            out += [f"{region}{s}" for s in starters]
            if region and not starters:
                out.append(f"{region}pass")
            region = None
            continue
        if region is not None:
            if stripped.startswith(STARTER):
                starters.append(stripped[len(STARTER):].strip())
            continue
        out.append(line)
    if region is not None:
        raise ExerciseError(f"{where}: '{BEGIN}' without '{END}'")
    return "\n".join(out).rstrip() + "\n", count


def hint_cell(cell) -> nbformat.NotebookNode:
    text = cell.source.strip()
    return nbformat.v4.new_markdown_cell(f"<details>\n<summary>💡 提示(按一下展開)</summary>\n\n{text}\n\n</details>")


def points_line(ident: str, course, functions: list[str] | None = None) -> str:
    """The line that closes the prompt of exercise ``ident`` (``ex-04-q1a``): its points and how it is graded.

    ``functions``: the functions an ``in-lib`` exercise checks (None: a written exercise)."""
    from lib.given.course import number

    if functions is not None:
        parts = "、".join(f"`{f}` {number(course.points.get(f, 0))} 分" for f in functions)
        return (f"**配分**:{parts},由檢查自動評分:`check(...)` 是其中公開的部分,評分時還有不公開的檢查;"
                "每個檢查查什麼、怎麼比較,寫在函式 docstring 的 Graded 一節。")
    if ident not in course.written:
        raise ExerciseError(f"{ident}: a written exercise without points: give it an entry in course.toml [written] "
                            f'({ident} = {{ points = 1, rubric = "..." }})')
    rubric = course.rubric.get(ident)
    return f"**配分**:{number(course.written[ident])} 分(助教批改)" + (f"。**評分重點**:{rubric}" if rubric else "。")


def student_cells(cells: list, stem: str, course=None) -> list:
    """The student edition's cells of a notebook's ``cells`` (see the module docstring); with ``course``
    (:func:`lib.given.course.current`), each prompt ends with its :func:`points_line`."""
    prefix = stem[:2]
    out, current, answers, prompts, in_lib, checked = [], None, {}, {}, set(), {}

    def where(k):
        return f"{stem} cell {k}"

    def close(k):
        if current is not None and not answers.get(current):
            what = "no check(...) cell" if current in in_lib else "no answer (no 'solution' cell or region)"
            raise ExerciseError(f"{where(k)}: exercise ex-{current} has a prompt but {what}")

    def answer(cell, k, source):
        if current is None:
            raise ExerciseError(f"{where(k)}: an answer outside any exercise (no 'prompt' cell before it in "
                                "its section): every exercise needs its own prompt")
        answers[current] = answers.get(current, 0) + 1
        number = answers[current]
        ident = f"ex-{prefix}-{current}" + (f"-{number}" if number > 1 else "")
        new = (nbformat.v4.new_markdown_cell if cell.cell_type == "markdown" else nbformat.v4.new_code_cell)(source)
        new.metadata["tags"] = [EXERCISE_TAG, ident, given_tag(source)]
        return new

    for k, cell in enumerate(cells):
        t = tags(cell)
        if "prompt" in t:
            name = exercise_name(cell)
            if cell.cell_type != "markdown" or not name:
                raise ExerciseError(f"{where(k)}: a prompt is a Markdown cell tagged 'prompt' and 'ex-<name>'")
            text = re.sub(r"[\s*✏️:_#]+", "", cell.source)
            if len(text) < 20:
                raise ExerciseError(f"{where(k)}: the prompt of ex-{name} is empty: say what to do")
            if cell.source.strip() in prompts.values() or name in prompts:
                raise ExerciseError(f"{where(k)}: prompt ex-{name} is given twice (each exercise has its own)")
            close(k)
            prompts[name] = cell.source.strip()
            current = name
            if "in-lib" in t:
                in_lib.add(name)
            kept = nbformat.v4.new_markdown_cell(cell.source)
            kept.metadata["tags"] = ["prompt", f"ex-{prefix}-{name}"] + (["in-lib"] if "in-lib" in t else [])
            out.append(kept)
            continue
        if is_heading(cell) and "solution" not in t and "hint" not in t:
            close(k)
            current = None
        if cell.cell_type == "code" and current in in_lib and re.search(r"\bcheck\(", cell.source):
            answers[current] = answers.get(current, 0) + 1  # a lib exercise is answered in lib, checked here
            checked.setdefault(current, []).extend(re.findall(r"""\bcheck\(\s*["'](\w+)["']""", cell.source))
        if "instructor-only" in t:
            continue
        if "hint" in t:
            if current is None:
                raise ExerciseError(f"{where(k)}: a hint outside any exercise")
            out.append(hint_cell(cell))
            continue
        if cell.cell_type == "markdown":
            if "solution" in t:
                out.append(answer(cell, k, ANSWER_BOX))
            else:
                out.append(nbformat.v4.new_markdown_cell(cell.source, metadata={"tags": t} if t else {}))
            continue
        stripped, regions = strip_regions(cell.source, where(k))
        if "solution" in t:
            starters = [ln.strip()[len(STARTER):].strip() for ln in cell.source.splitlines()
                        if ln.strip().startswith(STARTER)]
            out.append(answer(cell, k, "\n".join([PLACEHOLDER, *starters]) + "\n"))
        elif regions:
            out.append(answer(cell, k, stripped))
        else:
            keep = [x for x in t if x not in ("solution",)]
            out.append(nbformat.v4.new_code_cell(cell.source, metadata={"tags": keep} if keep else {}))
    close(len(cells))
    if course is not None:
        for cell in out:
            if "prompt" in cell.metadata.get("tags", []):
                ident = next(t for t in cell.metadata["tags"] if t.startswith("ex-"))
                name = ident[len(f"ex-{prefix}-"):]
                functions = list(dict.fromkeys(checked.get(name, []))) if name in in_lib else None
                cell.source = cell.source.rstrip() + "\n\n" + points_line(ident, course, functions)
    return out
