# Sphinx extension: the student edition, every exercise and no solution, from the same execution.
"""Remove the solutions from the book when the config value ``student_edition`` is true.

``make student`` (``tools/student.py``) builds the book with ``student_edition = True``. The
chapters are read and executed (or taken from the execution cache) exactly as for the
instructor's book, so the cache hits; then, before sphinx-exercise merges a ``solution-start`` …
``solution-end`` range into a folded solution, this transform deletes every node of the range:
the solution's text and the executed code cells between. (sphinx-exercise's own
``hide_solutions`` only drops the ``solution-start`` directive and crashes on the rest,
executablebooks/sphinx-exercise#89.)

A paragraph that offers a solutions module (``{download}`` of ``solutions*.py``) is replaced by a
sentence saying that this is the student edition. The HTML keeps no copy of the sources
(``_sources/*.md`` would hold the solutions); the download menu offers the student notebook.
"""

import re

from docutils import nodes
from sphinx import addnodes
from sphinx.transforms import SphinxTransform
from sphinx_exercise.nodes import solution_end_node, solution_start_node

#: A solutions module of book/ (book/solutions.py, book/solutions_frames.py, ...).
SOLUTIONS_MODULE = re.compile(r"(^|/)solutions(_\w+)?\.py$")
NOTICE = ("This is the student edition of the book: the exercises are here, their solutions are not. "
          "Each chapter's notebook, with a cell to answer each exercise in and the checks you can "
          "run, is in the download menu.")


class RemoveSolutions(SphinxTransform):
    """Delete every node from a ``solution-start`` to its ``solution-end``, both included."""

    default_priority = 5  # after sphinx-exercise's CheckGatedDirectives (1), before its merge (10)

    def apply(self, **kwargs):
        if not self.config.student_edition:
            return
        for start in list(self.document.findall(solution_start_node)):
            parent = start.parent
            if parent is None:
                continue
            i = parent.index(start)
            j = next((k for k in range(i, len(parent.children))
                      if isinstance(parent.children[k], solution_end_node)), None)
            if j is None:
                raise ValueError(f"{self.env.docname}: solution-start {start.get('label')!r} has no "
                                 "solution-end under the same parent")
            del parent.children[i:j + 1]
        for ref in list(self.document.findall(addnodes.download_reference)):
            if SOLUTIONS_MODULE.search(ref.get("reftarget", "")):
                paragraph = ref.parent
                while paragraph is not None and not isinstance(paragraph, nodes.paragraph):
                    paragraph = paragraph.parent
                notice = nodes.paragraph(text=NOTICE, classes=["student-edition-notice"])
                (paragraph or ref).replace_self(notice)


def _config_inited(app, config):
    if config.student_edition:
        config.html_copy_source = False  # _sources/book/*.md would carry the solutions
        config.html_show_sourcelink = False


def _page_context(app, pagename, templatename, context, doctree):
    """No "source" download (there is no copy of the sources); the notebook download stays."""
    if not app.config.student_edition:
        return
    for group in context.get("header_buttons", []):
        if group.get("label") == "download-buttons":
            group["buttons"] = [b for b in group["buttons"] if b.get("label") != "download-source-button"]


def setup(app):
    app.add_config_value("student_edition", False, "env", types=[bool])
    app.connect("config-inited", _config_inited)
    app.add_transform(RemoveSolutions)
    app.connect("html-page-context", _page_context, priority=503)  # after sphinx-book-theme's 501
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
