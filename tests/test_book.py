"""The whole book: it builds without a warning, and every page renders offline in Chromium.

The build runs once per session (the same command as ``make book``, into a scratch copy).
The browser test opens every page with all network access refused and fails on: math that
MathJax did not typeset, a console error, an image that did not load, a link to a missing page
or anchor, or a request that left the machine. It saves a screenshot of each page under
``_build/screenshots/``.
"""

import os
import re
import subprocess
import sys
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

from .conftest import CHROMIUM, ROOT, offline_context

pytestmark = [pytest.mark.chapters, pytest.mark.xdist_group("book")]



def test_book_builds_without_warnings(built_book):
    proc, html = built_book
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    assert (html / "book" / "frames.html").exists()


def pages(html):
    """Every content page: not the search and index pages, nor the root redirect."""
    out = []
    for p in sorted(html.rglob("*.html")):
        if "_static" in p.parts or p.name in ("search.html", "genindex.html"):
            continue
        if 'http-equiv="Refresh"' in p.read_text(errors="replace")[:2000]:
            continue
        out.append(p)
    return out


def test_mathjax_is_served_from_the_build(built_book):
    proc, html = built_book
    assert proc.returncode == 0
    text = (html / "book" / "frames.html").read_text()
    src = re.findall(r'<script[^>]+src="([^"]*mathjax[^"]*)"', text, flags=re.I)
    assert src and all("://" not in s for s in src), src
    assert (html / "_static" / "mathjax" / "tex-chtml.js").exists()


def test_executed_notebooks_are_offered_for_download(built_book):
    """Every chapter's download is a notebook with outputs, also after a rebuild from the cache."""
    import json

    proc, html = built_book
    assert proc.returncode == 0
    src = html.parent.parent
    jb = Path(sys.executable).with_name("jupyter-book")
    (src / "book" / "frames.md").write_text((src / "book" / "frames.md").read_text() + "\n")
    rebuilt = subprocess.run([str(jb), "build", str(src)], capture_output=True, text=True,
                             env={**os.environ, "PYTHONPATH": str(src)})
    assert rebuilt.returncode == 0, rebuilt.stdout[-2000:]
    chapters = [p.stem for p in (src / "book").glob("*.md") if p.read_text().startswith("---\njupytext:")]
    assert chapters
    for name in chapters:
        nb = json.loads((html / "_sources" / "book" / f"{name}.ipynb").read_text())
        outputs = [o for c in nb["cells"] if c["cell_type"] == "code" for o in c.get("outputs", [])]
        assert outputs, f"{name}.ipynb has no outputs"
        assert f"_sources/book/{name}.ipynb" in (html / "book" / f"{name}.html").read_text()


def test_every_page_renders_offline_in_chromium(built_book):
    proc, html = built_book
    assert proc.returncode == 0, "the book did not build"
    if not Path(CHROMIUM).exists():
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed; `make test` installs Debian's chromium as root")
        pytest.skip("chromium is not installed (Debian package chromium); `make browser` installs it")
    from playwright.sync_api import sync_playwright
    shots = ROOT / "_build" / "screenshots"
    shots.mkdir(parents=True, exist_ok=True)
    problems = []
    ids_cache = {}

    def ids_of(path):
        if path not in ids_cache:
            ids_cache[path] = set(re.findall(r'\bid="([^"]+)"', path.read_text(errors="replace")))
        return ids_cache[path]

    with sync_playwright() as pw:
        browser, context, outside = offline_context(pw, ("file:", "data:", "blob:", "about:"))
        for path in pages(html):
            rel = path.relative_to(html).as_posix()
            page = context.new_page()
            errors = []
            page.on("console", lambda m, e=errors: e.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda exc, e=errors: e.append(str(exc)))
            page.goto(path.as_uri())
            page.wait_for_load_state("load")
            has_math = page.evaluate("document.querySelectorAll('.math, .MathJax_Preview, mjx-container').length")
            if has_math:
                page.wait_for_function("window.MathJax && MathJax.startup && MathJax.startup.promise", timeout=30000)
                page.evaluate("MathJax.startup.promise")
                untypeset = page.evaluate(
                    "Array.from(document.querySelectorAll('div.math, span.math')).filter(e => !e.querySelector('mjx-container')).length"
                )
                merrors = page.evaluate("document.querySelectorAll('mjx-merror').length")
                if untypeset or merrors:
                    problems.append(f"{rel}: {untypeset} math elements not typeset, {merrors} MathJax errors")
            broken_images = page.evaluate(
                "Array.from(document.images).filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src)"
            )
            if broken_images:
                problems.append(f"{rel}: images that did not load: {broken_images[:3]}")
            for href in page.evaluate("Array.from(document.querySelectorAll('a[href]')).map(a => a.getAttribute('href'))"):
                parsed = urlparse(href)
                if parsed.scheme in ("http", "https", "mailto", "javascript") or not href:
                    continue
                target = path if not parsed.path else (path.parent / unquote(parsed.path)).resolve()
                if target.is_dir():
                    target = target / "index.html"
                if not target.exists():
                    problems.append(f"{rel}: broken link {href}")
                elif parsed.fragment and target.suffix == ".html" and unquote(parsed.fragment) not in ids_of(target):
                    problems.append(f"{rel}: link to a missing anchor {href}")
            if errors:
                problems.append(f"{rel}: console errors {errors[:3]}")
            page.screenshot(path=str(shots / (rel.replace("/", "__").removesuffix(".html") + ".png")), full_page=True)
            page.close()
        browser.close()
    if outside:
        problems.append(f"requests that tried to leave the machine: {sorted(set(outside))[:5]}")
    assert not problems, "\n".join(problems)


