"""Symbolic derivations of the quadcopter model of Isogai et al., one small function per step.

This package is the single source of every symbolic result in the book. Each chapter calls
these functions in order and displays what they return; ``derivations.codegen`` turns the
results into the numeric code in ``quadlib/_generated.py``. Nothing in ``quadlib`` imports it.
"""
