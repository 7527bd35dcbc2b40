"""Shared fixtures: a seeded random generator, the repository root and the built book."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def rng():
    return np.random.default_rng(20161127)


@pytest.fixture(scope="session")
def book_source(tmp_path_factory):
    """A scratch copy of the repository (without _build, .venv, .git) that the book is built from."""
    src = tmp_path_factory.mktemp("book") / "src"
    ignore = shutil.ignore_patterns("_build", ".venv", ".git", ".pytest_cache", ".hypothesis", "__pycache__")
    shutil.copytree(ROOT, src, ignore=ignore)
    return src


@pytest.fixture(scope="session")
def executed_chapters(book_source):
    """Every chapter executed once, two at a time, into the scratch copy's execution cache.

    Returns {"book/<stem>": {"status", "seconds", "error"}}. The book, the PDF and the chapter
    tests read these outputs (tools/execute_chapters.py), so no chapter runs twice in a session.
    """
    report = book_source / "_build" / "chapter-executions.json"
    subprocess.run(
        [sys.executable, str(book_source / "tools" / "execute_chapters.py"), str(book_source),
         "--jobs", "2", "--report", str(report)],
        capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(book_source)},
    )
    if not report.exists():
        pytest.fail("tools/execute_chapters.py wrote no report")
    records = json.loads(report.read_text())
    return {Path(p).relative_to(book_source).with_suffix("").as_posix(): r for p, r in records.items()}


@pytest.fixture(scope="session")
def built_book(book_source, executed_chapters):
    """The HTML book built from a scratch copy of the repository (as ``make book``): (process, html dir).

    Shared by the rendered-book and PDF tests (xdist group "book"); the chapters come from the
    execution cache that ``executed_chapters`` filled.
    """
    jb = Path(sys.executable).with_name("jupyter-book")
    if not jb.exists():
        pytest.skip("jupyter-book is not installed in this environment")
    proc = subprocess.run(
        [str(jb), "build", str(book_source), "-W", "-n", "--keep-going"],
        capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(book_source)},
    )
    return proc, book_source / "_build" / "html"


#: Debian's Chromium (no browser download); the rendered-book and JupyterLab tests drive it.
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"


def offline_context(pw, allowed):
    """Chromium at a 1280-px viewport with every request outside the URL prefixes ``allowed`` refused.

    Returns (browser, context, refused), ``refused`` collecting the URLs that were turned away.
    """
    browser = pw.chromium.launch(executable_path=CHROMIUM, args=[
        "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
        "--disable-sync", "--no-first-run", "--disable-quic",
    ])
    context = browser.new_context(viewport={"width": 1280, "height": 900})
    refused = []

    def route(r):
        if r.request.url.startswith(allowed):
            r.continue_()
        else:
            refused.append(r.request.url)
            r.abort()

    context.route("**/*", route)
    return browser, context, refused


def pytest_collection_modifyitems(config, items):
    """Put each test marked ``xdist_group(name)`` in its group under ``--dist loadgroup``.

    pytest-xdist 3.8 marks the group by setting ``item._nodeid``, which pytest 9 no longer reads
    (a node id is ``str(item._id)``): every group was then spread over both workers, and each
    worker executed every chapter and built the book for itself. Same suffix, set where pytest 9
    reads it; a no-op once xdist sets it itself.
    """
    if not getattr(config.option, "loadgroup", False):
        return
    from _pytest.nodeid import coerce_node_id

    for item in items:
        names = sorted({str(m.args[0] if m.args else m.kwargs.get("name", "default"))
                        for m in item.iter_markers("xdist_group")})
        if names and "@" not in item.nodeid.rsplit("]", 1)[-1]:
            item._id = coerce_node_id(f"{item.nodeid}@{'_'.join(names)}")
