"""Simulation: scenarios, Newmark kernels, the coupled and iterative interaction solvers."""

from pedsense.simulate.scenario import Scenario
from pedsense.simulate.solver import Simulation, simulate

__all__ = ["Scenario", "Simulation", "simulate"]
