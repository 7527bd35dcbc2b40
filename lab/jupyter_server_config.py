# JupyterLab server settings for `make lab` (passed with --config in the Makefile's LAB_FLAGS).
"""How the chapters open in JupyterLab: unmodified, with their solutions folded.

The chapters are MyST Markdown read by jupytext. Two things a reader saw are repaired here, in
what the server hands to JupyterLab, without touching the files:

- Opening a chapter marked it modified (the unsaved-changes dot) before anything was touched:
  JupyterLab fills in ``metadata.language_info`` when a notebook has none, and a text notebook
  never has one (jupytext keeps only ``kernelspec`` and ``jupytext`` in the header). The
  notebook is served with the ``language_info`` of its kernel, which is the Python that runs
  this server, so JupyterLab finds nothing to change.
- A solution's cells showed under its folded "Solution" box, since JupyterLab shows each cell
  on its own. Every cell between ``{solution-start}`` and ``{solution-end}`` is served folded
  (``metadata.jupyter.source_hidden``, and ``outputs_hidden`` for code cells); a click on a
  fold opens it. ``book/jupytext.toml`` keeps the ``jupyter`` cell metadata out of the file on
  save, so a saved chapter is unchanged byte for byte.
"""

import re
import platform

from jupytext import TextFileContentsManager

# A solution in a chapter: ```{solution-start} label ... ``` and ```{solution-end} ```. jupytext
# splits Markdown at code cells only, so one Markdown cell may hold the end of a solution, the
# next exercise and the start of its solution; such cells are cut at those fences while served.
START_BLOCK = re.compile(r"^```\{solution-start\}[^\n]*\n(?:[^\n]*\n)*?```[ \t]*$", re.M)
END_FENCE = re.compile(r"^```\{solution-end\}", re.M)
#: Cell metadata of a piece cut from the Markdown cell before it: the text that joined them.
JOINED = "quadbook_joined"


def language_info():
    """What ipykernel reports for this Python (``kernel_info_reply.language_info``)."""
    return {
        "name": "python",
        "version": platform.python_version(),
        "mimetype": "text/x-python",
        "codemirror_mode": {"name": "ipython", "version": 3},
        "pygments_lexer": "ipython3",
        "nbconvert_exporter": "python",
        "file_extension": ".py",
    }


def _cuts(text):
    """Where a Markdown cell is cut: after each solution-start block, before each solution-end."""
    cuts = [m.end() for m in START_BLOCK.finditer(text)] + [m.start() for m in END_FENCE.finditer(text)]
    return sorted(k for k in set(cuts) if 0 < k < len(text))


def split_solutions(cells):
    """The cells with Markdown cut at solution boundaries; a piece records the text joining it."""
    out = []
    for cell in cells:
        if cell["cell_type"] != "markdown":
            out.append(cell)
            continue
        text = cell["source"]
        bounds = [0] + _cuts(text) + [len(text)]
        pieces = [text[i:j] for i, j in zip(bounds, bounds[1:])]
        carry, first = "", True
        for k, piece in enumerate(pieces):
            last = k == len(pieces) - 1
            if not piece.strip():
                carry += piece
                continue
            lead = "" if first else piece[: len(piece) - len(piece.lstrip("\n"))]
            body = piece[len(lead):]
            trail = "" if last else body[len(body.rstrip("\n")):]
            body = body[: len(body) - len(trail)]
            if first:
                new = dict(cell, source=body)
            else:
                new = {"cell_type": "markdown", "id": f"{cell.get('id', 'md')}-{k}",
                       "metadata": {"jupyter": {JOINED: carry + lead}}, "source": body}
            out.append(new)
            carry, first = trail, False
        if carry and out:  # whitespace after the last piece (jupytext strips it; kept all the same)
            out[-1]["source"] += carry
    return out


def fold_solutions(cells):
    """Mark every cell inside a solution folded; return the number of cells folded."""
    inside, folded = False, 0
    for cell in cells:
        text = cell["source"].lstrip()
        if cell["cell_type"] == "markdown" and END_FENCE.match(text):
            inside = False
        if inside:
            hidden = cell["metadata"].setdefault("jupyter", {})
            hidden["source_hidden"] = True
            if cell["cell_type"] == "code":
                hidden["outputs_hidden"] = True
            folded += 1
        starts = list(START_BLOCK.finditer(text)) if cell["cell_type"] == "markdown" else []
        if starts and not END_FENCE.search(text, starts[-1].end()):
            inside = True
    return folded


def join_solutions(cells):
    """Undo :func:`split_solutions`: each piece goes back onto the Markdown cell before it."""
    out = []
    for cell in cells:
        joined = cell.get("metadata", {}).get("jupyter", {}).get(JOINED)
        if joined is not None and out and out[-1]["cell_type"] == "markdown" and cell["cell_type"] == "markdown":
            out[-1]["source"] = out[-1]["source"] + joined + cell["source"]
            continue
        out.append(cell)
    return out


class ChapterContentsManager(TextFileContentsManager):
    """jupytext's contents manager, serving chapters as a reader should first see them."""

    def get(self, path, content=True, type=None, format=None, **kwargs):
        model = super().get(path, content=content, type=type, format=format, **kwargs)
        if content and model.get("type") == "notebook" and path.endswith(".md"):
            nb = model["content"]
            if "language_info" not in nb["metadata"] and nb["metadata"].get("kernelspec", {}).get("language") == "python":
                nb["metadata"]["language_info"] = language_info()
            nb["cells"] = split_solutions(nb["cells"])
            fold_solutions(nb["cells"])
        return model

    def save(self, model, path=""):
        if model.get("type") == "notebook" and path.endswith(".md") and model.get("content"):
            model["content"]["cells"] = join_solutions(model["content"]["cells"])
        return super().save(model, path)


c = get_config()  # noqa: F821 (traitlets config files get get_config from the loader)
c.ServerApp.contents_manager_class = ChapterContentsManager
