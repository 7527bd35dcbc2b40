# Typesetting helpers for the chapters: the paper's c/s abbreviations, equations, tables, source.
"""Display plumbing for the chapters, so that a chapter cell only calls and shows.

Two kinds of helper live here. The LaTeX builders (:func:`latex`, :func:`matrix_equation`,
:func:`vector_equation`, :func:`sum_lines`, :func:`entries`, :func:`array_equation`) turn a SymPy result into compact
TeX; nothing here changes an expression's value. The output helpers (:func:`equation`,
:func:`prose`, :func:`quantity`, :func:`table`, :func:`agreement_table`, :func:`source`) return
objects that render the same in the built book (myst-nb) and in JupyterLab, without glue or
``literalinclude``:

- :func:`equation` is display math with the paper's number; in the book its ``label`` is a
  real equation label (``{eq}`` references resolve; ``book/_ext/paper_eqno.py`` adopts it).
- :func:`agreement_table` is the chapter's one compact "agrees with the print" table.
- :func:`source` shows a function's source, syntax-highlighted, optionally collapsed.
- :func:`table` is a plain HTML table of rounded numbers (not a dict, not a repr).
"""

import html as _html
import inspect
import re
import textwrap

import sympy as sp
from sympy.physics.vector import vlatex

from .symbols import (
    DPHI,
    DPSI,
    DTHETA,
    PHI,
    PSI,
    THETA,
    I11,
    I22,
    I33,
    kF,
    kM,
    phi,
    psi,
    t,
    theta,
)

__all__ = [
    "Tex",
    "abbreviate",
    "latex",
    "matrix_equation",
    "vector_equation",
    "sum_lines",
    "entries",
    "collected_terms",
    "array_equation",
    "equation",
    "quantity",
    "prose",
    "table",
    "agreement_table",
    "source",
    "show",
]

# Plain state symbols back to functions of time, so that rates print with dots.
_PLAIN_TO_TIME = {
    PSI: psi, THETA: theta, PHI: phi,
    DPSI: psi.diff(t), DTHETA: theta.diff(t), DPHI: phi.diff(t),
}
_NAMES_TEX = {
    **{k: f"k_{{F{i}}}" for i, k in enumerate(kF, 1)},
    **{k: f"k_{{M{i}}}" for i, k in enumerate(kM, 1)},
    I11: "I_{11}", I22: "I_{22}", I33: "I_{33}",
}


def _short_symbols():
    out = {}
    for f, plain, name in ((psi, PSI, r"\psi"), (theta, THETA, r"\theta"), (phi, PHI, r"\phi")):
        c, s = sp.Symbol(f"c{name}"), sp.Symbol(f"s{name}")
        for angle in (f, plain):
            out[sp.cos(angle)], out[sp.sin(angle)] = c, s
            # one notation in a formula: tan and double angles in the same c/s letters
            out[sp.tan(angle)] = s / c
            out[sp.sin(2 * angle)] = 2 * s * c
            out[sp.cos(2 * angle)] = c**2 - s**2
    return out


class Tex(str):
    """LaTeX without delimiters, as the builders below return it.

    A ``str``, so that it composes into larger equations (f-strings, ``+``, :func:`equation`);
    shown on its own (the last expression of a cell, or through :func:`prose`) it is display math,
    never LaTeX source printed as text.
    """

    __slots__ = ()

    def _repr_latex_(self):
        return f"$$\n{self}\n$$"

    def __repr__(self):
        return str(self)


def abbreviate(expr):
    """Write cos(psi) as c psi, sin(theta) as s theta, ... as the paper does (Eq. 4).

    tan, sin(2 x) and cos(2 x) of the three angles become s/c, 2 s c and c^2 - s^2, so that a
    formula uses one notation. Only the display changes, never the value.
    """
    return sp.sympify(expr).xreplace(_short_symbols())


def latex(expr):
    """vlatex (dots for time derivatives) of the abbreviated expression, with k_{F1}, I_{11}, ..."""
    expr = sp.sympify(expr).xreplace(_PLAIN_TO_TIME)
    return Tex(vlatex(abbreviate(expr), symbol_names=_NAMES_TEX))


