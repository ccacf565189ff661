// The marking page's only script (tools/grade_reports.py write_marking): save the points and comments as
// marks.csv, load a marks.csv back.  No request leaves the page; it runs from file:// with no server.
(function () {
  "use strict";
  var HEADER = ["student_id", "exercise", "points", "comment"];

  function articles() {
    return Array.prototype.slice.call(document.querySelectorAll("article[data-student]"));
  }

  function quote(value) {
    var v = String(value);
    return /[",\r\n]/.test(v) ? '"' + v.replace(/"/g, '""') + '"' : v;
  }

  function valid(input) {
    var v = input.value.trim();
    var ok = v === "" || (!isNaN(Number(v)) && Number(v) >= 0 && Number(v) <= Number(input.max));
    input.setAttribute("aria-invalid", ok ? "false" : "true");
    return ok;
  }

  function toCSV() {
    var lines = [HEADER.join(",")], bad = 0, marked = 0;
    articles().forEach(function (a) {
      var points = a.querySelector("input.points"), comment = a.querySelector("textarea.comment");
      if (!valid(points)) { bad += 1; }
      var p = points.value.trim(), c = comment.value.trim();
      if (p === "" && c === "") { return; }
      if (p !== "") { marked += 1; }
      lines.push([a.dataset.student, a.dataset.exercise, p, c].map(quote).join(","));
    });
    return { text: lines.join("\r\n") + "\r\n", bad: bad, marked: marked };
  }

  function parseCSV(text) {  // RFC 4180: quoted fields, doubled quotes, CRLF or LF
    var rows = [], row = [], field = "", i = 0, quoted = false;
    text = text.replace(/^\ufeff/, "");
    while (i < text.length) {
      var ch = text[i];
      if (quoted) {
        if (ch === '"' && text[i + 1] === '"') { field += '"'; i += 2; continue; }
        if (ch === '"') { quoted = false; i += 1; continue; }
        field += ch; i += 1; continue;
      }
      if (ch === '"') { quoted = true; i += 1; continue; }
      if (ch === ",") { row.push(field); field = ""; i += 1; continue; }
      if (ch === "\r" || ch === "\n") {
        row.push(field); field = "";
        if (row.length > 1 || row[0] !== "") { rows.push(row); }
        row = [];
        i += (ch === "\r" && text[i + 1] === "\n") ? 2 : 1;
        continue;
      }
      field += ch; i += 1;
    }
    if (field !== "" || row.length) { row.push(field); rows.push(row); }
    return rows;
  }

  function say(text) { document.getElementById("status").textContent = text; }

  document.getElementById("save").addEventListener("click", function () {
    var csv = toCSV();
    if (csv.bad) { say(csv.bad + " points field(s) out of range: fix the outlined ones first."); return; }
    var url = URL.createObjectURL(new Blob(["\ufeff" + csv.text], { type: "text/csv;charset=utf-8" }));
    var link = document.createElement("a");
    link.href = url; link.download = "marks.csv";
    document.body.appendChild(link); link.click(); link.remove();
    setTimeout(function () { URL.revokeObjectURL(url); }, 1000);
    say("Saved marks.csv: " + csv.marked + " answer(s) marked.");
  });

  document.getElementById("load").addEventListener("change", function (event) {
    var file = event.target.files[0];
    if (!file) { return; }
    var reader = new FileReader();
    reader.onload = function () {
      var rows = parseCSV(String(reader.result)), head = rows.shift() || [];
      var col = {}; head.forEach(function (h, k) { col[h.trim()] = k; });
      if (!("student_id" in col) || !("exercise" in col) || !("points" in col)) {
        say("Not a marks CSV: expected the columns " + HEADER.join(", ") + "."); return;
      }
      var byKey = {}; articles().forEach(function (a) { byKey[a.dataset.student + "\u0000" + a.dataset.exercise] = a; });
      var loaded = 0, unknown = 0;
      rows.forEach(function (r) {
        var a = byKey[(r[col.student_id] || "") + "\u0000" + (r[col.exercise] || "")];
        if (!a) { unknown += 1; return; }
        a.querySelector("input.points").value = r[col.points] || "";
        a.querySelector("textarea.comment").value = ("comment" in col) ? (r[col.comment] || "") : "";
        valid(a.querySelector("input.points"));
        loaded += 1;
      });
      say("Loaded " + loaded + " mark(s)" + (unknown ? "; " + unknown + " row(s) name no answer on this page" : "") + ".");
    };
    reader.readAsText(file);
  });

  articles().forEach(function (a) {
    var input = a.querySelector("input.points");
    input.addEventListener("input", function () { valid(input); });
  });
}());
