/* The workbook's site: a box that scrolls sideways (a wide formula, output or table on a phone) can be
   reached and scrolled from the keyboard; one that fits stays out of the Tab order (axe:
   scrollable-region-focusable). Run when the page is laid out, after MathJax, and on resize. */
(function () {
  var boxes = ".cell_output, div.math, mjx-container[display='true'], .bd-article table, .animation, " +
              "div.highlight, .cell_output pre";
  function mark() {
    document.querySelectorAll(boxes).forEach(function (el) {
      var scrolls = el.scrollWidth > el.clientWidth + 1;
      if (scrolls && !el.hasAttribute("tabindex")) {
        el.setAttribute("tabindex", "0");
        el.setAttribute("data-scroll-stop", "1");
        if (!el.getAttribute("aria-label") && !el.getAttribute("role")) {
          el.setAttribute("role", "region");
          el.setAttribute("aria-label", "可左右捲動的內容");
        }
      } else if (!scrolls && el.getAttribute("data-scroll-stop") === "1") {
        el.removeAttribute("tabindex");
        el.removeAttribute("data-scroll-stop");
        if (el.getAttribute("aria-label") === "可左右捲動的內容") {
          el.removeAttribute("role");
          el.removeAttribute("aria-label");
        }
      }
    });
  }
  window.addEventListener("load", function () {
    mark();
    if (window.MathJax && MathJax.startup && MathJax.startup.promise) { MathJax.startup.promise.then(mark); }
  });
  window.addEventListener("resize", mark);
})();
/* sphinx-copybutton speaks English on a zh-TW page: its buttons' names in Traditional Chinese */
window.addEventListener("load", function () {
  document.querySelectorAll("button.copybtn").forEach(function (b) {
    b.setAttribute("aria-label", "複製程式碼");
    b.setAttribute("data-tooltip", "複製程式碼");
  });
});