def matrix_equation(lhs, M):
    """``lhs = M`` as LaTeX, with abbreviated entries."""
    return Tex(f"{lhs} = {latex(sp.Matrix(M))}")


def _pull_sign(c):
    """(sign, c) with the minus sign taken out only when that leaves fewer negative terms."""
    if isinstance(c, sp.Add):
        args = sp.Add.make_args(c)
        negative = sum(1 for a in args if a.could_extract_minus_sign())
        return ("-", -c) if 2 * negative > len(args) else ("+", c)
    return ("-", -c) if c.could_extract_minus_sign() else ("+", c)


def vector_equation(lhs, components, basis):
    """``lhs = c_1 b_1 + c_2 b_2 + c_3 b_3`` on one line per basis vector (an aligned block)."""
    rows = []
    for k, (c, b) in enumerate(zip(components, basis)):
        c = sp.sympify(c)
        sign = "+"
        if k > 0:
            sign, c = _pull_sign(c)
        body = latex(c)
        term = rf"\left({body}\right) {b}" if isinstance(c, sp.Add) else rf"{body}\, {b}"
        rows.append(f"{lhs} &= {term}" if k == 0 else f"&{sign} {term}")
    return Tex(r"\begin{aligned}" + r" \\ ".join(rows) + r"\end{aligned}")


def sum_lines(lhs, expr):
    """``lhs = term_1 + term_2 + ...`` with one term of the sum per line (an aligned block)."""
    terms = sp.Add.make_args(sp.sympify(expr))
    rows = []
    for k, term in enumerate(terms):
        sign = "+"
        if k > 0 and term.could_extract_minus_sign():
            sign, term = "-", -term
        body = latex(term)
        rows.append(f"{lhs} &= {body}" if k == 0 else f"&\\quad {sign} {body}")
    return Tex(r"\begin{aligned}" + r" \\ ".join(rows) + r"\end{aligned}")


def entries(name, M, *, skip_zero=False, upper=False):
    """Matrix ``M`` entry by entry, ``name_{ij} = ...`` one per line (an aligned block).

    For matrices too wide for the text column as a whole. ``skip_zero`` leaves out zero
    entries, ``upper`` the entries below the diagonal (for a symmetric ``M``); the caller
    should then say so in the text.
    """
    M = sp.Matrix(M)
    if upper and M != M.T:
        raise ValueError("upper=True needs a symmetric M")
    rows = []
    for i in range(M.rows):
        for j in range(M.cols):
            if (skip_zero and M[i, j] == 0) or (upper and j < i):
                continue
            index = f"{i + 1}{j + 1}" if M.cols > 1 else f"{i + 1}"
            rows.append(f"{name}_{{{index}}} &= {latex(M[i, j])}")
    return Tex(r"\begin{aligned}" + r" \\ ".join(rows) + r"\end{aligned}")


_PAPER_LABEL = re.compile(r"-eq(\d+)$")


class _Equation:
    """Display math from a code cell; the book turns the label comment into a real label."""

    def __init__(self, tex, label=None):
        self.tex, self.label = tex, label

    def _repr_latex_(self):
        if self.label is None:
            return f"$$\n{self.tex}\n$$"
        number = _PAPER_LABEL.search(self.label)
        tag = rf" \tag{{{number.group(1)}}}" if number else ""
        # A TeX comment: MathJax in JupyterLab ignores it, book/_ext/paper_eqno.py reads it.
        return f"$$\n% label: {self.label}\n{self.tex}{tag}\n$$"

    def __repr__(self):
        return self.tex if self.label is None else f"({self.label}) {self.tex}"


def collected_terms(expr, keys):
    """``expr`` as a list of terms ``factor(c_k) * key_k``, in the order of ``keys``.

    For display: one term per acceleration or product of rates, each coefficient factored. The
    sum of the list equals ``expand(expr)``; a part of ``expr`` that contains no key is the last
    term.
    """
    parts = sp.collect(sp.expand(expr), list(keys), evaluate=False)
    order = {k: n for n, k in enumerate(keys)}
    ordered = sorted(parts, key=lambda k: order.get(k, len(order)))
    return [sp.factor(parts[k]) * k for k in ordered]


