"""The chapters in JupyterLab open unmodified and with their solutions folded (issue 20).

``make lab`` serves the chapters through ``lab/jupyter_server_config.py``'s contents manager.
Checked here, first without a browser on every chapter, then in JupyterLab in Chromium on one:

* every code cell of a solution, as the test finds the solutions in the file itself (the text
  between ``{solution-start}`` and ``{solution-end}``), is served folded, input and output, and
  no other cell is (Markdown cells are not folded: JupyterLab does not render a folded one);
* a chapter opened and saved through that contents manager keeps its bytes;
* in JupyterLab the chapter's tab carries no unsaved-changes mark after opening and after the
  kernel has started, the folded inputs and outputs are placeholders, and no solution code shows
  in an editor.
"""

import re
import runpy
import shutil

import jupytext
import pytest

from .conftest import ROOT
from .test_chapters import notebook_chapters
from .test_jupytext_roundtrip import lab_save
from .test_lab import _open, lab  # noqa: F401 (the JupyterLab server fixture)

pytestmark = [pytest.mark.chapters, pytest.mark.xdist_group("lab")]

CONFIG = ROOT / "lab" / "jupyter_server_config.py"
CHAPTER = "book/frames"  # the shortest chapter with exercises


class _Config:
    """Stands in for traitlets' get_config() when the config file is run as a module."""

    def __getattr__(self, name):
        obj = type(name, (), {})()
        setattr(self, name, obj)
        return obj


def served():
    return runpy.run_path(str(CONFIG), init_globals={"get_config": _Config})


def solution_text(path):
    """The solutions of a chapter as the file has them: everything between the two fences."""
    text = path.read_text()
    return re.findall(r"```\{solution-start\}[^\n]*\n(?:[^\n]*\n)*?```\n(.*?)\n```\{solution-end\}", text, re.S)


def folded(cells):
    return [c for c in cells if c["metadata"].get("jupyter", {}).get("source_hidden")]


def served_cells(path):
    cells = [dict(c, metadata=dict(c["metadata"])) for c in jupytext.read(path).cells]
    served()["fold_solutions"](cells)
    return cells


@pytest.mark.parametrize("path", notebook_chapters(), ids=lambda p: p.stem)
def test_the_code_of_every_solution_and_nothing_else_is_served_folded(path):
    solutions = solution_text(path)
    in_solutions = [m.group(1).strip() for body in solutions
                    for m in re.finditer(r"```\{code-cell\}[^\n]*\n(?:---\n.*?---\n|(?::[^\n]*\n)+\n)?(.*?)\n```", body, re.S)]
    hidden = folded(served_cells(path))
    assert [c["source"].strip() for c in hidden] == in_solutions
    assert all(c["cell_type"] == "code" and c["metadata"]["jupyter"]["outputs_hidden"] for c in hidden)


def test_a_chapter_saved_through_the_lab_contents_manager_keeps_its_bytes(tmp_path, monkeypatch):
    """Open and save as Lab does, with the contents manager of lab/jupyter_server_config.py."""
    import tests.test_jupytext_roundtrip as roundtrip

    monkeypatch.setattr(roundtrip, "TextFileContentsManager", served()["ChapterContentsManager"])
    (tmp_path / "book").mkdir()
    path = ROOT / f"{CHAPTER}.md"
    for f in (path, ROOT / "book" / "jupytext.toml"):
        shutil.copy(f, tmp_path / "book" / f.name)
    model = served()["ChapterContentsManager"](root_dir=str(tmp_path / "book")).get(path.name)
    assert folded(model["content"]["cells"]), "nothing folded: the save would not test the filter"
    assert model["content"]["metadata"]["language_info"]["name"] == "python"
    lab_save(tmp_path / "book", path.name)
    assert (tmp_path / "book" / path.name).read_text() == path.read_text()


_STATE = """() => {
  const visible = e => e && e.offsetParent !== null;
  return {
    dirty: document.querySelectorAll('.lm-TabBar-tab.jp-mod-dirty').length,
    inputs: document.querySelectorAll('.jp-NotebookPanel .jp-InputPlaceholder').length,
    outputs: document.querySelectorAll('.jp-NotebookPanel .jp-OutputPlaceholder').length,
    code: Array.from(document.querySelectorAll('.jp-NotebookPanel .jp-CodeCell .jp-InputArea-editor'))
      .filter(visible).map(e => e.textContent),
  };
}"""


def test_a_chapter_opens_unmodified_with_its_solutions_folded(lab):  # noqa: F811
    base, context, outside = lab
    n_folded = len(folded(served_cells(ROOT / f"{CHAPTER}.md")))
    assert n_folded
    page = _open(context, base, CHAPTER)
    try:
        opened = page.evaluate(_STATE)
        page.wait_for_selector(".jp-Notebook-ExecutionIndicator[data-status='idle']", state="attached", timeout=120000)
        page.wait_for_timeout(2000)  # the kernel's language_info and kernelspec have arrived
        started = page.evaluate(_STATE)
    finally:
        page.close()
    assert opened["dirty"] == 0, "the chapter is marked modified as soon as it opens"
    assert started["dirty"] == 0, "the chapter is marked modified once its kernel has started"
    assert started["inputs"] == n_folded and started["outputs"] == n_folded, started
    shown = [t for t in started["code"] if "solutions." in t]
    assert not shown, f"solution code shown in an editor: {shown[:2]}"
    assert not outside
