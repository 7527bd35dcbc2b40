"""What the reader of the HTML book sees: no LaTeX source printed as text, no code clipped on the right,
one PDF in the download menu.

MathJax (configured by Sphinx and myst-parser) typesets ``\\(...\\)``, ``\\[...\\]`` and ``$$...$$``
anywhere on a page except inside ``pre``, ``code``, ``script``, ``style`` and ``textarea``. So
LaTeX that a reader sees as source is a LaTeX control word (``\\frac``, ``\\begin``, ``\\left``),
a ``_{`` or ``^{``, or a stray ``$`` next to such markup, in a text node outside those tags and
outside those delimiters. :func:`raw_latex` finds them in the built HTML of every page (a
static scan, fast); one page is also checked in Chromium after MathJax has run, where any
LaTeX left in a text node is by definition what the reader sees, and the two must agree.
"""

import os
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest

from .conftest import CHROMIUM, ROOT, offline_context
from .test_book import pages

pytestmark = [pytest.mark.chapters, pytest.mark.xdist_group("book")]

#: Tags whose text MathJax leaves alone (its default skipHtmlTags), and hidden ones.
SKIPPED = {"pre", "code", "script", "style", "textarea", "noscript", "annotation", "annotation-xml", "kbd", "samp"}
VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"}
#: What MathJax typesets, outside the skipped tags.
DELIMITED = re.compile(r"\\\(.*?\\\)|\\\[.*?\\\]|\$\$.*?\$\$", re.S)
#: LaTeX markup: a control word, a braced sub- or superscript, or a math-mode dollar touching one.
RAW = re.compile(r"\\(?:[A-Za-z]{2,}|[,;!{}|])|[_^]\{|\$(?=\\|[A-Za-z]_)")


class _Text(HTMLParser):
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack, self.found = [], []

    def handle_starttag(self, tag, attrs):
        if tag not in VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if tag in self.stack:
            while self.stack and self.stack.pop() != tag:
                pass

    def handle_data(self, data):
        if SKIPPED.intersection(self.stack):
            return
        rest = DELIMITED.sub(" ", data)
        for m in RAW.finditer(rest):
            self.found.append(rest[max(0, m.start() - 40): m.end() + 40].replace("\n", " "))


def raw_latex(html):
    """Pieces of LaTeX source that a page shows as text (with 40 characters of context)."""
    parser = _Text()
    parser.feed(html)
    parser.close()
    return parser.found


def test_raw_latex_rule_on_examples():
    shown_as_text = [
        "<p>A_{+} = \\left[\\begin{matrix}0 &amp; 1\\end{matrix}\\right]</p>",  # Markdown(matrix_equation(...))
        "<td>a spin rate or $</td><td>\\sin\\theta</td>",  # a pipe splitting $|\\sin\\theta|$
        "<div class='cell_output'><p>$B^{\\mathsf T} B$</p></div>",
    ]
    for html in shown_as_text:
        assert raw_latex(html), html
    typeset_or_code = [
        '<span class="math notranslate nohighlight">\\(A_{+} = \\frac{1}{2}\\)</span>',
        '<div class="math">\\[\\begin{aligned} x &amp;= 1 \\end{aligned}\\]</div>',
        "<td>\\(-1.1 \\times 10^{-8}\\) mrad</td>",
        "<pre>Markdown(r'\\frac{a}{b}')</pre>", "<p>call <code>x_{1}</code></p>",
        "<p>$$\\left(x\\right)$$</p>", "<p>costs $5 and $10, snake_case, a^2</p>",
    ]
    for html in typeset_or_code:
        assert not raw_latex(html), html


def test_no_page_shows_raw_latex_as_text(built_book):
    proc, html = built_book
    assert proc.returncode == 0, "the book did not build"
    found = {}
    for path in pages(html):
        hits = raw_latex(path.read_text(encoding="utf8", errors="replace"))
        if hits:
            found[path.relative_to(html).as_posix()] = hits
    report = "\n".join(f"{rel}: {len(h)} piece(s), e.g. {h[:3]}" for rel, h in found.items())
    assert not found, f"LaTeX source shown as text:\n{report}"


_SEEN_RAW = """() => {
  const skip = new Set(['PRE', 'CODE', 'SCRIPT', 'STYLE', 'TEXTAREA', 'NOSCRIPT', 'KBD', 'SAMP', 'MJX-CONTAINER']);
  const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  const out = [];
  let n;
  while ((n = walker.nextNode())) {
    let e = n.parentElement, hidden = false;
    for (; e; e = e.parentElement) if (skip.has(e.tagName) || e.classList.contains('MathJax_Preview')) { hidden = true; break; }
    if (!hidden && n.textContent.trim()) out.push(n.textContent);
  }
  return out;
}"""


def test_what_mathjax_leaves_agrees_with_the_static_scan(built_book):
    """On the page with the most symbolic output, typeset in Chromium: no LaTeX left in the text
    a reader sees, and the page has math, so the scan above looks at the right thing."""
    proc, html = built_book
    assert proc.returncode == 0, "the book did not build"
    if not Path(CHROMIUM).exists():
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed")
        pytest.skip("chromium is not installed (Debian package chromium)")
    from playwright.sync_api import sync_playwright

    page_path = html / "book" / "other_frames.html"
    with sync_playwright() as pw:
        browser, context, _ = offline_context(pw, ("file:", "data:", "blob:", "about:"))
        page = context.new_page()
        page.goto(page_path.as_uri())
        page.wait_for_function("window.MathJax && MathJax.startup && MathJax.startup.promise", timeout=30000)
        page.evaluate("MathJax.startup.promise")
        typeset = page.evaluate("document.querySelectorAll('mjx-container').length")
        texts = page.evaluate(_SEEN_RAW)
        clipped = page.evaluate("Array.from(document.querySelectorAll('div.cell pre'))"
                                ".filter(e => e.scrollWidth > e.clientWidth + 1).map(e => e.textContent.slice(0, 60))")
        browser.close()
    assert not clipped, f"code cells clipped on the right at 1280 px (book/_ext/static/quadbook.css wraps them): {clipped}"
    assert typeset > 50  # the allocation matrices, the tables' math, the prose's math
    seen = [t[max(0, m.start() - 40): m.end() + 40] for t in texts for m in RAW.finditer(t)]
    assert not seen, seen
    assert not raw_latex(page_path.read_text(encoding="utf8"))


MENU_ENTRY = re.compile(r'<span class="btn__text-container">([^<]*)</span>')


def test_the_download_menu_offers_one_clearly_named_pdf(built_book):
    """Not the theme's ".pdf" (the print dialog) beside "book.pdf": one entry that says what it gives."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("pdf_edition", ROOT / "book" / "_ext" / "pdf_edition.py")
    pdf_edition = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(pdf_edition)
    proc, html = built_book
    assert proc.returncode == 0, "the book did not build"
    expected = pdf_edition.BOOK_PDF_TEXT if (html / pdf_edition.PDF_NAME).exists() else pdf_edition.PRINT_TEXT
    for path in (html / "book").glob("*.html"):
        entries = MENU_ENTRY.findall(path.read_text(encoding="utf8", errors="replace"))
        pdf = [e for e in entries if "pdf" in e.lower() or "print" in e.lower()]
        assert pdf == [expected], f"{path.name}: the download menu offers {entries}"
