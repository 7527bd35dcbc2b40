# Unit conversions for motor speeds: the paper works in rpm, SI in rad/s.
"""Conversions between rpm and rad/s."""

import math

from ._validate import finite_array

__all__ = ["rpm_to_rad_s", "rad_s_to_rpm", "RPM"]

#: One revolution per minute in rad/s.
RPM = 2.0 * math.pi / 60.0


def rpm_to_rad_s(speed):
    """Convert a speed in rpm to rad/s; arrays convert element-wise.

    Examples
    --------
    >>> from quadlib import rpm_to_rad_s
    >>> round(float(rpm_to_rad_s(60.0)), 10)
    6.2831853072
    """
    return finite_array("speed", speed) * RPM


def rad_s_to_rpm(speed):
    """Convert a speed in rad/s to rpm; arrays convert element-wise.

    Examples
    --------
    >>> import math
    >>> from quadlib import rad_s_to_rpm
    >>> float(rad_s_to_rpm(2 * math.pi))
    60.0
    """
    return finite_array("speed", speed) / RPM
