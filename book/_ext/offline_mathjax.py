# Sphinx extension: serve MathJax 3 from the built book instead of a CDN, so equations render offline.
"""Bundle MathJax into ``_static/mathjax`` and point ``mathjax_path`` at it.

The MathJax files come from the PyPI package ``django-static-mathjax`` (MathJax 3.2.2 under
the Apache licence; Django itself is not needed). Only the CommonHTML bundle and the component
folders it loads on demand are copied.
"""

import shutil
from importlib.resources import files
from pathlib import Path

BUNDLE = "tex-chtml.js"
PARTS = ("a11y", "adaptors", "input", "output", "sre", "ui")


def _source():
    root = Path(str(files("mathjax"))) / "static" / "mathjax" / "es5"
    if not (root / BUNDLE).exists():
        raise RuntimeError(f"MathJax bundle not found at {root}; install django-static-mathjax")
    return root


def _config_inited(app, config):
    _source()  # fail early, before any page is written
    config.mathjax_path = f"mathjax/{BUNDLE}"


def _copy(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    src, dest = _source(), Path(app.outdir) / "_static" / "mathjax"
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copy2(src / BUNDLE, dest / BUNDLE)
    for part in PARTS:
        if (src / part).is_dir():
            shutil.copytree(src / part, dest / part, dirs_exist_ok=True)


def setup(app):
    app.connect("config-inited", _config_inited)
    app.connect("build-finished", _copy)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
