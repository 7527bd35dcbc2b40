# JupyterLab server settings for `make lab` (passed with --config in the Makefile's LAB_FLAGS).
"""How the chapters open in JupyterLab: unmodified, with their solutions folded.

The chapters are MyST Markdown read by jupytext. Two things a reader saw are repaired here, in
what the server hands to JupyterLab, without touching the files:

- Opening a chapter marked it modified (the unsaved-changes dot) before anything was touched:
  JupyterLab fills in ``metadata.language_info`` when a notebook has none, and a text notebook
  never has one (jupytext keeps only ``kernelspec`` and ``jupytext`` in the header). The
  notebook is served with the ``language_info`` of its kernel, which is the Python that runs
  this server, so JupyterLab finds nothing to change.
- A solution's code cells showed under its folded "Solution" box, since JupyterLab shows each
  cell on its own. Every code cell between ``{solution-start}`` and ``{solution-end}`` is served
  folded (``metadata.jupyter.source_hidden`` and ``outputs_hidden``); a click on a fold opens it.
  ``book/jupytext.toml`` keeps the ``jupyter`` cell metadata out of the file on save, so a saved
  chapter is unchanged byte for byte.
"""

import re
import platform

from jupytext import TextFileContentsManager

# A solution in a chapter runs from ```{solution-start} label ... ``` to ```{solution-end}. jupytext
# cuts Markdown at code cells only, so a fence may sit anywhere in a Markdown cell.
FENCE = re.compile(r"^```\{solution-(start|end)\}", re.M)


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


def fold_solutions(cells):
    """Fold the code cells of every solution (input and output); return how many were folded.

    A code cell belongs to a solution when the last solution fence before it is a start.
    Markdown cells stay as they are: one may hold the end of a solution, the next exercise and
    the start of its solution, and JupyterLab does not render a folded Markdown cell at all.
    """
    inside, folded = False, 0
    for cell in cells:
        if cell["cell_type"] == "markdown":
            fences = FENCE.findall(cell["source"])
            if fences:
                inside = fences[-1] == "start"
        elif inside:
            hidden = cell["metadata"].setdefault("jupyter", {})
            hidden["source_hidden"] = hidden["outputs_hidden"] = True
            folded += 1
    return folded


class ChapterContentsManager(TextFileContentsManager):
    """jupytext's contents manager, serving chapters as a reader should first see them."""

    def get(self, path, content=True, type=None, format=None, **kwargs):
        model = super().get(path, content=content, type=type, format=format, **kwargs)
        if content and model.get("type") == "notebook" and path.endswith(".md"):
            nb = model["content"]
            if "language_info" not in nb["metadata"] and nb["metadata"].get("kernelspec", {}).get("language") == "python":
                nb["metadata"]["language_info"] = language_info()
            fold_solutions(nb["cells"])
        return model


c = get_config()  # noqa: F821 (traitlets config files get get_config from the loader)
c.ServerApp.contents_manager_class = ChapterContentsManager
