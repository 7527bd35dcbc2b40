# Vehicle parameters: the paper's "+" quad as a MultirotorParams named by its Fig. 3 fields, the values of
# Fig. 3, and the one conversion of quadlib's public boundary (as_multirotor).
"""The paper's quadcopter (``QuadParams``, ``PAPER_PARAMS``) and the conversion of a vehicle argument."""

from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from functools import lru_cache
from types import SimpleNamespace

import numpy as np

from .multirotor_params import PLUS_SPIN, SPEED_UNITS, MultirotorParams, _positive, _unit

__all__ = [
    "MultirotorParams",
    "QuadParams",
    "PAPER_PARAMS",
    "RotorLayout",
    "rotor_layout",
    "as_params",
    "as_multirotor",
    "vehicle_of",
    "vehicle_for",
    "SPEED_UNITS",
    "PLUS_SPIN",
]

_RPM_VEHICLE = SimpleNamespace(u_unit="rpm^2", speed_unit="rpm")  # what MultirotorParams.unit reads
_QUAD_UNITS = {"m": "kg", "g": "m/s^2", "I11": "kg m^2", "I22": "kg m^2", "I33": "kg m^2", "L": "m",
               "kF": "N/rpm^2", "kM": "N m/rpm^2"}


def _derived():
    return field(init=False, repr=False)


@dataclass(frozen=True, init=False, repr=False)
class QuadParams(MultirotorParams):
    """The paper's "+" quadcopter, named by its Fig. 3 fields: a ``MultirotorParams`` itself.

    A thin constructor: ``QuadParams(m, g, I11, I22, I33, L, kF, kM)`` is the "+" layout of the
    Euler chapter (rotor 1 on -E_2, 2 on -E_1, 3 on +E_1, 4 on +E_2 at distance L, spins
    (+1, -1, -1, +1), vertical axes, speeds in rpm), and every function of quadlib takes it as the
    ``MultirotorParams`` it is, without conversion. Every field must be positive and finite, and
    ``kF`` and ``kM`` must hold exactly four values, one per motor in the book's numbering. The
    checks run in ``__init__``, so they also run under ``dataclasses.replace``, which sets the
    fields below; to switch on an effect or ``speed_limits``, replace on ``params.multirotor``.

    Attributes
    ----------
    m : float
        Total mass [kg].
    g : float
        Gravitational acceleration [m/s^2].
    I11, I22, I33 : float
        Principal moments of inertia about the body axes E_1, E_2, E_3 [kg m^2] (Eq. 23 with
        the off-diagonal entries zero).
    L : float
        Arm length, centre of mass to rotor axis [m].
    kF : tuple of 4 floats
        Thrust coefficients of motors 1-4, F_i = kF_i * omega_i^2 [N/rpm^2] (Eq. 24).
    kM : tuple of 4 floats
        Moment coefficients of motors 1-4, M_i = kM_i * omega_i^2 [N m/rpm^2] (Eq. 25).

    Raises
    ------
    ValueError
        Naming the field, if a value is not a positive finite number or if ``kF`` or ``kM``
        does not hold exactly four of them.

    Examples
    --------
    >>> from dataclasses import replace
    >>> from quadlib import PAPER_PARAMS, MultirotorParams
    >>> heavier = replace(PAPER_PARAMS, m=2.0)
    >>> heavier.m, heavier.kF == PAPER_PARAMS.kF, isinstance(heavier, MultirotorParams)
    (2.0, True, True)
    >>> replace(PAPER_PARAMS, L=-1.0)
    Traceback (most recent call last):
    ...
    ValueError: L must be a positive finite number [m], got -1.0
    """

    m: float = _unit("kg", "Isogai et al., Fig. 3")
    g: float = _unit("m/s^2", "Isogai et al., Fig. 3")
    inertia: tuple = _derived()
    rotor_positions: tuple = _derived()
    rotor_spin: tuple = _derived()
    kF: tuple = _unit("N/rpm^2", "Isogai et al., after Eq. (24)")
    kM: tuple = _unit("N m/rpm^2", "Isogai et al., after Eq. (25)")
    rotor_axes: tuple = _derived()
    speed_unit: str = _derived()
    tau_m: float = _derived()
    rotor_inertia: float = _derived()
    drag: tuple = _derived()
    rotor_drag: tuple = _derived()
    speed_limits: tuple | None = _derived()
    I11: float = _unit("kg m^2", "Isogai et al., Fig. 3")
    I22: float = _unit("kg m^2", "Isogai et al., Fig. 3")
    I33: float = _unit("kg m^2", "Isogai et al., Fig. 3")
    L: float = _unit("m", "Isogai et al., Fig. 3")
    _args: tuple = field(init=False, repr=False, compare=False)
    _multirotor: object = field(init=False, repr=False, compare=False)

    def __init__(self, m, g, I11, I22, I33, L, kF, kM):
        checked = {}
        for name, value in (("m", m), ("g", g), ("I11", I11), ("I22", I22), ("I33", I33), ("L", L)):
            checked[name] = _positive(name, value, _QUAD_UNITS[name])
        for name, value in (("kF", kF), ("kM", kM)):
            unit = _QUAD_UNITS[name]
            try:
                values = tuple(value)
            except TypeError:
                raise ValueError(f"{name} must hold four motor coefficients [{unit}], got {value!r}") from None
            if len(values) != 4:
                raise ValueError(f"{name} must hold exactly four motor coefficients [{unit}], got {len(values)}")
            checked[name] = tuple(_positive(f"{name}[{i}]", v, unit) for i, v in enumerate(values))
        for name in ("I11", "I22", "I33", "L"):
            object.__setattr__(self, name, checked[name])
        L = checked["L"]
        super().__init__(checked["m"], checked["g"], (checked["I11"], checked["I22"], checked["I33"]),
                         ((0.0, -L, 0.0), (-L, 0.0, 0.0), (L, 0.0, 0.0), (0.0, L, 0.0)), PLUS_SPIN,
                         checked["kF"], checked["kM"])
        # The argument tail of the paper's generated functions, in derivations.symbols.PARAMS order.
        object.__setattr__(self, "_args", (self.m, self.g, self.I11, self.I22, self.I33, self.L, *self.kF, *self.kM))
        plain = MultirotorParams.__new__(MultirotorParams)  # the same vehicle as a plain MultirotorParams
        for f in fields(MultirotorParams):
            if hasattr(self, f.name):
                object.__setattr__(plain, f.name, getattr(self, f.name))
        object.__setattr__(self, "_multirotor", plain)

    def __repr__(self):
        inner = ", ".join(f"{k}={getattr(self, k)!r}" for k in ("m", "g", "I11", "I22", "I33", "L", "kF", "kM"))
        return f"QuadParams({inner})"

    @property
    def multirotor(self):
        """The same vehicle as a plain ``MultirotorParams`` (so that ``dataclasses.replace`` can set
        ``tau_m``, ``drag``, ``speed_limits``, ...); it shares every computed table with this one."""
        return self._multirotor

    @staticmethod
    def unit(name):
        """The unit of field ``name``, e.g. ``QuadParams.unit("kF") == "N/rpm^2"``."""
        if name in _QUAD_UNITS:
            return _QUAD_UNITS[name]
        return MultirotorParams.unit(_RPM_VEHICLE, name)


