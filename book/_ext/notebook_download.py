# Sphinx extension: offer each chapter as an executed .ipynb in the page header's download menu.
"""Serve the notebooks that myst-nb executed during the build, with their outputs.

myst-nb writes every executed chapter to ``_build/jupyter_execute/<docname>.ipynb``. This
extension copies them to ``_sources/<docname>.ipynb`` of the HTML output and tells
sphinx-book-theme (through ``ipynb_source``) to list them in the download menu, for readers on
plain Jupyter or Colab.
"""

import shutil
from pathlib import Path


def _executed(app, docname):
    path = Path(app.outdir).parent / "jupyter_execute" / f"{docname}.ipynb"
    return path if path.exists() else None


def _page_context(app, pagename, templatename, context, doctree):
    if app.builder.format == "html" and _executed(app, pagename) is not None:
        context["ipynb_source"] = f"{pagename}.ipynb"


def _copy(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    for docname in app.env.found_docs:
        src = _executed(app, docname)
        if src is not None:
            dest = Path(app.outdir) / "_sources" / f"{docname}.ipynb"
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest)


def setup(app):
    app.connect("html-page-context", _page_context, priority=400)  # before sphinx-book-theme's 501
    app.connect("build-finished", _copy)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
