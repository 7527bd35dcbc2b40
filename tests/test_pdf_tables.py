"""Tables and math in the PDF edition typeset as in the HTML, not printed as monospace LaTeX source.

The computed tables (``derivations.display.table`` and ``agreement_table``) are HTML for the
book and JupyterLab; the LaTeX builder cannot use HTML and took their ``text/plain`` form, so
the PDF showed a monospace block of ``$B^{\\mathsf T} B$`` and ``$-1.1 \\times 10^{-8}$ mrad``
cut off at the margin. They now carry a MyST pipe table (``text/markdown``), which myst-nb
gives the LaTeX builder before ``text/plain``. Checked on the PDF that the book builds:

* the text (``pdftotext``) has no table printed as source: no Markdown pipe-table row, no rule
  of dashes of the plain-text form, and no ``$...$`` span with LaTeX markup, on any line that is
  not code (code has ASCII quotes; prose is set with typographic ones);
* the LaTeX source has as many tables as the HTML pages have, so none became a code block.
"""

import re
import subprocess

import pytest

from .test_book import pages
from .test_pdf import built_pdf, require_toolchain  # noqa: F401 (the PDF fixture)

pytestmark = [pytest.mark.chapters, pytest.mark.xdist_group("book")]

#: A Markdown table row or its alignment rule, as printed source.
PIPE_ROW = re.compile(r"^\s*\|.*\|.*\|\s*$|\|\s*:?-{2,}:?\s*\|")
#: The rule under the heading of the plain-text table form (runs of dashes two spaces apart).
PLAIN_RULE = re.compile(r"^\s*-{3,}(?: {2,}-{3,})+\s*$")
#: $...$ with LaTeX markup in it, not opened inside a quoted string (matplotlib labels in code).
DOLLAR_SPAN = re.compile(r"(?<![\"'$])\$(?!\$)(?=[^$\n]*(?:\\[A-Za-z]|[_^]\{))[^$\n]{1,120}\$")


def source_lines(text):
    """Lines of PDF text that show a table or LaTeX as source.

    A line with an ASCII quote is code (prose is set with typographic quotes and apostrophes),
    where ``$...$`` and pipe rows are string literals (matplotlib labels, tables built in code).
    """
    return [line for line in text.splitlines() if not ('"' in line or "'" in line)
            and (PIPE_ROW.search(line) or PLAIN_RULE.match(line) or DOLLAR_SPAN.search(line))]


def test_source_line_rules_on_examples():
    shown_as_source = [
        "| $B^{\\mathsf T} B$ | printed Eq. (4) | 9 | 0 (exact) | yes |",
        "Derived            Compared with     Entries",
        "-----------------  ---------------   -------",
        "rotor 2   $-1.1 \\times 10^{-8}$ mrad",
        "|:--|--:|",
    ]
    found = [line for line in shown_as_source if source_lines(line)]
    assert found == [shown_as_source[0], shown_as_source[2], shown_as_source[3], shown_as_source[4]]
    typeset = [
        "B TB printed Eq. (4) 9 0 (exact) yes", "−1.1 × 10−8 mrad",
        'axes[0].plot(t, x, label=r"$\\psi$")', "ax.set(ylabel=\"$r_1$ [m]\")",
        'checks.append((r"$S + S^{\\mathsf T}$, $S = B^{\\mathsf T}\\dot B$", "zero",',
        'rows = ["| vehicle | rotors | roll torque |",',
        "the cost is $5, or $10 with tax", "x = a | b",
    ]
    assert not [line for line in typeset if source_lines(line)]


def test_no_table_or_latex_printed_as_source(built_pdf):  # noqa: F811
    text = subprocess.run(["pdftotext", "-layout", str(built_pdf / "book.pdf"), "-"],
                          capture_output=True, text=True, check=True).stdout
    found = source_lines(text)
    assert not found, f"{len(found)} lines of the PDF show LaTeX or a table as source, e.g.:\n" + "\n".join(found[:15])


def test_every_table_of_the_html_is_a_table_in_print(built_book, built_pdf):  # noqa: F811
    _, html = built_book
    on_screen = 0
    for path in pages(html):
        if path.name in ("genindex.html", "search.html", "py-modindex.html"):
            continue
        body = path.read_text(errors="replace")
        main = body[body.find("<main"):body.rfind("</main>")] if "<main" in body else body
        on_screen += len(re.findall(r"<table\b", main))
    tex = (built_pdf / "book.tex").read_text()
    in_print = len(re.findall(r"\\begin\{(?:tabulary|longtable|tabular)\}", tex))
    assert on_screen > 40  # the chapters' computed tables and the conventions
    assert in_print == on_screen, f"{on_screen} tables in the HTML, {in_print} in the LaTeX source"
