# Sphinx extension: offer each chapter as an executed .ipynb in the page header's download menu.
"""Serve every chapter as a notebook with its outputs, for readers on plain Jupyter or Colab.

The outputs come from the execution cache (``_build/.jupyter_cache``) that ``execute_notebooks:
cache`` maintains. (The copies myst-nb writes to ``_build/jupyter_execute`` lack outputs when a
chapter was served from the cache, so they are not used.) Each notebook goes to
``_sources/<docname>.ipynb`` of the HTML output, and sphinx-book-theme is told through
``ipynb_source`` to list it in the download menu.
"""

from pathlib import Path

import nbformat
from jupyter_cache import get_cache
from myst_nb.core.read import read_myst_markdown_notebook
from sphinx.util import logging

logger = logging.getLogger(__name__)


def _is_notebook(app, docname):
    path = Path(app.env.doc2path(docname))
    return path.suffix == ".md" and path.read_text(encoding="utf8").startswith("---\njupytext:")


def _page_context(app, pagename, templatename, context, doctree):
    if app.builder.format == "html" and pagename in app.env.found_docs and _is_notebook(app, pagename):
        context["ipynb_source"] = f"{pagename}.ipynb"


def _copy(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    if getattr(app.config, "student_edition", False):
        return  # the student edition's downloads are the student notebooks (tools/student.py)
    cache_path = app.config.nb_execution_cache_path or Path(app.outdir).parent / ".jupyter_cache"
    cache = get_cache(str(cache_path))
    for docname in sorted(app.env.found_docs):
        if not _is_notebook(app, docname):
            continue
        source = Path(app.env.doc2path(docname)).read_text(encoding="utf8")
        try:
            _, notebook = cache.merge_match_into_notebook(read_myst_markdown_notebook(source))
        except KeyError:
            logger.warning(f"no executed notebook in the cache for {docname}; download not written")
            continue
        dest = Path(app.outdir) / "_sources" / f"{docname}.ipynb"
        dest.parent.mkdir(parents=True, exist_ok=True)
        dest.write_text(nbformat.writes(notebook), encoding="utf8")


def setup(app):
    app.connect("html-page-context", _page_context, priority=400)  # before sphinx-book-theme's 501
    app.connect("build-finished", _copy)
    return {"version": "1.1", "parallel_read_safe": True, "parallel_write_safe": True}
