"""Every chapter in the table of contents executes without error, and the book builds warning-free."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from .conftest import ROOT

jupytext = pytest.importorskip("jupytext")
nbclient = pytest.importorskip("nbclient")
yaml = pytest.importorskip("yaml")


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
@pytest.mark.parametrize("path", notebook_chapters(), ids=lambda p: p.stem)
def test_chapter_executes(path):
    nb = jupytext.read(path)
    client = nbclient.NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
    )
    client.execute()  # raises CellExecutionError on the first failing cell
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.output_type == "error"]
    assert not errors


@pytest.mark.chapters
@pytest.mark.xdist_group("book")
def test_book_builds_without_warnings(tmp_path):
    """The same command as `make book`, into a scratch directory: any warning fails."""
    jb = Path(sys.executable).with_name("jupyter-book")
    if not jb.exists():
        pytest.skip("jupyter-book is not installed in this environment")
    src = tmp_path / "src"
    ignore = shutil.ignore_patterns("_build", ".venv", ".git", ".pytest_cache", ".hypothesis", "__pycache__")
    shutil.copytree(ROOT, src, ignore=ignore)
    proc = subprocess.run(
        [str(jb), "build", str(src), "-W", "-n", "--keep-going"],
        capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(src)},
    )
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    assert (src / "_build" / "html" / "book" / "frames.html").exists()
