"""What the grader writes for people: each student's feedback, the class summary, the answers side by side.

* ``feedback/<name>.md`` (zh-TW, plain text that also renders as Markdown):
  points per exercise, every check with PASS/FAIL and, for a failure, the
  catalogue's diagnosis (sentence and tag; never the expected answer of a hidden
  check), the 0-point convention checks, which notebooks ran, the flags.
* ``summary.csv``: a row per student, a column per check (points earned),
  subtotals per exercise, the total, the notebooks that ran, the flags.
* ``answers.html``: for each ✏️ cell of the notebooks, every student's answer one
  after another (Markdown and math rendered, code and its outputs), with jump
  lists by question and by student; offline (a local MathJax, no network), and
  inert: students' HTML is never rendered (Markdown with raw HTML escaped, images
  from the web left out, code outputs as text and PNG only), math goes through
  MathJax's safe set (:data:`local_mathjax.SAFE_CONFIG_TEXT`: no ``\\href``,
  ``\\style``, ``\\class``, ``\\unicode``), and a Content-Security-Policy
  (:data:`CSP`) lets the page run only its own local scripts and show only
  ``data:`` images; at most 1 MiB of each student's answers is shown.
* ``similar.csv``: pairs of near-identical ``lib/rotations.py`` / ``lib/segments.py``
  across the class (:mod:`similarity`), to look at, not a verdict.
"""

from __future__ import annotations

import html
import json
import re
from pathlib import Path

import local_mathjax
import similarity
from lib.given import course as lib_course
from lib.given.course import FILES
from make_student import ROOT, stub_module, student_notebook
from submissions import name_of, special
from untrusted import SafeWriter

PASS, FAIL = "✅ PASS", "❌ FAIL"


# --------------------------------------------------------------------------- which submissions


def submissions_in(folder: Path) -> dict[str, Path]:
    """name -> path of every submission in ``folder``.

    Each ``*.zip`` (``hw2-<id>.zip`` is named ``<id>``) and ``*.py``; a symbolic link or special file is
    listed too, never followed (grading refuses it, naming it); each subfolder
    that is an unpacked submission (it has ``lib/`` or ``manifest.json``), or that
    holds one zip, or one ``.py`` (else its ``rotations.py`` or ``Function.py``).
    """
    found = {}
    for path in sorted(folder.iterdir()):
        if path.name.startswith("."):
            continue
        if special(path) is not None:  # a link or a FIFO is listed, to be refused with its name: never followed
            found[name_of(path)] = path
            continue
        if path.is_file() and path.suffix.lower() == ".zip":
            found[name_of(path)] = path
        elif path.is_file() and path.suffix == ".py":
            found[path.stem] = path
        elif path.is_dir():
            inside = [p for p in sorted(path.iterdir()) if p.suffix.lower() in (".zip", ".py")]
            odd = [p for p in inside if special(p) is not None]
            if odd:
                found[name_of(path)] = odd[0]
                continue
            zips = [p for p in inside if p.suffix.lower() == ".zip"]
            files = [p for p in inside if p.suffix == ".py"]
            if (path / "lib").is_dir() or (path / "manifest.json").is_file():
                found[name_of(path)] = path
            elif len(zips) == 1:
                found[name_of(path)] = zips[0]
            elif len(files) == 1:
                found[name_of(path)] = files[0]
            elif files:
                preferred = [f for f in files if f.name in ("rotations.py", "Function.py")]
                if preferred:
                    found[name_of(path)] = preferred[0]
    return found


def unique_names(pairs) -> dict:
    """``(name, report)`` pairs as a dict, a repeated name made unique with ``-2``, ``-3``, ..."""
    named = {}
    for name, report in pairs:
        key, k = name, 2
        while key in named:
            key, k = f"{name}-{k}", k + 1
        named[key] = report
    return named


# --------------------------------------------------------------------------- feedback


