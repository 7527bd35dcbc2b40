# quadlib: the numeric quadcopter model of the book, generated from its sympy derivations.
"""Quadcopter dynamics and control from Isogai et al.'s Arnold-operator model."""

from .kinematics import body_rates, rate_matrix, rotation_matrix

__all__ = ["rotation_matrix", "body_rates", "rate_matrix"]

__version__ = "0.1.0"
