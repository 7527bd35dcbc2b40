# Sphinx extension: the PDF edition (make pdf) reads like the HTML book, and the HTML offers the PDF.
"""What the LaTeX/PDF edition needs beyond sphinx-jupyterbook-latex, and the link back from HTML.

- Exercises are numbered by chapter, Exercise 2.3, as in the HTML, and references to them resolve.
  With parts, sphinx-jupyterbook-latex numbers figures with ``numfig_secnum_depth = 2`` (so that
  LaTeX's figure counter restarts with each chapter), which gives exercises chapter.section.k
  numbers; and sphinx-exercise writes ``\\label{exercise:<label>}`` while ``{ref}`` points at
  ``<docname>:<label>``. Both are repaired in the ``.tex`` file.
- Parts that the table of contents leaves unnumbered (the back matter) have unnumbered chapters.
- A SymPy result printed by a code cell is shrunk to the line width when it is wider.
- An animation cannot play on paper: its output becomes a still (a frame of the film, taken from
  the executed notebook in the execution cache) and a sentence saying where the live version is.
- Each HTML page's download menu offers the book's PDF ("Whole book (PDF)", instead of the theme's
  print-this-page ".pdf") when ``_build/latex/book.pdf`` exists at HTML build time; the file is
  copied next to the HTML as ``book.pdf``. Without it, the print entry reads "This page (print)".
"""

import base64
import re
import shutil
from pathlib import Path

from docutils import nodes
from sphinx.builders.latex import LaTeXBuilder
from sphinx.transforms.post_transforms import SphinxPostTransform
from sphinx.util import logging

logger = logging.getLogger(__name__)

PDF_NAME = "book.pdf"
FRAME = re.compile(r'frames\[(\d+)\] = "data:image/png;base64,([A-Za-z0-9+/=\\\n]+)"')


def _cached_notebook(app, docname):
    from jupyter_cache import get_cache
    from myst_nb.core.read import read_myst_markdown_notebook

    path = Path(app.env.doc2path(docname))
    source = path.read_text(encoding="utf8")
    if not source.startswith("---\njupytext:"):
        return None
    cache_path = app.config.nb_execution_cache_path or Path(app.outdir).parent / ".jupyter_cache"
    try:
        return get_cache(str(cache_path)).merge_match_into_notebook(read_myst_markdown_notebook(source))[1]
    except KeyError:
        return None


class FitOutputMath(SphinxPostTransform):
    """In the LaTeX build, shrink a SymPy result wider than the text block to the block's width.

    The chapters' own equations are broken over lines by hand; results printed by a code cell
    (``text/latex`` outputs) cannot be, so they are set in a box of at most the line width.
    """

    default_priority = 198
    builders = ("latex",)

    def run(self, **kwargs):
        for node in list(self.document.findall(nodes.math_block)):
            text = node.astext().strip()
            if "text_latex" not in node.get("classes", []) or "\n\n" in text or r"\begin{align" in text:
                continue
            if node.get("label"):  # an equation adopted from an output (display.equation): paper_eqno tags it
                continue
            latex = rf"\par\noindent\adjustbox{{max width=\linewidth, center}}{{$\displaystyle {text}$}}\par" + "\n"
            node.replace_self(nodes.raw("", latex, format="latex"))