# fields() lists the paper's names first, in Fig. 3's order (the Euler chapter's table follows it)
QuadParams.__dataclass_fields__ = {k: QuadParams.__dataclass_fields__[k] for k in (
    "m", "g", "I11", "I22", "I33", "L", "kF", "kM", *(k for k in QuadParams.__dataclass_fields__
                                                     if k not in _QUAD_UNITS))}


#: The vehicle of Isogai et al., Fig. 3, with k_F and k_M of Eqs. (24)-(25) for every motor.
#: The paper prints k_M as "4.38 ≈ 10^-9"; we read it as 4.38e-9 N m/rpm^2.
PAPER_PARAMS = QuadParams(
    m=1.656,
    g=9.80665,
    I11=0.01982,
    I22=0.01954,
    I33=0.03221,
    L=0.365,
    kF=(1.79e-7,) * 4,
    kM=(4.38e-9,) * 4,
)


def as_multirotor(params, name="params"):
    """``params`` as the vehicle, a MultirotorParams: the conversion at quadlib's public boundary.

    Parameters
    ----------
    params : MultirotorParams (QuadParams included), None or mapping
        A vehicle is returned as it is (a ``QuadParams`` is one); None is the paper's vehicle,
        ``PAPER_PARAMS``; a mapping (python-control passes its ``params`` dict this way)
        overrides fields of ``PAPER_PARAMS``: its Fig. 3 names (``m``, ``L``, ``I11``, ...) and
        any field of ``MultirotorParams`` (``tau_m``, ``drag``, ``speed_limits``, ...).
    name : str, optional
        The argument's name, for messages.

    Raises
    ------
    ValueError
        For anything else, or a mapping with keys that are not fields, naming them.

    Examples
    --------
    >>> from quadlib import as_multirotor
    >>> as_multirotor({"m": 2.0}).m, as_multirotor({"tau_m": 0.05}).nx
    (2.0, 16)
    """
    if isinstance(params, MultirotorParams):
        return params
    if params is None:
        return PAPER_PARAMS
    if isinstance(params, Mapping):
        if not params:
            return PAPER_PARAMS
        # lists of coefficients (as python-control users write them) become tuples for the cache key
        items = tuple(sorted((k, tuple(v) if type(v) is list else v) for k, v in params.items()))
        try:
            return _overridden(items)
        except TypeError:  # unhashable values, such as arrays: converted here
            pass
        try:
            return _overridden(tuple((k, _hashable(v)) for k, v in items))
        except TypeError:  # still unhashable: build without the cache
            return _override(params)
    hint = " (linearize takes params first: linearize(params, x0, u0))" if hasattr(params, "shape") else ""
    raise ValueError(f"{name} must be a MultirotorParams (a QuadParams is one) or a mapping of its fields, "
                     f"got {type(params).__name__}{hint}")


