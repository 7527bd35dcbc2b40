# Sphinx extension: the book's version (pyproject.toml's) on the home page and the PDF's title page.
"""One version for quadlib and the book: ``[project] version`` of pyproject.toml.

It becomes Sphinx's ``version`` and ``release`` (the PDF's title page prints "Release ..."), and
a line under the home page's title says which version (and, in ``make student``, which edition)
the reader has; CHANGELOG.md in the repository lists what changed for readers.
"""

import tomllib
from pathlib import Path

from docutils import nodes

PYPROJECT = Path(__file__).resolve().parents[2] / "pyproject.toml"


def book_version():
    return tomllib.loads(PYPROJECT.read_text(encoding="utf8"))["project"]["version"]


def _config_inited(app, config):
    config.version = config.release = book_version()


def _doctree_read(app, doctree):
    if app.env.docname != app.config.root_doc:
        return
    title = next(iter(doctree.findall(nodes.title)), None)
    if title is None:
        return
    edition = "student edition (exercises without solutions)" if getattr(
        app.config, "student_edition", False) else "instructor's edition (with solutions)"
    line = nodes.paragraph(text=f"Version {book_version()}, {edition}.", classes=["book-version"])
    section = title.parent
    section.insert(section.index(title) + 1, line)


def setup(app):
    app.connect("config-inited", _config_inited)
    app.connect("doctree-read", _doctree_read)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
