# Input checks shared by quadlib's public functions: shapes and finiteness, failing with the argument's name.
"""Argument validation helpers; every failure is a ValueError that names the argument."""

import numpy as np

__all__ = ["finite_array", "state_array"]


def finite_array(name, value):
    """``value`` as a float ndarray; ValueError naming ``name`` if it is not numeric or not finite."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a real number or array of real numbers, got {value!r}") from exc
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite (no NaN or inf), got {value!r}")
    return arr


def state_array(name, value, sizes=(6, 12)):
    """A finite state array whose last axis has one of ``sizes`` entries."""
    arr = finite_array(name, value)
    if arr.ndim == 0 or arr.shape[-1] not in sizes:
        allowed = " or ".join(f"(..., {n})" for n in sizes)
        raise ValueError(f"{name} must have shape {allowed}, got shape {arr.shape}")
    return arr
