# The simulation API in one place: the adaptive Euler-angle integrator (sim_ivp), the rotation-matrix
# integrator (sim_rotation_matrix), fixed-step batches (sim_batch) and the paper's two-stage method
# (sim_two_stage), with the constants they share (_sim_common).
"""Simulation of the quadcopter model (paper Sec. 4): every integrator of quadlib."""

from . import _sim_common
from ._sim_common import Saturation
from .sim_batch import BatchResult, BatchSaturation, simulate_batch
from .sim_ivp import SimulationResult, simulate
from .sim_rotation_matrix import RotationMatrixResult, simulate_rotation_matrix
from .sim_two_stage import simulate_two_stage

#: Initial state of the paper's Sec. 4: at rest, level, at r = (0, 0, 3) m (read-only).
PAPER_X0 = _sim_common.PAPER_X0

#: Motor speeds of the paper's Sec. 4 [rpm]: motor 2 runs 10 rpm faster than the others.
PAPER_MOTOR_RPM = _sim_common.PAPER_MOTOR_RPM

#: Time span of the paper's Figs. 4-5 [s].
PAPER_T_SPAN = _sim_common.PAPER_T_SPAN

#: ``simulate`` stops and raises GimbalLockError, and ``simulate_batch`` stops the member, when
#: ``abs(cos(theta))`` falls below this. Past it the angle rates exceed the body rates a thousandfold.
SIMULATION_COS_THETA_MIN = _sim_common.SIMULATION_COS_THETA_MIN

#: Names of the 12 state components, in order (as ``simulate_batch``'s messages use them).
STATE_NAMES = _sim_common.STATE_NAMES

__all__ = [
    "PAPER_X0",
    "PAPER_MOTOR_RPM",
    "PAPER_T_SPAN",
    "SIMULATION_COS_THETA_MIN",
    "STATE_NAMES",
    "SimulationResult",
    "RotationMatrixResult",
    "BatchResult",
    "Saturation",
    "BatchSaturation",
    "simulate",
    "simulate_rotation_matrix",
    "simulate_batch",
    "simulate_two_stage",
]