# Per page: MathJax items whose TeX is a bare truth value; display math wider than the article
# column; outputs that show raw NumPy reprs or 16-digit numbers.
_MEANING = """() => {
  const items = MathJax.startup.document.math;
  const list = Array.isArray(items) ? items : Array.from(items);
  const truth = [], wide = [];
  const article = document.querySelector('article.bd-article') || document.querySelector('main');
  const cs = getComputedStyle(article);
  const column = article.clientWidth - parseFloat(cs.paddingLeft) - parseFloat(cs.paddingRight);
  for (const item of list) {
    const tex = (item.math || '').trim();
    const bare = tex.replace(/\\\\displaystyle|\\\\text|\\\\mathtt|\\\\mathrm|[{}\\s]/g, '');
    if (bare === 'True' || bare === 'False') truth.push(tex.slice(0, 80));
    if (!item.display || !item.typesetRoot) continue;
    const math = item.typesetRoot.querySelector('mjx-math') || item.typesetRoot;
    const width = Math.max(math.getBoundingClientRect().width, math.scrollWidth);
    if (width > column + 1) wide.push([Math.round(width), Math.round(column), tex.replace(/\\s+/g, ' ').slice(0, 90)]);
  }
  const outputs = Array.from(document.querySelectorAll('.cell_output')).map(e => e.innerText);
  return {truth, wide, outputs};
}"""

RAW_REPR = re.compile(r"np\.(?:float|int)\d+\(|array\(\[[^\]]*\d\.\d{8,}|(?<![\w.])-?\d+\.\d{12,}")


def meaning_problems(rel, scan):
    """Findings for one page: truth-value math, over-wide display math, raw NumPy reprs."""
    problems = [f"{rel}: an equation renders as the truth value {t!r} (sp.Eq of a Symbol and a Matrix?)"
                for t in scan["truth"]]
    problems += [f"{rel}: display math {w} px wide in a {c} px column: {tex}" for w, c, tex in scan["wide"]]
    for out in scan["outputs"]:
        if out.strip() in ("False", "True"):
            problems.append(f"{rel}: an output is the bare truth value {out.strip()}")
        hits = list(RAW_REPR.finditer(out))
        if hits:
            m = hits[0]
            problems.append(f"{rel}: {len(hits)} raw NumPy repr(s) or unrounded number(s) in an output: "
                            f"{out[max(0, m.start() - 20):m.end() + 30]!r}")
    return problems


#: Pages that still fail test_pages_render_what_they_mean (issue 9 section 3; the chapter helpers
#: fix them). Strike a page when it passes.
KNOWN_MEANING_FAILURES = set()


def test_pages_render_what_they_mean(built_book):
    """No equation renders as True/False, no display equation is wider than the text column at a
    1280-px viewport, and no output shows np.float64(...) or a 16-digit number. Measured in
    Chromium; writes the findings per page to _build/meaning-report.txt."""
    from playwright.sync_api import sync_playwright

    proc, html = built_book
    assert proc.returncode == 0, "the book did not build"
    if not Path(CHROMIUM).exists():
        pytest.fail("chromium is not installed; `make browser` installs Debian's chromium")
    by_page = {}
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox", "--disable-gpu"])
        context = browser.new_context(viewport={"width": 1280, "height": 900})
        context.route("**/*", lambda r: r.continue_() if r.request.url.startswith(("file:", "data:", "blob:", "about:"))
                      else r.abort())
        for path in pages(html):
            rel = path.relative_to(html).as_posix()
            page = context.new_page()
            page.goto(path.as_uri())
            page.wait_for_load_state("load")
            if page.evaluate("document.querySelectorAll('.math, mjx-container').length"):
                page.wait_for_function("window.MathJax && MathJax.startup && MathJax.startup.promise", timeout=30000)
                page.evaluate("MathJax.startup.promise")
                by_page[rel] = meaning_problems(rel, page.evaluate(_MEANING))
            else:
                by_page[rel] = meaning_problems(rel, {"truth": [], "wide": [], "outputs": page.evaluate(
                    "Array.from(document.querySelectorAll('.cell_output')).map(e => e.innerText)")})
            page.close()
        browser.close()
    report = ROOT / "_build" / "meaning-report.txt"
    report.parent.mkdir(parents=True, exist_ok=True)
    report.write_text("\n".join(p for ps in by_page.values() for p in ps) + "\n")
    unexpected = [p for rel, ps in by_page.items() if rel not in KNOWN_MEANING_FAILURES for p in ps]
    fixed = sorted(rel for rel in KNOWN_MEANING_FAILURES if rel in by_page and not by_page[rel])
    assert not unexpected, "\n".join(unexpected)
    assert not fixed, f"these pages pass now: strike them from KNOWN_MEANING_FAILURES: {fixed}"


