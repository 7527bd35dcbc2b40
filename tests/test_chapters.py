"""Every chapter in the table of contents executes without error.

The chapters are executed once per session, two at a time, into the execution cache of the
scratch copy the book is built from (the ``executed_chapters`` fixture, tools/execute_chapters.py);
these tests read that execution, and the HTML and PDF builds reuse it.
"""

import pytest

from .conftest import ROOT

import jupytext  # the book extra is required for the tests: a broken install fails, not skips
import yaml
from jupyter_cache import get_cache


def toc_files():
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    files = [toc["root"]]
    for part in toc.get("parts", []):
        files += [c["file"] for c in part["chapters"]]
    return files


def notebook_chapters():
    out = []
    for f in toc_files():
        path = ROOT / f"{f}.md"
        if path.read_text().startswith("---\njupytext:"):
            out.append(path)
    return out


def test_every_toc_entry_exists():
    for f in toc_files():
        assert (ROOT / f"{f}.md").exists(), f


@pytest.mark.chapters
@pytest.mark.xdist_group("book")
@pytest.mark.parametrize("path", notebook_chapters(), ids=lambda p: p.stem)
def test_chapter_executes(path, executed_chapters, book_source):
    key = path.relative_to(ROOT).with_suffix("").as_posix()
    record = executed_chapters.get(key)
    assert record is not None, f"{key} was not executed"
    assert record["status"] != "failed", f"{key} raised:\n{record['error'][-4000:]}"
    cache = get_cache(str(book_source / "_build" / ".jupyter_cache"))
    nb = cache.get_cache_bundle(cache.match_cache_notebook(jupytext.read(book_source / f"{key}.md")).pk).nb
    code = [c for c in nb.cells if c.cell_type == "code"]
    errors = [o for c in code for o in c.get("outputs", []) if o.output_type == "error"]
    assert not errors
    assert all(c.get("execution_count") for c in code), f"{key}: a code cell was not executed"


def test_execution_cache_key_is_the_books():
    """tools/execute_chapters.py stores chapters under the key myst-nb looks up in the build.

    jupyter-cache hashes the code cells and the kernelspec; jupytext's reader (the tool's) and
    myst-nb's reader (the build's) must give the same hash, or the build would execute every
    chapter a second time.
    """
    from jupyter_cache.cache.main import JupyterCacheBase
    from myst_nb.core.read import read_myst_markdown_notebook
    from myst_parser.config.main import MdParserConfig

    def hash_nb(nb):
        return JupyterCacheBase("unused").create_hashed_notebook(nb)[1]

    config = MdParserConfig(enable_extensions=set(yaml.safe_load((ROOT / "_config.yml").read_text())
                                                  ["parse"]["myst_enable_extensions"]))
    for path in notebook_chapters():
        ours = jupytext.read(path)
        books = read_myst_markdown_notebook(path.read_text(), config, path=path)
        assert sum(c.cell_type == "code" for c in ours.cells) == sum(c.cell_type == "code" for c in books.cells)
        assert hash_nb(ours) == hash_nb(books), path.name
