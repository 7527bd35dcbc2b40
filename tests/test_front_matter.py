"""The front door stays true to the book: the home page, the instructor page and CITATION.cff.

These pages describe chapters that others keep editing, so the descriptions are checked against the
sources: every exercise of a chapter is in the instructor's table (and nothing else is), every
numbered chapter is on a reading path of the home page and in the instructor's map, and the
citation file agrees with the package metadata. Links to sections are checked by the rendered-book
test (a missing anchor fails it).
"""

import re
import tomllib

import pytest

from .conftest import ROOT

yaml = pytest.importorskip("yaml")

EXERCISE = re.compile(r"^```\{exercise\}[ \t]*([^\n]*)\n:label: ([\w-]+)", flags=re.M)


def numbered_chapters():
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    return [c["file"].removeprefix("book/") for part in toc["parts"] if part.get("numbered") for c in part["chapters"]]


def test_instructor_table_lists_every_exercise_once():
    in_chapters = []
    for name in numbered_chapters():
        text = (ROOT / "book" / f"{name}.md").read_text()
        in_chapters += [(name, title.strip()) for title, _label in EXERCISE.findall(text)]
    assert in_chapters, "no exercises found: has the exercise syntax changed?"
    page = (ROOT / "book" / "instructors.md").read_text()
    rows = page.split("| exercise |", 1)[1]
    # rows link the exercise's chapter by its title: [title](chapter.md), readable in JupyterLab too
    table = [(name, title) for title, name in re.findall(r"^\| \[([^\]]+)\]\(([\w_]+)\.md\) \|", rows, flags=re.M)]
    missing = sorted(set(in_chapters) - set(table))
    unknown = sorted(set(table) - set(in_chapters))
    assert not missing, f"exercises not in the instructor's table: {missing}"
    assert not unknown, f"the instructor's table lists exercises the chapters do not have: {unknown}"
    assert len(table) == len(set(table)), "an exercise is listed twice"
    assert table == in_chapters, "the instructor's table is not in the book's order"


def test_every_chapter_is_on_a_reading_path_and_in_the_instructor_map():
    intro = (ROOT / "book" / "intro.md").read_text()
    paths = re.split(r"## \w+ ways through the book", intro, maxsplit=1)[1].split("\n## ", 1)[0]
    linked = set(re.findall(r"\]\(([\w_]+)\.md[#)]", paths))
    whole = paths.split("**The whole book, in order**", 1)[1].split("\n\n", 1)[0]
    in_order = [n for n in re.findall(r"\]\(([\w_]+)\.md\)", whole)]
    assert in_order == numbered_chapters(), "the whole-book path does not list the chapters in the book's order"
    instructors = (ROOT / "book" / "instructors.md").read_text()
    chapter_map = instructors.split("| exercise |", 1)[0]  # the exercise table below links chapters too
    mapped = re.findall(r"^\| \[[^\]]+\]\(([\w_]+)\.md\) \|", chapter_map, flags=re.M)
    for name in numbered_chapters():
        assert name in linked, f"{name} is on none of the home page's reading paths"
        assert name in mapped, f"{name} is not in the instructor's map of chapters"
    assert mapped == numbered_chapters(), "the instructor's map is not in the book's order"


def test_citation_file_agrees_with_the_package():
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    book = yaml.safe_load((ROOT / "_config.yml").read_text())
    assert cff["cff-version"].startswith("1.2")
    assert cff["version"] == project["version"]
    assert cff["title"] == book["title"]
    assert cff["license"] == ["CC-BY-4.0", "MIT"]
    assert project["license"]["text"] == "MIT"
    assert "Isogai" in cff["references"][0]["authors"][0]["family-names"]