def array_equation(lhs, A, *, decimals=4, unit=None):
    """``lhs = [numbers]`` as LaTeX: a numeric vector or matrix with a fixed number of decimals.

    Parameters
    ----------
    lhs : str
        LaTeX of the left side.
    A : array_like, shape (n,) or (n, m)
        Finite numbers; a 1-D array is shown as a row.
    decimals : int, default 4
        Decimals shown for every entry (no trailing zeros dropped, so columns line up).
    unit : str, optional
        Plain-text unit written after the matrix, e.g. ``"rad/s"``.
    """
    import numpy as np

    A = np.asarray(A, dtype=float)
    if A.ndim not in (1, 2) or not np.all(np.isfinite(A)):
        raise ValueError(f"A must be a finite 1-D or 2-D array, got shape {A.shape}")
    rows = A[None, :] if A.ndim == 1 else A
    body = r" \\ ".join(" & ".join(f"{round(v, decimals) + 0.0:.{decimals}f}" for v in r) for r in rows)
    unit_tex = rf"\ \text{{{unit}}}" if unit else ""
    return Tex(rf"{lhs} = \begin{{bmatrix}} {body} \end{{bmatrix}}{unit_tex}")


def equation(tex, label=None):
    """Display math ``tex`` (a LaTeX string, e.g. from :func:`matrix_equation`) from a code cell.

    Parameters
    ----------
    tex : str
        The equation, without ``$$`` delimiters. Top-level ``\\`` only inside an environment
        such as ``aligned``.
    label : str, optional
        An equation label such as ``"frames-eq4"``. In the book it is a real label: ``{eq}``
        references to it resolve, and a label ending in ``-eq<N>`` shows the paper's number
        (N) (see ``book/_ext/paper_eqno.py``); the book's own labels are lettered. In
        JupyterLab the paper's number is shown with ``\tag``.

    Returns
    -------
    object
        Rendered as ``text/latex`` by Jupyter and myst-nb; one equation per code cell output.
    """
    if not isinstance(tex, str):
        raise ValueError(f"tex must be a LaTeX string, got {type(tex).__name__}; use display.latex(expr)")
    if label is not None and not re.fullmatch(r"[A-Za-z][\w-]*", label):
        raise ValueError(f"label must be letters, digits, '-' or '_', got {label!r}")
    return _Equation(tex, label)


def quantity(value, unit="", digits=3):
    """A number as a reader sees it: ``digits`` significant figures and its unit.

    Small or large magnitudes use a power of ten in LaTeX (``$5.3 \\times 10^{-5}$``), so the
    result belongs in Markdown (see :func:`prose`). ``unit`` is plain text ("m/s", "rpm", "%").
    A negative number in text starts with the minus sign "−" (U+2212), not a hyphen.
    """
    import math

    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"value must be finite, got {value!r}")
    if value != 0 and not 1e-3 <= abs(value) < 1e6:
        mantissa, exponent = f"{value:.{digits - 1}e}".split("e")
        text = rf"${mantissa} \times 10^{{{int(exponent)}}}$"
    else:  # never fewer digits than the integer part has
        decimals = max(digits - 1 - math.floor(math.log10(abs(value))), 0) if value else digits - 1
        text = f"{value:.{decimals}f}"
        if text.startswith("-"):  # a typographic minus in text; LaTeX above has its own
            text = "\u2212" + text[1:]
    return f"{text} {unit}".strip() if unit not in ("%", "°") else f"{text}{unit}"


def prose(text):
    """A sentence whose figures are computed, as Markdown output of the cell that computes them.

    The book and JupyterLab both render it; tag the cell ``remove-input`` in the book. Use it
    with f-strings and :func:`quantity` instead of typing a number into a Markdown cell. A
    :class:`Tex` on its own (e.g. ``prose(matrix_equation("A", A))``) is shown as display math.
    """
    from IPython.display import Markdown

    if isinstance(text, Tex):  # a bare equation from the builders: display math, not LaTeX source as text
        text = f"$$\n{text}\n$$"
    return Markdown(text)