def feedback(report, name: str) -> str:
    """The student's feedback (zh-TW Markdown)."""
    lines = [f"# 作業二評分回饋:{name}", ""]
    if report.error:
        lines += [f"**這份繳交無法評分:** {report.error}", "",
                  "請用學生版的 `make submit` 重新打包(它會寫出 `build/hw2-<學號>.zip`),再上傳那個 zip。", ""]
    lines += [f"**總分:{report.score}/{report.total}**", "", "| 部分 | 得分 |", "|---|---:|"]
    lines += [f"| {ex} | {earned}/{total} |" for ex, (earned, total) in report.exercises.items()]
    lines += ["", "## 檢查", "",
              "每一項列出檢查的內容與結果;沒通過的項目附上最可能的錯誤(一句說明與標籤,和 `check(...)` 的說法相同)。"
              "標示「hidden」的是不公開的檢查:只說明哪裡不對,不列出正確答案。", ""]
    lines += _check_lines(report.checks)
    if report.notes:
        lines += ["", "## 工作簿慣例的檢查(0 分,不計分)", ""] + _check_lines(report.notes)
    if report.notebooks:
        lines += ["", "## 筆記本(評分時以全新的 kernel 由上到下執行)", ""]
        for stem, status in report.notebooks.items():
            if status.get("ran"):
                lines.append(f"- {stem}:✅ 由上到下執行完畢")
            elif status.get("timed_out"):
                lines.append(f"- {stem}:❌ 超過時間限制,被中止")
            else:
                cells = ", ".join(map(str, status.get("errors", [])))
                lines.append(f"- {stem}:❌ " + (f"第 {cells} 格出錯" if cells else status.get("failure", "無法執行")))
        blank = [a for a in report.answers if a.get("blank")]
        written = len(report.answers) - len(blank)
        lines.append(f"- ✏️ 作答格:{written}/{len(report.answers)} 格已作答" if report.answers else "- ✏️ 作答格:沒有找到")
    if report.flags:
        lines += ["", "## 注意事項(不影響分數,助教會看一下)", ""] + [f"- {f}" for f in report.flags]
    return "\n".join(lines) + "\n"


def _check_lines(results) -> list[str]:
    lines = []
    for r in results:
        points = f"{r.earned}/{r.points}" if r.points else "0 分"
        lines.append(f"- {PASS if r.passed else FAIL} · {r.function} · {r.case}({points})")
        if not r.passed:
            lines.append(f"  - 結果:{r.why}")
            if r.hint:
                lines.append(f"  - 可能的錯誤:{r.hint}")
    return lines


def write_feedback(report, name: str, out: Path) -> Path:
    path = out / "feedback" / f"{name}.md"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(feedback(report, name), encoding="utf-8")
    return path


# --------------------------------------------------------------------------- the class


def write_summary(named: dict, out: Path) -> Path:
    """``summary.csv``: a row per student (see the module docstring)."""
    spec = lib_course.current()
    check_ids = [c.id for c in spec.checks if spec.points_of(c.id) > 0]
    exercises = list(lib_course.EXERCISES)
    path = out / "summary.csv"
    out.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = SafeWriter(fh)
        writer.writerow(["submission", "file", "score", "total", *exercises, *check_ids, "notebooks ran", "flags",
                         "failed checks"])
        for name, report in named.items():
            earned = {r.id: r.earned for r in report.checks}
            ran = sum(bool(s.get("ran")) for s in report.notebooks.values())
            writer.writerow([name, report.submission, report.score, report.total,
                             *(f"{report.exercises[e][0]}/{report.exercises[e][1]}" if e in report.exercises else ""
                               for e in exercises),
                             *(earned.get(c, "") for c in check_ids),
                             f"{ran}/{len(report.notebooks)}" if report.notebooks else "",
                             "; ".join(report.flags),
                             "; ".join(f"{r.function}: {r.case}" for r in report.checks if not r.passed)])
    return path


def write_similar(named: dict, out: Path) -> Path:
    """``similar.csv``: near-identical submitted modules across the class, most alike first."""
    path = out / "similar.csv"
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = SafeWriter(fh)
        writer.writerow(["file", "similarity", "student a", "student b", "note"])
        for module in FILES:
            files = {name: r.sources[module] for name, r in named.items() if module in r.sources}
            template = stub_module((ROOT / module).read_text(encoding="utf-8"))
            for score, a, b in similarity.similar_pairs(files, template):
                writer.writerow([module, f"{score:.2f}", a, b, "to look at, not a verdict"])
    return path