def test_meaning_rules_on_examples():
    scan = {"truth": ["\\displaystyle \\text{False}"], "wide": [[900, 700, "f_phi = ..."]],
            "outputs": ["np.float64(0.3186502302968253) array([0.12345678912345, 1.])", "0.319 m", "False"]}
    found = meaning_problems("p.html", scan)
    assert len(found) == 4, found  # the two reprs in one output count as one finding
    assert not meaning_problems("p.html", {"truth": [], "wide": [], "outputs": ["B_G = 1.0e-3 x 4.76", "[1.5, 2.25]"]})


EQ_LINK_TEXT = re.compile(r"\[(\([^\]\n]*\))\]\(eq:([\w-]+)\)")
MATH_TAG = re.compile(r"```\{math\}[ \t]*\n(?::(?!label:)[\w-]+:[^\n]*\n)*:label: ([\w-]+)\n(?::[\w-]+:[^\n]*\n)*.*?\\tag\{([^}]*)\}\s*\n```", re.S)


def test_equation_links_show_the_numbers_the_book_shows(built_book):
    """A chapter writes a reference as [(18)](eq:angvel-eq18) so that JupyterLab shows "(18)";
    the book shows its own number for the label. The two must be the same for every link."""
    proc, html = built_book
    assert proc.returncode == 0, "the book did not build"
    shown = {}
    for page in (html / "book").glob("*.html"):
        for m in re.finditer(r'id="equation-([\w-]+)"[^>]*>\s*<span class="eqno">(\([^)<]*\))', page.read_text(errors="replace")):
            shown[m.group(1)] = m.group(2)  # Sphinx writes the ids in lower case
    links = [(p.stem, text, label) for p in sorted((ROOT / "book").glob("*.md"))
             for text, label in EQ_LINK_TEXT.findall(p.read_text())]
    assert len(links) > 100  # the chapters refer to equations this way
    # a labelled {math} directive shows its number in JupyterLab through \tag{...}: the same number
    tags = [(p.stem, f"({tag})", label) for p in sorted((ROOT / "book").glob("*.md"))
            for label, tag in MATH_TAG.findall(p.read_text())]
    assert len(tags) > 20
    links += tags
    wrong = [f"{stem}: [{text}](eq:{label}) but the book shows {shown.get(label.lower(), 'no such equation')}"
             for stem, text, label in links if shown.get(label.lower()) != text]
    assert not wrong, "\n".join(wrong)


NUMREF_LINK_TEXT = re.compile(r"\[([^\]\n]+)\]\(numref:([\w-]+)\)")


def test_figure_and_exercise_links_show_the_numbers_the_book_shows(built_book):
    """[Fig. 6.1](numref:sim-fig-angles) shows "Fig. 6.1" in JupyterLab and the book's own {numref}
    text in the book: the two must be the same."""
    proc, html = built_book
    assert proc.returncode == 0, "the book did not build"
    shown = {}
    for page in (html / "book").glob("*.html"):
        for m in re.finditer(r'href="[^"]*#([\w-]+)"><span class="std std-numref">([^<]*)</span>',
                             page.read_text(errors="replace")):
            shown.setdefault(m.group(1), set()).add(m.group(2))
    links = [(p.stem, text, label) for p in sorted((ROOT / "book").glob("*.md"))
             for text, label in NUMREF_LINK_TEXT.findall(p.read_text())]
    assert len(links) > 20
    wrong = [f"{stem}: [{text}](numref:{label}) but the book shows {sorted(shown.get(label.lower(), ['nothing']))}"
             for stem, text, label in links if text not in shown.get(label.lower(), set())]
    assert not wrong, "\n".join(wrong)


def test_book_build_executes_no_chapter(built_book):
    """The build reads every chapter from the session's one execution (tools/execute_chapters.py):
    a chapter executed again here would double the suite's most expensive step."""
    proc, _ = built_book
    assert proc.returncode == 0
    log = proc.stdout + proc.stderr
    assert "Using cached notebook" in log
    assert "Executing notebook" not in log, [ln for ln in log.splitlines() if "Executing notebook" in ln][:5]
