# Comparing a derived expression with the paper's printed form, entry by entry.
"""Entry-by-entry comparison of derived and printed expressions."""

import sympy as sp

__all__ = ["difference", "agrees"]


def _zero_or_simplified(e):
    e = sp.expand(e)
    if e == 0:
        return sp.S.Zero
    e = sp.trigsimp(e)
    return e if e == 0 else sp.simplify(e)


def difference(ours, printed):
    """``ours - printed`` with every entry simplified: the zero matrix when they agree.

    Cheap first: an expansion settles most entries; only what survives it goes to
    ``trigsimp`` and then ``simplify``.
    """
    return (sp.Matrix(ours) - sp.Matrix(printed)).applyfunc(_zero_or_simplified)


def agrees(ours, printed):
    """True when every entry of ``ours - printed`` simplifies to zero."""
    return difference(ours, printed).is_zero_matrix