# --------------------------------------------------------------------------- the answers, side by side


def questions() -> list[dict]:
    """The ✏️ cells of the student edition, in order: id, notebook, title (the heading above), the prompt."""
    found = []
    for source in sorted((ROOT / "notebooks").glob("*.py")):
        nb = student_notebook(source)
        title, prompt = "", ""
        for cell in nb.cells:
            tags = cell.metadata.get("tags", [])
            if "exercise" in tags:
                ident = next(t for t in tags if t.startswith("ex-"))
                found.append({"id": ident, "notebook": source.stem, "title": title, "prompt": prompt,
                              "cell_type": cell.cell_type})
            elif cell.cell_type == "markdown":
                if "prompt" in tags:  # the exercise's own prompt (tools/exercises.py)
                    prompt = cell.source
                headings = [ln.lstrip("#").strip() for ln in cell.source.splitlines() if ln.startswith("#")]
                title = headings[-1] if headings else title
    return found


def _markdown():
    from markdown_it import MarkdownIt
    from mdit_py_plugins.dollarmath import dollarmath_plugin

    def math(content, options):
        left, right = ("\\[", "\\]") if options["display_mode"] else ("\\(", "\\)")
        return left + html.escape(content) + right

    # raw HTML is escaped, images are not loaded (a student's answer never fetches anything)
    return MarkdownIt("commonmark", {"html": False}).use(dollarmath_plugin, renderer=math).disable("image")


ANSI = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")


def _answer_html(answer: dict, md) -> str:
    if answer["cell_type"] == "markdown":
        return f'<div class="md">{md.render(answer["source"])}</div>'
    parts = [f'<pre class="code">{html.escape(answer["source"])}</pre>']
    for out in answer["outputs"]:
        if out["type"] == "image":
            parts.append(f'<img alt="output" src="data:image/png;base64,{re.sub(r"[^A-Za-z0-9+/=]", "", out["png"])}">')
        else:
            kind = "err" if out["type"] == "error" else "out"
            parts.append(f'<pre class="{kind}">{html.escape(ANSI.sub("", out["text"]))}</pre>')
    return "\n".join(parts)


STYLE = """body{font-family:sans-serif;max-width:60em;margin:1em auto;padding:0 1em;line-height:1.5}
nav{background:#f6f6f6;padding:.5em 1em;margin:1em 0}nav a{margin-right:.8em;white-space:nowrap}
section.q{border-top:3px solid #444;margin-top:2em}article{border-left:4px solid #bbb;padding:0 1em;margin:1em 0}
article.blank{border-color:#e0a0a0;color:#777}h3{margin-bottom:.2em}.prompt{background:#f0f4ff;padding:.2em 1em}
pre{background:#f5f5f5;padding:.5em;overflow-x:auto;white-space:pre-wrap}pre.err{background:#fdecec}
img{max-width:100%}.md{overflow-x:auto}"""


#: What the answers page may load: its own scripts (MathJax and its config, beside it), inline styles (MathJax
#: writes some) and data: images (the students' figures); no request leaves the page, no inline script runs.
CSP = ("default-src 'none'; script-src 'self'; style-src 'self' 'unsafe-inline'; img-src data:; font-src data:; "
       "connect-src 'none'; frame-src 'none'; object-src 'none'; base-uri 'none'; form-action 'none'")
ANSWERS_PER_STUDENT = 2**20  # bytes of one student's answers in answers.html; the rest is cut, saying so


