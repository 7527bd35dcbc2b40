# The student edition: the book and its notebooks with every exercise and no solution.
"""Build the student edition from the same chapters and the same execution cache.

``python -m tools.student`` (``make student``) writes

- ``_build/student/html/``: the HTML book with ``student_edition = True`` (see
  ``book/_ext/student_edition.py``, which removes every solution range after execution);
- ``_build/student/book.pdf``: the PDF of the same edition;
- ``_build/student/notebooks/<chapter>.ipynb``: each chapter as a notebook whose exercises are
  questions (the statement, a cell to answer in and, for auto-graded exercises, the public checks
  ``grader.check(...)``); the same files are the download of each HTML page.

Both Sphinx builds read ``_build/.jupyter_cache``, the cache of the instructor's book, so nothing
is executed when that book was built first. The build's working files (doctrees, myst-nb's
``jupyter_execute`` copies, which do hold the solutions) stay in ``_build/.student-work/``.
"""

import argparse
import re
import shutil
import sys
import time
from pathlib import Path

import jupytext
import nbformat

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / "_build"
OUT = BUILD / "student"
WORK = BUILD / ".student-work"
CACHE = BUILD / ".jupyter_cache"

EXERCISE = re.compile(r"^```\{exercise\}[^\n]*\n:label: ([\w-]+)", re.M)
SOLUTION_START = "```{solution-start}"
SOLUTION_END = "```{solution-end}"
#: A sentence or paragraph of the chapter that offers a solutions module for download.
DOWNLOAD = re.compile(r"\{download\}`[^`]*solutions(_\w+)?\.py[^`]*`")
ANSWER_PROMPT = "**Your answer.** Write your working and your answer here (double-click to edit)."


def chapters():
    """The chapters of ``_toc.yml`` that have exercises, as paths of their MyST sources."""
    toc = (ROOT / "_toc.yml").read_text(encoding="utf8")
    paths = [ROOT / f"{name}.md" for name in re.findall(r"file: (\S+)", toc)]
    return [p for p in paths if p.exists() and EXERCISE.search(p.read_text(encoding="utf8"))]


def read_chapter(path):
    """The chapter as jupytext parses it (the notebook JupyterLab shows)."""
    return jupytext.read(path, fmt="md:myst")


def cell_roles(nb):
    """Each cell's role: ``"exercise"``, ``"solution"`` (a cell of a solution range) or ``"text"``.

    Raises ValueError when a cell mixes an exercise or a solution boundary with anything else,
    since then a student notebook cannot drop the solution without the exercise.
    """
    roles, inside = [], False
    for i, cell in enumerate(nb.cells):
        src = cell.source.strip()
        starts, ends = src.count(SOLUTION_START), src.count(SOLUTION_END)
        is_exercise = cell.cell_type == "markdown" and src.startswith("```{exercise}")
        if is_exercise:
            if inside or starts or ends or not src.endswith("```") or src.count("```{") != 1:
                raise ValueError(f"cell {i}: the exercise statement shares its cell:\n{src[:300]}")
            roles.append("exercise")
            continue
        if starts:
            if inside or starts != 1 or not src.startswith(SOLUTION_START):
                raise ValueError(f"cell {i}: a solution-start that does not open its cell:\n{src[:300]}")
            inside = True
        if inside:
            roles.append("solution")
        else:
            roles.append("text")
        if ends:
            if not inside or ends != 1 or not src.endswith("```") or \
                    src.rstrip("`").rstrip().splitlines()[-1].strip() != SOLUTION_END:
                raise ValueError(f"cell {i}: a solution-end that does not close its cell:\n{src[-300:]}")
            inside = False
    if inside:
        raise ValueError("a solution-start without its solution-end")
    return roles


def exercise_label(cell):
    match = EXERCISE.search(cell.source)
    return match.group(1) if match else None


