"""Tracking-controller simulation (computed torque, PID, mixing control, compliance).

Public API::

    RigidBodyModel, RigidBody, RTBModel            plant / controller models (models.py)
    inverse_dynamics, forward_dynamics, nonlinear_torque, inverse_dynamics_along
    Controller, RefState, PID, TorqueFunction      torque-level laws (controllers.py)
    ComputedTorque, OuterLoop, PDLaw               model-based law + acceleration-level hook
    pid_gains, computed_torque_gains, pid_closed_loop_poles
    simulate, SimulationResult, SimulationError    closed loop on solve_ivp (sim.py)
"""

from .controllers import (
    PID,
    ComputedTorque,
    Controller,
    OuterLoop,
    PDLaw,
    RefState,
    TorqueFunction,
    computed_torque_gains,
    pid_closed_loop_poles,
    pid_gains,
)
from .models import (
    RigidBody,
    RigidBodyModel,
    RTBModel,
    forward_dynamics,
    inverse_dynamics,
    inverse_dynamics_along,
    nonlinear_torque,
)
from .sim import SimulationError, SimulationResult, simulate

__all__ = ["PID", "ComputedTorque", "Controller", "OuterLoop", "PDLaw", "RefState",
           "TorqueFunction", "computed_torque_gains", "pid_closed_loop_poles", "pid_gains",
           "RigidBody", "RigidBodyModel", "RTBModel", "forward_dynamics", "inverse_dynamics",
           "inverse_dynamics_along", "nonlinear_torque", "SimulationError", "SimulationResult",
           "simulate"]