def write_answers(named: dict, out: Path) -> Path:
    """``answers.html``: every student's answer to each ✏️ cell (see the module docstring)."""
    md = _markdown()
    budget = {name: ANSWERS_PER_STUDENT for name in named}
    by_id = {name: {a["id"]: a for a in r.answers} for name, r in named.items()}
    qs = questions()
    known = {q["id"] for q in qs}
    extra = sorted({a for answers in by_id.values() for a in answers} - known)  # cells a student added a tag to
    qs += [{"id": i, "notebook": "", "title": i, "prompt": "", "cell_type": ""} for i in extra]
    students = list(named)
    body = ['<h1>作業二:每一題的所有作答</h1>',
            f"<p>{len(students)} submissions, {len(qs)} ✏️ cells. Answers as each student's notebook computed "
            "them when the grader ran it.</p>",
            '<nav id="by-question"><b>By question:</b> ' + " · ".join(
                f"{html.escape(nb or 'other')}: " + " ".join(
                    f'<a href="#{q["id"]}" title="{html.escape(q["title"])}">{html.escape(q["id"])}</a>'
                    for q in qs if q["notebook"] == nb)
                for nb in dict.fromkeys(q["notebook"] for q in qs)) + "</nav>",
            '<nav id="by-student"><b>By student:</b> ' + " ".join(
                f'<a href="#student-{html.escape(s)}">{html.escape(s)}</a>' for s in students) + "</nav>"]
    for q in qs:
        body.append(f'<section class="q" id="{q["id"]}"><h2>{html.escape(q["id"])} · {html.escape(q["notebook"])} · '
                    f'{md.renderInline(q["title"])}</h2>')
        if q["prompt"]:
            body.append(f'<div class="prompt">{md.render(q["prompt"])}</div>')
        for s in students:
            answer = by_id[s].get(q["id"])
            anchor = f'{q["id"]}--{html.escape(s)}'
            if answer is None:
                body.append(f'<article class="blank" id="{anchor}"><h3>{html.escape(s)}</h3><p>(no such cell)</p></article>')
                continue
            blank = " blank" if answer.get("blank") else ""
            note = " (left as given)" if blank else ""
            shown = _answer_html(answer, md) if budget[s] > 0 else ""
            budget[s] -= len(shown)
            if budget[s] < 0:
                shown = (f'<p class="cut">(cut: this student\'s answers passed {ANSWERS_PER_STUDENT // 2**20} MiB '
                         'on this page; the notebook in the submission holds them all)</p>')
            body.append(f'<article class="answer{blank}" id="{anchor}"><h3>{html.escape(s)}{note}</h3>'
                        f'{shown}</article>')
        body.append("</section>")
    body.append('<section class="q"><h2>By student</h2>')
    for s in students:
        links = " ".join(f'<a href="#{q["id"]}--{html.escape(s)}">{html.escape(q["id"])}</a>' for q in qs
                         if q["id"] in by_id[s])
        body.append(f'<p id="student-{html.escape(s)}"><b>{html.escape(s)}</b>: {links or "(no notebooks)"}</p>')
    body.append("</section>")
    local_mathjax.copy_safe_into(out)
    page = ('<!DOCTYPE html>\n<html lang="zh-Hant"><head><meta charset="utf-8">'
            f'<meta http-equiv="Content-Security-Policy" content="{CSP}">'
            '<meta name="referrer" content="no-referrer"><title>HW2 answers</title>'
            '<meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<style>{STYLE}</style>"
            f'<script src="{local_mathjax.SAFE_CONFIG}"></script>'
            f'<script id="MathJax-script" src="{local_mathjax.SAFE_RELATIVE}"></script></head><body>\n'
            + "\n".join(body) + "\n</body></html>\n")
    path = out / "answers.html"
    path.write_text(page, encoding="utf-8")
    return path


def report_json(report) -> str:
    """The JSON report without the submitted sources (they are the student's files, kept beside it)."""
    from dataclasses import asdict

    data = asdict(report)
    data.pop("sources", None)
    data.pop("uid", None)
    for records, kept in ((data["checks"], report.checks), (data["notes"], report.notes)):
        for entry, result in zip(records, kept):  # the diagnosis as the student reads it, beside its tag
            entry["case"], entry["hint"] = result.case, result.hint
    return json.dumps(data, indent=2, ensure_ascii=False)