def vehicle_of(params, name="params"):
    """``params`` itself when it is a vehicle, else ``as_multirotor(params)``: what quadlib's inner
    functions call, so that a vehicle converted at the public boundary is not converted again."""
    return params if isinstance(params, MultirotorParams) else as_multirotor(params, name)


def vehicle_for(owner, params, what="traj"):
    """The vehicle for an object built on ``owner`` (a trajectory): ``params``, or ``owner.params``
    when ``params`` is None (the paper's vehicle when neither is given), converted once.

    Raises
    ------
    ValueError
        If ``owner`` carries a vehicle and an explicit ``params`` is another one.
    """
    own = getattr(owner, "params", None)
    own = own if isinstance(own, MultirotorParams) else None
    if params is None:
        return as_multirotor(own)
    p = as_multirotor(params)
    if own is not None and not own.same_vehicle(p):
        raise ValueError(f"{what} was built for another vehicle ({own.n} rotors, m = {own.m:g} kg) than params "
                         f"({p.n} rotors, m = {p.m:g} kg): leave params out to use {what}.params, or build "
                         f"{what} for params")
    return p


#: The former name of ``as_multirotor``; the same function.
as_params = as_multirotor


def _override(mapping):
    quad = {f.name for f in fields(QuadParams) if f.init}
    general = {f.name for f in fields(MultirotorParams) if f.init}
    unknown = sorted(set(mapping) - quad - general)
    if unknown:
        raise ValueError(f"params has unknown fields {unknown}; the fields are {sorted(quad | general)}")
    p = replace(PAPER_PARAMS, **{k: v for k, v in mapping.items() if k in quad})
    rest = {k: v for k, v in mapping.items() if k not in quad}
    return replace(p.multirotor, **rest) if rest else p


def _hashable(value):
    """Lists and arrays as tuples (for the cache key); anything else unchanged."""
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        value = value.tolist()
    return tuple(value) if isinstance(value, list) else value


@lru_cache(maxsize=64)
def _overridden(items):
    return _override(dict(items))


class RotorLayout(tuple):
    """Where the rotors sit, which way they push and spin; unpacks as ``(positions, spins)``.

    Attributes
    ----------
    positions : ndarray, shape (n, 3)
        Rotor hubs in body components [m].
    axes : ndarray, shape (n, 3)
        Unit thrust directions in body components.
    spins : ndarray, shape (n,)
        +1 where the reaction moment acts along +a_i (clockwise seen from above), -1 otherwise.
    """

    def __new__(cls, positions, axes, spins):
        self = super().__new__(cls, (positions, spins))
        self.positions, self.axes, self.spins = positions, axes, spins
        return self


def rotor_layout(params=PAPER_PARAMS):
    """Where the rotors sit, which way they push and which way they spin.

    Parameters
    ----------
    params : MultirotorParams (a QuadParams is one) or mapping, optional
        Default: the paper's "+" quad (only its arm length L enters).

    Returns
    -------
    RotorLayout
        With ``positions`` (n, 3) [m], ``axes`` (n, 3) and ``spins`` (n,). It unpacks as
        ``positions, spins = rotor_layout(p)``, the form the Euler chapter uses: for the paper's
        quad rotor 1 sits on -E_2, 2 on -E_1, 3 on +E_1, 4 on +E_2.

    Examples
    --------
    >>> from quadlib import rotor_layout
    >>> positions, spin = rotor_layout()
    >>> positions[1].tolist(), spin.tolist()
    ([-0.365, 0.0, 0.0], [1.0, -1.0, -1.0, 1.0])
    >>> rotor_layout().axes[0].tolist()
    [0.0, 0.0, 1.0]
    """
    p = as_multirotor(params)
    return RotorLayout(p.positions, p.axes, np.array(p.rotor_spin, dtype=float))