def _math_for_html(text):
    """``$...$`` to ``\\(...\\)`` (the book's MathJax only reads the latter in HTML output), `code`."""
    text = re.sub(r"`([^`]+)`", r"<code>\1</code>", text)
    return re.sub(r"\$([^$]+)\$", r"\\(\1\\)", text)


_MATH_SPAN = re.compile(r"(\$[^$]+\$)")


def _markdown_cell(text):
    """A table cell as MyST Markdown: ``|`` escaped for the pipe table, as ``\\vert`` in math."""
    parts = _MATH_SPAN.split(str(text).replace("\n", " "))
    return "".join(
        p.replace(r"\|", r"\Vert ").replace("|", r"\vert ") if k % 2 else p.replace("|", r"\|")
        for k, p in enumerate(parts)
    )


_MD_ALIGN = {"left": ":--", "right": "--:", "center": ":-:"}


def _printed_length(text):
    """Rough width of a cell in characters as typeset: math about half its source, markup none."""
    parts = _MATH_SPAN.split(str(text))
    return sum(len(p) / 2 if k % 2 else len(p.replace("**", "").replace("`", "")) for k, p in enumerate(parts))


_LINE_CHARS = 80  # characters of table text in a line of the PDF's text block, about


def _column_widths(header, rows):
    """Relative column widths (in characters): each column its longest unbreakable word, and the
    rest of a line shared by the columns whose mean cell is longer, so that LaTeX wraps long
    cells instead of squeezing a one-word column past the margin."""
    least, want = [], []
    for k in range(len(header)):
        cells = [str(header[k])] + [str(r[k]) for r in rows]
        words = [w for c in cells for w in _MATH_SPAN.sub(lambda m: "x" * int(len(m.group(0)) / 2), c).split()]
        least.append(max((len(w.replace("**", "")) for w in words), default=1) + 3)  # + the column's padding
        want.append(max(least[-1], sum(_printed_length(c) for c in cells) / len(cells)))
    free, extra = _LINE_CHARS - sum(least), [w - m for w, m in zip(want, least)]
    if sum(want) <= _LINE_CHARS or free <= 0 or not sum(extra):
        return [round(w) for w in want]
    return [round(m + free * e / sum(extra)) for m, e in zip(least, extra)]


def _markdown_table(header, rows, caption=None, align=None):
    """The same table as MyST Markdown: what the PDF edition typesets (myst-nb gives the LaTeX
    builder ``text/markdown`` before ``text/plain``, and cannot use ``text/html``).

    A pipe table inside a ``{table}`` directive whose ``:widths:`` follow the cells' lengths.
    """
    align = align or ["left"] + ["right"] * (len(header) - 1)
    lines = ["| " + " | ".join(_markdown_cell(h) for h in header) + " |",
             "|" + "|".join(_MD_ALIGN[a] for a in align) + "|"]
    lines += ["| " + " | ".join(_markdown_cell(c) for c in r) + " |" for r in rows]
    widths = " ".join(str(w) for w in _column_widths(header, rows))
    text = "```{table}\n:widths: " + widths + "\n\n" + "\n".join(lines) + "\n```"
    return f"{caption}\n\n{text}" if caption else text


class _Html:
    """A table: HTML for the book and JupyterLab, MyST Markdown for the PDF, aligned text elsewhere."""

    def __init__(self, html, plain, markdown=None):
        self._html, self._plain, self._markdown = html, plain, markdown

    def _repr_html_(self):
        return self._html

    def _repr_markdown_(self):
        return self._markdown

    def __repr__(self):
        return self._plain


_NOWRAP = "; white-space:nowrap"  # numbers and marks stay on one line