def drop_download_sentences(source):
    """Remove the paragraphs that offer a solutions module; the rest of the cell stays."""
    paragraphs = source.split("\n\n")
    kept = [p for p in paragraphs if not DOWNLOAD.search(p)]
    if len(kept) < len(paragraphs):
        kept.append("*This is the student edition: the solutions are not included.*")
    return "\n\n".join(kept)


def executed(path, nb):
    """``nb`` with the outputs of the execution cache, when the cache holds this chapter."""
    try:
        from jupyter_cache import get_cache
        from myst_nb.core.read import read_myst_markdown_notebook
    except ImportError:
        return nb
    if not CACHE.exists():
        return nb
    try:
        _, merged = get_cache(str(CACHE)).merge_match_into_notebook(
            read_myst_markdown_notebook(path.read_text(encoding="utf8")))
    except KeyError:
        return nb
    if len(merged.cells) != len(nb.cells):
        return nb
    return merged


def answer_cells():
    """The cells that follow an exercise that is not auto-graded: where to answer."""
    return [nbformat.v4.new_markdown_cell(ANSWER_PROMPT), nbformat.v4.new_code_cell("")]


def student_notebook(path, with_outputs=True):
    """The student notebook of one chapter, without any cell of a solution.

    Every exercise is followed by a Markdown cell and a code cell to answer in. (The chapters with
    auto-graded exercises go through ``tools.grading``, which puts the questions there.)
    """
    nb = read_chapter(path)
    roles = cell_roles(nb)
    if with_outputs:
        nb = executed(path, nb)
    cells = []
    for cell, role in zip(nb.cells, roles):
        if role == "solution":
            continue
        if cell.cell_type == "markdown" and DOWNLOAD.search(cell.source):
            cell.source = drop_download_sentences(cell.source)
        cells.append(cell)
        if role == "exercise":
            cells += answer_cells()
    nb.cells = cells
    nb.metadata.pop("jupytext", None)
    return nb


def build_book(builder, outdir):
    from jupyter_book.sphinx import build_sphinx

    return build_sphinx(
        ROOT, outdir, use_external_toc=True, noconfig=True, path_config=str(ROOT / "_config.yml"),
        confoverrides={"external_toc_path": "_toc.yml", "nitpicky": True, "student_edition": True,
                       "nb_execution_cache_path": str(CACHE), "latex_individualpages": False},
        doctreedir=WORK / ".doctrees", builder=builder, warningiserror=True, keep_going=True,
    )


def write_notebooks(dest):
    from tools import grading

    dest.mkdir(parents=True, exist_ok=True)
    for path in chapters():
        nb = grading.student_chapter(path) if grading.graded(path.stem) else student_notebook(path)
        nbformat.write(nb, dest / f"{path.stem}.ipynb")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-pdf", action="store_true", help="skip the PDF (faster)")
    parser.add_argument("--notebooks-only", action="store_true")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    if OUT.exists():
        shutil.rmtree(OUT)
    write_notebooks(OUT / "notebooks")
    if args.notebooks_only:
        return 0
    if not args.no_pdf:
        if build_book("latex", WORK / "latex"):
            return 1
        import subprocess

        subprocess.run(["make", "-C", str(WORK / "latex"), "all-pdf"], check=True,
                       stdout=subprocess.DEVNULL)
        shutil.copy2(WORK / "latex" / "book.pdf", OUT / "book.pdf")
    elif (WORK / "latex" / "book.pdf").exists():
        (WORK / "latex" / "book.pdf").unlink()  # an older PDF would be offered by the HTML
    if build_book("html", WORK / "html"):
        return 1
    shutil.copytree(WORK / "html", OUT / "html", ignore=shutil.ignore_patterns(".buildinfo"))
    sources = OUT / "html" / "_sources" / "book"
    sources.mkdir(parents=True, exist_ok=True)
    for nb in (OUT / "notebooks").glob("*.ipynb"):
        shutil.copy2(nb, sources / nb.name)  # the download menu's notebook is the student's
    print(f"student edition in {OUT.relative_to(ROOT)}/ ({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
