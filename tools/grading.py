# Auto-graded exercises with Otter-Grader: master notebooks, autograders, local grading.
"""The chapters' exercises as Otter-Grader questions.

``grading/<chapter>.py`` lists a chapter's questions (``QUESTIONS``): an auto-graded
:class:`Question` names the function a student writes, its instructor's solution, the public
checks the student runs with ``grader.check(name)`` and the hidden tests of the autograder;
a :class:`Manual` question (a paper exercise) is graded by hand. From them and the chapter,
:func:`master_notebook` writes an Otter Assign master notebook (format v1), and ``otter assign``
makes of it the student notebook (the chapter without solutions, a cell to answer each exercise,
the public checks) and a Gradescope autograder zip.

Command line (``make autograder``, ``make grade``)::

    python -m tools.grading autograder [CHAPTER ...]   # _build/autograder/<chapter>-autograder.zip
    python -m tools.grading grade path/to/<chapter>.ipynb  # _build/grades/<chapter>/results.json

Grading is Otter's non-containerised ``otter run``: the submission is executed in a temporary
folder with this Python (no Docker), then the tests run on what it defined.
"""

import argparse
import contextlib
import io
import importlib
import json
import re
import shutil
import sys
import tempfile
import textwrap
from dataclasses import dataclass, field
from pathlib import Path

import nbformat

from tools import student

ROOT = student.ROOT
AUTOGRADER = ROOT / "_build" / "autograder"
GRADES = ROOT / "_build" / "grades"
ANSWER_HINT = "# Your answer: complete the function below, then run this cell and the check after it."


@dataclass(frozen=True)
class Question:
    """An auto-graded exercise: the student writes ``func`` in the answer cell.

    ``stub`` is the answer cell the student gets (imports, the ``def`` line and docstring);
    ``solution`` is the function body of the instructor's answer (indented by four spaces when
    inserted). ``public`` and ``hidden`` are lists of test code (plain Python with ``assert``);
    a public check tests a property (shape, sign, unit, a law), never shows the answer.
    ``wrong`` is a body that is plausible and wrong (for the grading tests).
    """

    label: str
    points: int
    stub: str
    solution: str
    public: list = field(default_factory=list)
    hidden: list = field(default_factory=list)
    wrong: str = "return None"

    @property
    def name(self):
        return self.label.replace("-", "_")

    @property
    def func(self):
        return re.search(r"^def (\w+)\(", textwrap.dedent(self.stub), re.M).group(1)

    def answer_cell(self, body):
        stub = textwrap.dedent(self.stub).strip("\n")
        return f"{stub}\n{textwrap.indent(textwrap.dedent(body).strip(), '    ')}\n"


@dataclass(frozen=True)
class Manual:
    """A paper exercise, graded by hand (Gradescope's manual grading, or on paper)."""

    label: str
    points: int

    @property
    def name(self):
        return self.label.replace("-", "_")


def questions(chapter):
    """The questions of a chapter, ``{label: Question or Manual}``; empty if it has none yet."""
    try:
        module = importlib.import_module(f"grading.{chapter}")
    except ModuleNotFoundError:
        return {}
    return {q.label: q for q in module.QUESTIONS}


def graded(chapter):
    return bool(questions(chapter))


def _raw(text):
    return nbformat.v4.new_raw_cell(text)


def _test_cell(code, hidden):
    code = textwrap.dedent(code).strip()
    if hidden:
        code = '""" # BEGIN TEST CONFIG\nhidden: true\n""" # END TEST CONFIG\n' + code
    return nbformat.v4.new_code_cell(code)


def master_cells(q):
    """The Otter Assign v1 cells of one question."""
    if isinstance(q, Manual):
        return [_raw(f"# BEGIN QUESTION\nname: {q.name}\npoints: {q.points}\nmanual: true"),
                _raw("# BEGIN SOLUTION"),
                nbformat.v4.new_markdown_cell("*The worked solution is in the instructor's book, "
                                              "below this exercise.*"),
                _raw("# END SOLUTION"), _raw("# END QUESTION")]
    body = "# BEGIN SOLUTION\n" + textwrap.dedent(q.solution).strip() + "\n# END SOLUTION"
    cells = [_raw(f"# BEGIN QUESTION\nname: {q.name}\npoints: {q.points}\nall_or_nothing: true"),
             _raw("# BEGIN SOLUTION"),
             nbformat.v4.new_code_cell(ANSWER_HINT + "\n" + q.answer_cell(body)),
             _raw("# END SOLUTION"),
             _raw("# BEGIN TESTS")]
    cells += [_test_cell(c, False) for c in q.public] + [_test_cell(c, True) for c in q.hidden]
    return cells + [_raw("# END TESTS"), _raw("# END QUESTION")]


def config_cell(chapter):
    return _raw(textwrap.dedent(f"""\
        # ASSIGNMENT CONFIG
        name: {chapter}
        requirements: requirements.txt
        overwrite_requirements: true
        run_tests: false
        init_cell: true
        check_all_cell: false
        export_cell: false
        solutions_pdf: false
        generate:
          show_stdout: false
          show_hidden: false
        autograder_files:
          - quadlib
        tests:
          files: false
        """))