def _html_table(header, rows, caption=None, align=None):
    align = align or ["left"] + ["right"] * (len(header) - 1)
    head = "".join(f'<th style="text-align:{a}">{_math_for_html(h)}</th>' for h, a in zip(header, align))
    body = "".join(
        "<tr>" + "".join(f'<td style="text-align:{a}{_NOWRAP if a != "left" else ""}">{_math_for_html(str(c))}</td>'
                         for c, a in zip(r, align)) + "</tr>"
        for r in rows
    )
    cap = f"<caption>{_math_for_html(caption)}</caption>" if caption else ""
    return (f'<div class="mathjax_process"><table class="table quadlib-table">{cap}<thead><tr>{head}</tr></thead>'
            f"<tbody>{body}</tbody></table></div>")


def _plain_table(header, rows):
    cells = [list(map(str, header))] + [[str(c) for c in r] for r in rows]
    widths = [max(len(r[k]) for r in cells) for k in range(len(header))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)) for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def table(rows, header, *, caption=None, align=None):
    """A table of already formatted cells (strings, e.g. from :func:`quantity`) as HTML.

    Parameters
    ----------
    rows : sequence of sequence of str
        One sequence per row, as many cells as ``header``. ``$...$`` math is typeset.
    header : sequence of str
        Column headings; put units here or in the cells.
    caption : str, optional
        Shown above the table.
    align : sequence of {"left", "right", "center"}, optional
        Per column; default: first column left, the others right.

    Returns
    -------
    object
        Rendered as ``text/html`` in the book and in JupyterLab, as a Markdown (pipe) table with
        math in the PDF edition, as aligned text elsewhere.
    """
    rows = [list(r) for r in rows]
    header = list(header)
    for k, r in enumerate(rows):
        if len(r) != len(header):
            raise ValueError(f"rows[{k}] has {len(r)} cells, header has {len(header)}")
    return _Html(_html_table(header, rows, caption, align), _plain_table(header, rows),
                 _markdown_table(header, rows, caption, align))


def _is_symbolic(x):
    return isinstance(x, (sp.Basic, sp.MatrixBase))


def agreement_table(rows, *, strict=True, caption=None):
    """One compact table of "derived result agrees with its reference" checks.

    Replaces a column of zero matrices: each row compares a derived result with the paper's
    printed form (or a second route) and reports how many entries were compared and whether
    all agree.

    Parameters
    ----------
    rows : sequence of tuple
        ``(derived, reference, ours, theirs)`` or ``(derived, reference, ours, theirs, atol)``.
        ``derived`` and ``reference`` are short descriptions (text, ``$...$`` math allowed),
        e.g. ``("$B = R_\\psi R_\\theta R_\\phi$", "printed Eq. (4)", B, paper.eq4_B())``.
        Symbolic ``ours``/``theirs`` (SymPy) are compared with
        :func:`derivations.compare.difference`: they agree when every entry of the difference
        simplifies to zero. Numeric ones (floats or arrays) agree when the largest absolute
        difference is at most ``atol`` (default 1e-12), which is then shown.
    strict : bool, default True
        Raise ``AssertionError`` naming the row when a check fails, so that a chapter whose
        prose says "agrees" cannot execute while the check fails.
    caption : str, optional
        Shown above the table.

    Returns
    -------
    object
        HTML table (book and JupyterLab) with attributes ``agrees`` (list of bool, one per row)
        and ``all_agree``.
    """
    from . import compare

    header = ["Derived", "Compared with", "Entries", "Largest difference", "Agrees"]
    out, agrees = [], []
    for k, row in enumerate(rows):
        if len(row) not in (4, 5):
            raise ValueError(f"rows[{k}] must be (derived, reference, ours, theirs[, atol]), got {len(row)} items")
        derived, reference, ours, theirs = row[:4]
        if _is_symbolic(ours) or _is_symbolic(theirs):
            if len(row) == 5:
                raise ValueError(f"rows[{k}]: atol applies to numeric rows only")
            diff = compare.difference(sp.Matrix([ours]) if not isinstance(ours, sp.MatrixBase) else ours,
                                      sp.Matrix([theirs]) if not isinstance(theirs, sp.MatrixBase) else theirs)
            n = len(diff)
            bad = sum(1 for e in diff if e != 0)
            ok = bad == 0
            largest = "0 (exact)" if ok else f"{bad} entries non-zero"
        else:
            import numpy as np

            atol = float(row[4]) if len(row) == 5 else 1e-12
            a, b = np.asarray(ours, dtype=float), np.asarray(theirs, dtype=float)
            if a.shape != b.shape:
                raise ValueError(f"rows[{k}]: shapes differ, {a.shape} and {b.shape}")
            n = a.size
            err = float(np.max(np.abs(a - b))) if n else 0.0
            ok = err <= atol
            largest = quantity(err, digits=2) if err else "0"
        agrees.append(ok)
        out.append([derived, reference, str(n), largest, "yes" if ok else "**no**"])
        if strict and not ok:
            raise AssertionError(f"rows[{k}]: {derived} does not agree with {reference} ({largest})")
    html = _html_table(header, [[*r[:4], "✓ yes" if ok else "✗ no"] for r, ok in zip(out, agrees)],
                       caption, ["left", "left", "right", "right", "center"])
    result = _Html(html, _plain_table(header, out),
                   _markdown_table(header, out, caption, ["left", "left", "right", "right", "center"]))
    result.agrees, result.all_agree = agrees, all(agrees)
    return result


