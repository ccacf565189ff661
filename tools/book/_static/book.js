/* The workbook's site: a box that scrolls sideways (a wide formula, output, table or code on a phone) can be
   reached and scrolled from the keyboard, under a name of its own ("程式碼 3(可左右捲動)"); one that fits
   stays out of the Tab order (axe: scrollable-region-focusable).  A table keeps its role (a screen reader
   still reads it as a table).  Run when the page is laid out, after MathJax, and on resize. */
(function () {
  var kinds = [["div.highlight", "程式碼"], [".cell_output pre", "輸出"], [".cell_output", "輸出"],
               ["div.math, mjx-container[display='true']", "公式"], ["span.math.math-wide", "公式"],
               [".bd-article table", "表格"], [".animation", "播放器"]];
  var SUFFIX = "(可左右捲動)", count = {};  // numbers only grow: no two boxes share a name
  function widen() {  // inline math wider than the text column: its own scroll box (the theme's clips it)
    document.querySelectorAll(".bd-article span.math").forEach(function (el) {
      var inner = el.querySelector("mjx-container"), column = el.closest("p, li, td, div") || el.parentElement;
      var wide = inner && inner.getBoundingClientRect().width > column.clientWidth + 1;
      el.classList.toggle("math-wide", !!wide);
    });
  }
  function mark() {
    widen();
    kinds.forEach(function (kind) {
      document.querySelectorAll(kind[0]).forEach(function (el) {
        if (el.getAttribute("data-scroll-kind") && el.getAttribute("data-scroll-kind") !== kind[1]) { return; }
        var scrolls = el.scrollWidth > el.clientWidth + (kind[1] === "公式" ? 0 : 1);
        el.classList.toggle("scrolls-x", scrolls);  // book.css shades the edge that hides more
        if (scrolls && !el.hasAttribute("tabindex")) {
          count[kind[1]] = (count[kind[1]] || 0) + 1;
          el.setAttribute("tabindex", "0");
          el.setAttribute("data-scroll-stop", "1");
          el.setAttribute("data-scroll-kind", kind[1]);
          if (!el.getAttribute("aria-label")) {
            el.setAttribute("aria-label", kind[1] + " " + count[kind[1]] + SUFFIX);
            if (el.tagName !== "TABLE" && !el.getAttribute("role")) { el.setAttribute("role", "region"); }
          }
        } else if (!scrolls && el.getAttribute("data-scroll-stop") === "1") {
          el.removeAttribute("tabindex");
          el.removeAttribute("data-scroll-stop");
          el.removeAttribute("data-scroll-kind");
          if ((el.getAttribute("aria-label") || "").endsWith(SUFFIX)) {
            el.removeAttribute("aria-label");
            if (el.getAttribute("role") === "region") { el.removeAttribute("role"); }
          }
        }
      });
    });
  }
  function laidOut() { document.documentElement.setAttribute("data-laid-out", "1"); }  // for the browser tests
  window.addEventListener("load", function () {
    mark();
    if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
      MathJax.startup.promise.then(mark).then(laidOut);
    } else { laidOut(); }
  });
  window.addEventListener("resize", mark);
})();
/* A figure opens at its own size (a 2x PNG shown at half its pixels: the size its text was made for) in a
   dialog that scrolls, on a phone too; Escape or 關閉 closes it and the focus goes back to the figure. */