def master_notebook(path):
    """The Otter Assign master notebook of a chapter: the chapter without solutions, questions after
    each exercise."""
    qs = questions(path.stem)
    nb = student.student_notebook(path, with_outputs=False)
    cells = [config_cell(path.stem)]
    skip = 0
    for cell in nb.cells:
        if skip:  # the free answer cells student_notebook put after an exercise
            skip -= 1
            continue
        cells.append(cell)
        label = student.exercise_label(cell) if cell.cell_type == "markdown" else None
        if label and label in qs:
            cells += master_cells(qs[label])
            skip = 2
    nb.cells = cells
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3 (ipykernel)", "language": "python"}
    return nb


def _requirements():
    """The autograder's pip requirements: quadlib's run-time dependencies, pinned as in the lock."""
    pins = dict(line.split("==") for line in (ROOT / "requirements.lock").read_text().split()
                if "==" in line)
    names = ["numpy", "scipy", "control", "otter-grader"]
    return "".join(f"{n}=={pins[n]}\n" for n in names if n in pins)


def assign(chapter, dest=AUTOGRADER):
    """Run ``otter assign`` on a chapter: the autograder zip, the student and the solution notebooks."""
    path = ROOT / "book" / f"{chapter}.md"
    src = dest / "src" / chapter
    if src.exists():
        shutil.rmtree(src)
    src.mkdir(parents=True)
    nbformat.write(master_notebook(path), src / f"{chapter}.ipynb")
    (src / "requirements.txt").write_text(_requirements())
    shutil.copytree(ROOT / "quadlib", src / "quadlib", ignore=shutil.ignore_patterns("__pycache__"))
    out = dest / "dist" / chapter
    if out.exists():
        shutil.rmtree(out)
    from otter.assign import main as otter_assign  # noqa: PLC0415 (slow to import)

    with contextlib.chdir(src), contextlib.redirect_stdout(io.StringIO()):
        otter_assign(str(src / f"{chapter}.ipynb"), str(out), no_pdfs=True, no_run_tests=True)
    zips = sorted((out / "autograder").glob(f"{chapter}-autograder_*.zip"))
    shutil.copy2(zips[-1], dest / f"{chapter}-autograder.zip")
    (dest / "solutions").mkdir(exist_ok=True)
    shutil.copy2(out / "autograder" / f"{chapter}.ipynb", dest / "solutions" / f"{chapter}.ipynb")
    (dest / "student").mkdir(exist_ok=True)
    shutil.copy2(out / "student" / f"{chapter}.ipynb", dest / "student" / f"{chapter}.ipynb")
    return dest / f"{chapter}-autograder.zip"


def student_chapter(path):
    """The student notebook of a graded chapter, as ``otter assign`` writes it."""
    dest = Path(tempfile.mkdtemp(prefix="assign-"))
    try:
        assign(path.stem, dest)
        return nbformat.read(dest / "student" / f"{path.stem}.ipynb", as_version=4)
    finally:
        shutil.rmtree(dest, ignore_errors=True)


def grade(submission, autograder=None, output_dir=None):
    """Grade one notebook with ``otter run`` (no container); returns ``{question: (score, max)}``."""
    submission = Path(submission).resolve()
    chapter = submission.stem
    autograder = Path(autograder or AUTOGRADER / f"{chapter}-autograder.zip")
    if not autograder.exists():
        raise FileNotFoundError(f"{autograder} is missing: run `make autograder` first")
    output_dir = Path(output_dir or GRADES / chapter)
    output_dir.mkdir(parents=True, exist_ok=True)
    from otter.run import main as otter_run  # noqa: PLC0415 (imports nbconvert, slow)

    otter_run(str(submission), autograder=str(autograder), output_dir=str(output_dir), no_logo=True)
    results = json.loads((output_dir / "results.json").read_text())
    scores = {t["name"]: (t["score"], t["max_score"]) for t in results["tests"] if "max_score" in t}
    return scores


def main(argv=None):
    parser = argparse.ArgumentParser(description="Otter-Grader autograders and local grading")
    sub = parser.add_subparsers(dest="command", required=True)
    ag = sub.add_parser("autograder", help="write _build/autograder/<chapter>-autograder.zip")
    ag.add_argument("chapters", nargs="*")
    gr = sub.add_parser("grade", help="grade a submission locally, without Docker")
    gr.add_argument("submission")
    gr.add_argument("--autograder")
    args = parser.parse_args(argv)
    if args.command == "autograder":
        names = args.chapters or [p.stem for p in student.chapters() if graded(p.stem)]
        for name in names:
            print(f"{name}: {assign(name).relative_to(ROOT)}")
        print(f"instructor's notebooks in {(AUTOGRADER / 'solutions').relative_to(ROOT)}/")
        return 0
    scores = grade(args.submission, args.autograder)
    for name, (score, most) in scores.items():
        print(f"{name}: {score:g} / {most:g}")
    total, most = sum(s for s, _ in scores.values()), sum(m for _, m in scores.values())
    print(f"score: {total:g} / {most:g}")
    print(f"results.json in {(GRADES / Path(args.submission).stem).relative_to(ROOT)}/")
    return 0


if __name__ == "__main__":
    # run main() of the module the question files import (tools.grading), not of a second copy
    # named __main__, whose Manual and Question classes would not be theirs
    from tools.grading import main as _main

    sys.exit(_main())
