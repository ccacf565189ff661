"""What the grader writes for people: each student's feedback, the class summary, the answers side by side.

* ``feedback/<name>.md`` (zh-TW, plain text that also renders as Markdown):
  points per exercise, every check with PASS/FAIL and, for a failure, the
  catalogue's diagnosis (sentence and tag; never the expected answer of a hidden
  check), the 0-point convention checks, which notebooks ran, the flags.
* ``summary.csv``, ``canvas.csv``, ``moodle.csv``: :mod:`semester` (the class's gradebook).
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
from untrusted import SafeWriter

PASS, FAIL = "✅ PASS", "❌ FAIL"


# --------------------------------------------------------------------------- feedback


def feedback(report, name: str, extra: list | None = None) -> str:
    """The student's feedback (zh-TW Markdown); ``extra``: the class run's lines (total, written marks, lateness)."""
    spec = lib_course.current()  # the course's own assignment and term head the feedback
    lines = [f"# {spec.assignment}評分回饋:{name}", "", f"{spec.header()}", ""]
    if report.error:
        lines += [f"**這份繳交無法評分:** {report.error}", "",
                  "請用學生版的 `make submit` 重新打包(它會寫出 `build/hw2-<學號>.zip`),再上傳那個 zip。", ""]
    lines += [f"**{'函式(自動評分)' if extra else '總分'}:{report.score}/{report.total}**", "", "| 部分 | 得分 |",
              "|---|---:|"]
    lines += [f"| {ex} | {earned}/{total} |" for ex, (earned, total) in report.exercises.items()]
    if extra:
        lines += [""] + extra
    lines += ["", "## 檢查", "",
              "每一項列出檢查的內容與結果;沒通過的項目附上最可能的錯誤(一句說明與標籤,和 `check(...)` 的說法相同)。"
              "標示「hidden」的是不公開的檢查:只說明哪裡不對,不列出正確答案。", ""]
    lines += _check_lines(report.checks)
    if report.notes:
        lines += ["", "## 工作簿慣例的檢查(0 分,不計分)", ""] + _check_lines(report.notes)
    if report.notebooks:
        lines += ["", "## 筆記本(評分時依序在同一個 kernel 裡由上到下執行,每本都像在全新的 kernel 裡)", ""]
        for stem, status in report.notebooks.items():
            if status.get("ran"):
                lines.append(f"- {stem}:✅ 由上到下執行完畢")
            elif status.get("timed_out"):
                lines.append(f"- {stem}:❌ 超過時間限制,被中止")
            else:
                cells = "、".join(str(k + 1) for k in status.get("errors", []))  # numbered as JupyterLab does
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


def write_feedback(report, name: str, out: Path, extra: list | None = None) -> Path:
    path = out / "feedback" / f"{name}.md"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(feedback(report, name, extra), encoding="utf-8")
    return path


# --------------------------------------------------------------------------- the class


def written_text(report, exercise: str) -> str:
    """A student's written answer to ``exercise`` (all its Markdown cells), normalised: NFKC, lower case, letters,
    digits and math symbols only; empty when left as given."""
    import unicodedata

    parts = [a["source"] for a in report.answers if a.get("cell_type") == "markdown" and not a.get("blank")
             and (a["id"] == exercise or a["id"].startswith(exercise + "-"))]
    text = unicodedata.normalize("NFKC", "\n".join(parts)).lower()
    return re.sub(r"[^\w+\-*/=^()\[\]{}<>|]", "", text)  # letters, digits and math symbols (\w: and "_")


#: written answers this alike (the Jaccard index of their normalised texts' 5-grams) are listed; shorter never
WRITTEN_SIMILAR, WRITTEN_MIN_CHARS = 0.8, 30


def similar_written(named: dict) -> list[tuple]:
    """``(exercise, similarity, a, b)`` of written answers that are (nearly) the same text (linear in each
    answer's length, bounded per pair: :mod:`similarity`)."""
    pairs = []
    for exercise in lib_course.current().written:
        texts = {n: t for n, r in named.items() if len(t := written_text(r, exercise)) >= WRITTEN_MIN_CHARS}
        pairs += [(exercise, score, a, b) for score, a, b in
                  similarity.similar_pairs(texts, threshold=WRITTEN_SIMILAR, fingerprint=similarity.text_fingerprints)]
    return sorted(pairs, key=lambda p: -p[1])


def clusters(pairs) -> list[list[str]]:
    """Students joined by any pair (code or written), as groups of two or more, largest first (union-find)."""
    parent: dict[str, str] = {}

    def root(x):
        parent.setdefault(x, x)
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b in pairs:
        parent[root(a)] = root(b)
    groups: dict[str, list] = {}
    for x in parent:
        groups.setdefault(root(x), []).append(x)
    return sorted((sorted(g) for g in groups.values() if len(g) > 1), key=lambda g: (-len(g), g))


def write_similar(named: dict, out: Path) -> Path:
    """``similar.csv``: near-identical submitted modules and written answers across the class, most alike first,
    each pair with its cluster; ``similar.html``: each cluster's shared lines side by side."""
    code_pairs, shared = [], {}
    for module in FILES:
        files = {name: r.sources[module] for name, r in named.items() if module in r.sources}
        template = stub_module((ROOT / module).read_text(encoding="utf-8"))
        for score, a, b in similarity.similar_pairs(files, template):
            code_pairs.append((module, score, a, b))
            shared.setdefault((a, b), []).append((module, files[a], files[b], template))
    written = similar_written(named)
    for exercise, _, a, b in written:
        shared.setdefault((a, b), []).append((exercise, "\n".join(x["source"] for x in named[a].answers
                                                                  if x["id"].startswith(exercise)),
                                               "\n".join(x["source"] for x in named[b].answers
                                                         if x["id"].startswith(exercise)), ""))
    groups = clusters([(a, b) for _, _, a, b in code_pairs + written])
    group_of = {name: k + 1 for k, g in enumerate(groups) for name in g}
    path = out / "similar.csv"
    out.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = SafeWriter(fh)
        writer.writerow(["file", "similarity", "student a", "student b", "cluster", "note"])
        for what, score, a, b in code_pairs + written:
            writer.writerow([what, f"{score:.2f}", a, b, group_of.get(a, ""), "to look at, not a verdict"])
    _write_clusters(groups, shared, out / "similar.html")
    return path


#: pairs shown per cluster in similar.html (the most alike first; similar.csv lists them all)
PAIRS_SHOWN = 12


def _write_clusters(groups: list, shared: dict, path: Path) -> None:
    """Each cluster: its members, and for its first pairs (:data:`PAIRS_SHOWN`) the lines both hold beyond the
    template, side by side, with their line numbers."""
    body = ["<h1>Similar submissions: clusters</h1>",
            "<p>Students joined by near-identical code or written answers (to look at, not a verdict). "
            "For each pair, the lines both hold that the edition did not give.</p>"]
    if not groups:
        body.append("<p>No cluster.</p>")
    for k, group in enumerate(groups, start=1):
        body.append(f'<section><h2 id="cluster-{k}">Cluster {k}: {", ".join(html.escape(g) for g in group)}</h2>')
        members = set(group)
        pairs = [(key, items) for key, items in shared.items() if key[0] in members][:PAIRS_SHOWN]
        if len(pairs) == PAIRS_SHOWN:
            body.append(f"<p>The first {PAIRS_SHOWN} pairs of this cluster (similar.csv lists every pair).</p>")
        for (a, b), items in pairs:
            for what, text_a, text_b, template in items:
                given = {ln.strip() for ln in template.splitlines()}
                lines_b = {ln.strip() for ln in text_b.splitlines()}
                where_b = {}
                for j, ln in enumerate(text_b.splitlines(), start=1):
                    where_b.setdefault(ln.strip(), j)
                both = [(i, where_b[ln.strip()], ln) for i, ln in enumerate(text_a.splitlines(), start=1)
                        if ln.strip() and ln.strip() in lines_b and ln.strip() not in given][:60]
                body.append(f"<h3>{html.escape(a)} · {html.escape(b)} · {html.escape(what)} "
                            f"({len(both)} shared line(s))</h3>")
                body.append('<table><thead><tr><th scope="col">' + html.escape(a) + '</th><th scope="col">'
                            + html.escape(b) + "</th></tr></thead><tbody>"
                            + "".join(f"<tr><td><pre>{i}: {html.escape(ln)}</pre></td><td><pre>{j}: {html.escape(ln)}"
                                      "</pre></td></tr>" for i, j, ln in both) + "</tbody></table>")
        body.append("</section>")
    path.write_text(page(f"{lib_course.current().short} similar submissions", body, lang="en", math=False,
                         style="table{border-collapse:collapse;width:100%}td{border:1px solid #ccc;"
                               "vertical-align:top;width:50%}td pre{margin:0}"), encoding="utf-8")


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


def page(title: str, body: list, lang: str = "zh-Hant", style: str = "", scripts: tuple = (),
         math: bool = True) -> str:
    """One of the grader's pages for the TA (answers, marking, similar): :data:`CSP`, no referrer, :data:`STYLE`
    and ``style``; with ``math`` MathJax's safe local build (:mod:`local_mathjax`); ``scripts``: its own local
    files, deferred."""
    head = [f'<meta http-equiv="Content-Security-Policy" content="{CSP}">',
            f'<meta name="referrer" content="no-referrer"><title>{html.escape(title)}</title>',
            '<meta name="viewport" content="width=device-width, initial-scale=1">', f"<style>{STYLE}{style}</style>"]
    if math:
        head += [f'<script src="{local_mathjax.SAFE_CONFIG}"></script>',
                 f'<script id="MathJax-script" src="{local_mathjax.SAFE_RELATIVE}"></script>']
    head += [f'<script src="{html.escape(name)}" defer></script>' for name in scripts]
    return (f'<!DOCTYPE html>\n<html lang="{lang}"><head><meta charset="utf-8">' + "".join(head) + "</head><body>\n"
            + "\n".join(body) + "\n</body></html>\n")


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
    spec = lib_course.current()
    body = [f'<h1>{html.escape(spec.assignment)}:每一題的所有作答</h1>', f"<p>{html.escape(spec.header())}</p>",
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
    path = out / "answers.html"
    path.write_text(page(f"{spec.short} answers", body), encoding="utf-8")
    return path


MARKING_JS = Path(__file__).resolve().parent / "marking.js"


def _within(cells: list, md, budget: int = ANSWERS_PER_STUDENT) -> str:
    """The cells' HTML, whole cells only, up to ``budget`` bytes; then a note that the rest was cut."""
    parts = []
    for cell in cells:
        part = _answer_html(cell, md)
        if len(part) > budget:
            parts.append(f'<p class="cut">(cut: past {ANSWERS_PER_STUDENT // 2**20} MiB of this answer; the notebook '
                         "in the submission holds it all)</p>")
            break
        parts.append(part)
        budget -= len(part)
    return "\n".join(parts)


def write_marking(named: dict, rows: list, out: Path) -> Path:
    """``marking.html``: each ✏️ written exercise of ``course.toml [written]``, one at a time across students, with a
    points field and a comment per answer (pre-filled from the marks merged), saved as ``marks.csv`` by its own
    script (``marking.js`` beside it; offline from ``file://``, inert like ``answers.html``)."""
    spec = lib_course.current()
    md = _markdown()
    qs = questions()
    by_q = {ex: next((q for q in qs if q["id"] == ex or q["id"].startswith(ex + "-")), None) for ex in spec.written}
    written = {r.key: r.written for r in rows}
    students = list(named)
    body = [f'<h1>{html.escape(spec.assignment)}:問答評分 (marking)</h1>', f"<p>{html.escape(spec.header())}</p>",
            "<p>One written exercise at a time, every student's answer in turn. Enter the points and a comment, then "
            "<b>Save marks.csv</b> and keep the file: <code>make grade-all … MARKS=marks.csv</code> adds the points "
            "to the totals, the gradebooks and each student's feedback (grading again keeps them). "
            "<b>Load</b> reads a marks.csv back into this page.</p>",
            '<div class="bar"><button type="button" id="save">Save marks.csv</button> '
            '<label>Load a marks.csv <input type="file" id="load" accept=".csv,text/csv"></label> '
            '<span id="status" role="status" aria-live="polite"></span></div>',
            '<nav><b>Exercises:</b> ' + " ".join(f'<a href="#mark-{html.escape(ex)}">{html.escape(ex)}</a>'
                                                 for ex in spec.written) + "</nav>"]
    for ex, maximum in spec.written.items():
        q = by_q[ex] or {"title": ex, "prompt": "", "notebook": ""}
        body.append(f'<section class="q" id="mark-{html.escape(ex)}"><h2>{html.escape(ex)} · '
                    f'{html.escape(q.get("notebook", ""))} · {md.renderInline(q.get("title", ""))} '
                    f'(0–{lib_course.tidy(maximum)})</h2>')
        if q.get("prompt"):
            body.append(f'<div class="prompt">{md.render(q["prompt"])}</div>')
        for s in students:
            cells = [a for a in named[s].answers if a["id"] == ex or a["id"].startswith(ex + "-")]
            shown = _within(cells, md) or "<p>(no such cell)</p>"
            blank = bool(cells) and all(a.get("blank") for a in cells)
            points, comment = written.get(s, {}).get(ex, ("", ""))
            ident = html.escape(f"{s}--{ex}")
            body.append(
                f'<article class="answer{" blank" if blank else ""}" data-student="{html.escape(s)}" '
                f'data-exercise="{html.escape(ex)}"><h3>{html.escape(s)}{" (left as given)" if blank else ""}</h3>'
                f"{shown}"
                f'<div class="mark"><label for="p-{ident}">Points</label> <input id="p-{ident}" class="points" '
                f'type="number" min="0" max="{lib_course.tidy(maximum)}" step="0.5" inputmode="decimal" '
                f'value="{html.escape(str(lib_course.tidy(points)) if points != "" else "")}"> / {lib_course.tidy(maximum)} '
                f'<label for="c-{ident}">Comment</label> <textarea id="c-{ident}" class="comment" rows="2">'
                f"{html.escape(comment)}</textarea></div></article>")
        body.append("</section>")
    local_mathjax.copy_safe_into(out)
    (out / MARKING_JS.name).write_text(MARKING_JS.read_text(encoding="utf-8"), encoding="utf-8")
    path = out / "marking.html"
    path.write_text(page(f"{spec.short} marking", body, scripts=(MARKING_JS.name,),
                         style=".bar{position:sticky;top:0;background:#fff;padding:.5em 0;border-bottom:1px solid #ccc}"
                               ".mark{background:#fffbe6;padding:.4em;margin:.5em 0}.mark textarea{width:100%}"
                               "input[aria-invalid=true]{outline:3px solid #c00}"), encoding="utf-8")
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