(function () {
  var dialog;
  function open(link, event) {
    var img = link.querySelector("img");
    if (!img || !img.naturalWidth || typeof HTMLDialogElement === "undefined") { return; }
    event.preventDefault();
    if (!dialog) {
      dialog = document.createElement("dialog");
      dialog.className = "figure-dialog";
      dialog.innerHTML = '<div class="figure-dialog-box" tabindex="0" role="region"></div>' +
                         '<button type="button" class="figure-dialog-close">關閉</button>';
      dialog.querySelector("button").addEventListener("click", function () { dialog.close(); });
      dialog.addEventListener("close", function () { if (dialog.opener) { dialog.opener.focus(); } });
      dialog.addEventListener("keydown", function (event) {  // Escape closes it, whatever else listens for keys
        if (event.key === "Escape") { event.preventDefault(); dialog.close(); }
      });
      document.body.appendChild(dialog);
    }
    var box = dialog.querySelector(".figure-dialog-box"), big = img.cloneNode(true);
    big.removeAttribute("width");
    big.removeAttribute("height");
    big.style.width = (img.naturalWidth / 2) + "px";
    box.innerHTML = "";
    box.appendChild(big);
    box.setAttribute("aria-label", "原尺寸的圖(可捲動)");
    dialog.setAttribute("aria-label", "原尺寸的圖");
    dialog.opener = link;
    dialog.showModal();
    box.focus();
  }
  document.addEventListener("click", function (event) {
    var link = event.target.closest && event.target.closest("a.figure-open");
    if (link) { open(link, event); }
  });
})();
/* sphinx-copybutton speaks English on a zh-TW page: its buttons' names in Traditional Chinese */
window.addEventListener("load", function () {
  document.querySelectorAll("button.copybtn").forEach(function (b) {
    b.setAttribute("aria-label", "複製程式碼");
    b.setAttribute("data-tooltip", "複製程式碼");
  });
});
/* A phone (the theme's sidebars): pydata-sphinx-theme opens its sidebar dialogs from the first .primary-toggle
   and .secondary-toggle of the page, in its navbar, which sphinx-book-theme hides; the toggles one sees (the
   book's header: 切換主要側欄, 切換本頁目錄) did nothing.  They pass their click (a tap, Enter, Space) on to
   the theme's, with the focus on themselves, so that closing the dialog gives it back to them. */
document.addEventListener("DOMContentLoaded", function () {
  ["primary", "secondary"].forEach(function (side) {
    var toggles = document.querySelectorAll("." + side + "-toggle"), theme = toggles[0];
    Array.prototype.slice.call(toggles, 1).forEach(function (toggle) {
      toggle.addEventListener("click", function (event) {
        event.preventDefault();
        event.stopPropagation();
        toggle.focus();
        theme.click();
      });
    });
  });
  // a link chosen in a sidebar dialog (a heading of this page, another page) closes it: the page is what was asked for
  document.addEventListener("click", function (event) {
    var link = event.target.closest && event.target.closest("dialog[id$='-sidebar-modal'] a[href]");
    var dialog = link && link.closest("dialog");
    if (dialog && dialog.open) { setTimeout(function () { dialog.close(); }, 0); }  // after the link has done its work
  });
});
/* Figures and players keep their text at 9 CSS px or more in the page (a 390 px phone shrank it to 5-7 px):
   a figure narrower than its column is left alone; a wider one shrinks only as far as its smallest text
   allows (data-min-text-px: the smallest text at the figure's own size, lib/given/plots.py) and the rest
   scrolls sideways in its output box (book.js above makes that box reachable; book.css shades the edge
   that hides more).  A tap still opens the figure at its own size. */
(function () {
  var READABLE = 9;
  function own(img, ownWidth, smallest) {
    if (!ownWidth || !smallest) { return; }
    img.style.minWidth = Math.min(ownWidth, Math.ceil(ownWidth * READABLE / smallest)) + "px";
  }
  function readable() {
    document.querySelectorAll("img[data-min-text-px]").forEach(function (img) {
      // shown at its own size: the width myst-nb writes (the output's metadata), else half its 2x pixels
      own(img, parseFloat(img.style.width) || img.naturalWidth / 2, parseFloat(img.getAttribute("data-min-text-px")));
    });
    document.querySelectorAll(".animation[data-text-layout]").forEach(function (player) {
      var img = player.querySelector("img"), layout;
      try { layout = JSON.parse(player.getAttribute("data-text-layout")); } catch (e) { return; }
      if (img) { own(img, img.naturalWidth, layout.min_text_px); }  // a player's frames: 1x, at its dpi
    });
  }
  function update() {
    readable();
    window.dispatchEvent(new Event("resize"));  // the scroll boxes again (mark, above), now that figures are wider
  }
  window.addEventListener("load", update);
  document.addEventListener("DOMContentLoaded", function () {
    document.querySelectorAll(".animation img, img[data-min-text-px]").forEach(function (img) {
      img.addEventListener("load", update);
    });
  });
})();