class AnimationStill(SphinxPostTransform):
    """In the LaTeX build, replace an embedded matplotlib animation by one of its frames."""

    default_priority = 199
    builders = ("latex",)

    def run(self, **kwargs):
        app = self.app
        notebooks = {}
        for cell in list(self.document.findall(nodes.container)):
            if cell.get("nb_element") != "cell_code" or "cell_index" not in cell:
                continue
            texts = [n.astext() for n in cell.findall(nodes.literal_block)]
            if "<IPython.core.display.HTML object>" not in texts:
                continue
            docname = self._docname(cell)
            if docname not in notebooks:
                notebooks[docname] = _cached_notebook(app, docname) if docname else None
            nb = notebooks[docname]
            if nb is None:
                continue
            html = "".join(
                "".join(o.get("data", {}).get("text/html", ""))
                for o in nb.cells[cell["cell_index"]].get("outputs", [])
            )
            frames = FRAME.findall(html)
            if not frames:
                continue
            k, data = frames[len(frames) // 2]
            name = f"still-{docname.replace('/', '-')}-{cell['cell_index']}.png"
            Path(app.outdir).mkdir(parents=True, exist_ok=True)
            (Path(app.outdir) / name).write_bytes(base64.b64decode(data.replace("\\\n", "").replace("\n", "")))
            for out in list(cell.findall(nodes.container)):
                if out.get("nb_element") == "cell_code_output":
                    image = nodes.image(uri=name, candidates={"*": name}, width="70%")
                    note = nodes.paragraph(text=(
                        f"A still of the animation: frame {int(k) + 1} of {len(frames)}. The film plays in the "
                        "HTML edition of the book and in the chapter's notebook (make lab)."
                    ))
                    out.replace_self([nodes.figure("", image), note])
                    break

    def _docname(self, node):
        """The document a node was read from (the assembled LaTeX tree mixes all of them)."""
        while node is not None:
            if node.source:
                return self.env.path2doc(node.source)
            node = node.parent
        return None


EXERCISE_START = re.compile(
    r"\\phantomsection \\label\{exercise:([\w-]+)\}(\s*\\begin\{sphinxadmonition\}\{note\}\{Exercise )([\d.]+)"
)


def _exercise_labels(app, exception):
    """Number exercises by chapter and add the ``<docname>:<label>`` labels that ``{ref}`` uses."""
    if exception is not None or not isinstance(app.builder, LaTeXBuilder):
        return
    labels = app.env.get_domain("std").labels
    for tex in Path(app.outdir).glob("*.tex"):
        text = tex.read_text(encoding="utf8")
        renumber, counts = {}, {}
        for match in EXERCISE_START.finditer(text):
            old = match.group(3)
            chapter = old.split(".")[0]
            counts[chapter] = counts.get(chapter, 0) + 1
            renumber[old] = f"{chapter}.{counts[chapter]}"

        def start(match):
            label, gap, old = match.groups()
            new = renumber[old]
            docname = labels.get(label, (None,))[0]
            extra = ""
            if docname is not None:
                current = rf"\expandafter\def\csname @currentlabel\endcsname{{{new}}}"
                extra = rf"{{{current}\label{{\detokenize{{{docname}:{label}}}}}}}"
            return rf"\phantomsection \label{{exercise:{label}}}{extra}{gap}{new}"

        text = EXERCISE_START.sub(start, text)
        text = re.sub(r"(Solution to Exercise )([\d.]+)", lambda m: m.group(1) + renumber.get(m.group(2), m.group(2)), text)
        text = _unnumbered_parts(app, text)
        tex.write_text(text, encoding="utf8")


def _unnumbered_parts(app, text):
    """Chapters of a part that _toc.yml leaves unnumbered (the back matter) are unnumbered in print."""
    sitemap = getattr(app.config, "external_site_map", None)
    if sitemap is None:
        return text
    for part in sitemap.root.subtrees:
        if part.caption and not part.numbered:
            text = text.replace(
                rf"\part{{{part.caption}}}",
                rf"\part{{{part.caption}}}\setcounter{{secnumdepth}}{{-1}}",
            )
    return text


def _pdf_source(app):
    return Path(app.outdir).parent / "latex" / PDF_NAME


#: The menu entries, named for what they give (the theme's own ".pdf" is the browser's print dialog).
BOOK_PDF_TEXT = "Whole book (PDF)"
PRINT_TEXT = "This page (print)"


def _download_menu(app, pagename, templatename, context, doctree):
    """One PDF entry in the download menu: the book's PDF when it exists, else printing the page.

    sphinx-book-theme's entry ".pdf" opens the print dialog; next to the book's PDF a reader saw
    two PDFs (".pdf" and "book.pdf") with no way to tell them apart.
    """
    if app.builder.format != "html":
        return
    have_book = _pdf_source(app).exists()
    for group in context.get("header_buttons", []):
        if group.get("label") != "download-buttons":
            continue
        buttons = group["buttons"]
        for button in list(buttons):
            if button.get("label") == "download-pdf-button":
                if have_book:
                    buttons.remove(button)
                else:
                    button["text"] = PRINT_TEXT
        if have_book:
            buttons.append({
                "type": "link",
                "url": context["pathto"](PDF_NAME, 1),
                "text": BOOK_PDF_TEXT,
                "tooltip": "Download the whole book as PDF",
                "icon": "fas fa-book",
                "label": "download-book-pdf-button",
            })


def _copy_pdf(app, exception):
    if exception is None and app.builder.format == "html" and _pdf_source(app).exists():
        shutil.copy2(_pdf_source(app), Path(app.outdir) / PDF_NAME)


def _outdated(app, env, added, changed, removed):
    """Rewrite every page when the PDF appears or disappears, so that every menu agrees."""
    present = app.builder.format == "html" and _pdf_source(app).exists()
    if getattr(env, "pdf_edition_present", None) == present or app.builder.format != "html":
        return []
    env.pdf_edition_present = present
    return sorted(env.found_docs)


def setup(app):
    app.add_post_transform(FitOutputMath)
    app.add_post_transform(AnimationStill)
    app.connect("build-finished", _exercise_labels)
    app.connect("html-page-context", _download_menu, priority=502)  # after sphinx-book-theme's 501
    app.connect("build-finished", _copy_pdf)
    app.connect("env-get-outdated", _outdated)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True, "env_version": 1}
