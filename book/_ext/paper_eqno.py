# Sphinx extension: equations labelled "<chapter>-eq<N>" show the paper's number N.
"""Give displayed equations the paper's own numbers.

Sphinx numbers labelled equations 1, 2, 3, ... in order of appearance. This book follows the
numbering of Isogai et al. instead: an equation labelled ``<prefix>-eq18`` is shown as (18)
and ``{eq}`` references to it read "(18)". Other labelled equations, the book's own, are
numbered (a), (b), (c), ... within each page so that they cannot be mistaken for the paper's.
Requires ``math_numfig = False``.
"""

import re
import string

from docutils import nodes

PAPER_LABEL = re.compile(r"-eq(\d+)$")


def _renumber(app, doctree):
    domain = app.env.get_domain("math")
    docname = app.env.docname
    own = 0
    for node in doctree.findall(nodes.math_block):
        label = node.get("label")
        if not label:
            continue
        match = PAPER_LABEL.search(label)
        if match:
            number = match.group(1)
        else:
            number = string.ascii_lowercase[own % 26] * (own // 26 + 1)
            own += 1
        node["number"] = number
        domain.data["objects"][label] = (docname, number)


def _check_config(app, config):
    if config.math_numfig:
        raise ValueError("paper_eqno needs `math_numfig: false` in the Sphinx config")


def setup(app):
    app.connect("config-inited", _check_config)
    app.connect("doctree-read", _renumber)
    return {"version": "1.0", "parallel_read_safe": False, "parallel_write_safe": True}
