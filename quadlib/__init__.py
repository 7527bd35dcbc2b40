# quadlib: the numeric quadcopter model of the book, generated from its sympy derivations.
"""Quadcopter dynamics and control from Isogai et al.'s Arnold-operator model."""

from .kinematics import body_rates, rate_matrix, rotation_matrix
from .model import (
    COS_THETA_MIN,
    HOVER_ALTITUDE,
    GimbalLockError,
    drift,
    hover_input,
    hover_state,
    input_matrix,
    linearize,
    state_derivative,
)
from .params import PAPER_PARAMS, QuadParams
from .units import rad_s_to_rpm, rpm_to_rad_s

__all__ = [
    "rotation_matrix",
    "body_rates",
    "rate_matrix",
    "QuadParams",
    "PAPER_PARAMS",
    "state_derivative",
    "drift",
    "input_matrix",
    "hover_input",
    "hover_state",
    "linearize",
    "GimbalLockError",
    "COS_THETA_MIN",
    "HOVER_ALTITUDE",
    "rpm_to_rad_s",
    "rad_s_to_rpm",
]

__version__ = "0.1.0"