class _Source:
    def __init__(self, text, title, collapsed):
        self.text, self.title, self.collapsed = text, title, collapsed

    def _repr_markdown_(self):
        if self.collapsed:
            return None
        return f"```python\n{self.text}\n```"

    def _repr_html_(self):
        if not self.collapsed:
            return None
        from pygments import highlight
        from pygments.formatters import HtmlFormatter
        from pygments.lexers import PythonLexer

        code = highlight(self.text, PythonLexer(), HtmlFormatter(noclasses=True, nobackground=True))
        return (f"<details><summary>{_html.escape(self.title)}</summary>{code}</details>")

    def __repr__(self):
        return self.text


def source(func, *, lines=None, docstring=True, collapsed=False):
    """The source of ``func``, for a code cell that shows a derivation step's code.

    Parameters
    ----------
    func : function or class
        Anything :func:`inspect.getsource` accepts.
    lines : tuple of (str, str), optional
        ``(first, last)``: keep only the lines from the first one containing ``first`` to the
        first one after it containing ``last``, with ``...`` for what is left out. The ``def``
        line is always kept. Text, not line numbers, so that edits above do not shift it.
    docstring : bool, default True
        False leaves the docstring out.
    collapsed : bool, default False
        True renders a ``<details>`` block that the reader opens (long listings).

    Returns
    -------
    object
        Syntax-highlighted Markdown (a fenced ``python`` block), or HTML when collapsed; it
        renders the same in the book and in JupyterLab.
    """
    text = textwrap.dedent(inspect.getsource(func)).rstrip("\n")
    src = text.splitlines()
    if not docstring:
        doc = inspect.getdoc(func)
        if doc:
            joined = "\n".join(src)
            match = re.search(r'\n(\s*)(?:r|R)?("""|\'\'\')(.*?)\2[ \t]*\n', joined, flags=re.S)
            if match:
                joined = joined[: match.start()] + "\n" + joined[match.end():]
            src = joined.splitlines()
    if lines is not None:
        first, last = lines
        try:
            i = next(k for k, line in enumerate(src) if first in line)
            j = next(k for k in range(i, len(src)) if last in src[k])
        except StopIteration:
            raise ValueError(f"lines={lines!r}: text not found in the source of {func.__qualname__}") from None
        indent = re.match(r"\s*", src[i]).group(0)
        kept = [src[0]] if i > 0 else []
        if i > 1:
            kept.append(indent + "...")
        kept += src[i: j + 1]
        if j < len(src) - 1:
            kept.append(indent + "...")
        src = kept
    name = f"{func.__module__}.{func.__qualname__}"
    return _Source("\n".join(src), f"Source of {name} ({len(src)} lines)", collapsed)


def show(*objects):
    """Display several results from one cell, in order (``IPython.display.display`` of each)."""
    from IPython.display import display as _display

    for obj in objects:
        _display(obj)
