"""Local stability at an attractor: the paper's condition and the true linearisation.

The paper (Eq. 10-12) assumes that near the target only the attractor component acts, so
that f(x) ~ A (x - x*), and asks that the symmetric part (A + A^T)/2 be negative definite.
The other components still leak into the target, so we also report the eigenvalues of the
full Jacobian of f, |f(x*)|, and where the true equilibrium moved to.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import root

from shared.ds.gmr import GMRDynamics


@dataclass
class AttractorStability:
    attractor: list[float]
    component: int
    symmetric_eigenvalues: list[float]  # of (A + A^T)/2 of the attractor component
    paper_condition: bool  # Eq. 11-12: all of them strictly negative
    jacobian_eigenvalues_real: list[float]  # of df/dx at the equilibrium found
    jacobian_eigenvalues_imag: list[float]
    jacobian_stable: bool  # every real part strictly negative
    speed_at_attractor: float  # |f(x*)|, not zero because other components leak in
    equilibrium: list[float]  # the root of f nearest x*
    equilibrium_shift: float  # |equilibrium - x*|

    @property
    def locally_stable(self) -> bool:
        return self.paper_condition and self.jacobian_stable

    def to_dict(self) -> dict:
        return {**asdict(self), "locally_stable": self.locally_stable}


def symmetric_part_eigenvalues(A: np.ndarray) -> np.ndarray:
    return np.linalg.eigvalsh(0.5 * (A + A.T))


def find_equilibrium(dynamics: GMRDynamics, start: np.ndarray) -> np.ndarray:
    """The root of f nearest `start` (Newton-type, with the analytic Jacobian)."""
    solution = root(dynamics.velocity, start, jac=dynamics.jacobian, method="hybr")
    return solution.x if solution.success else np.asarray(start, dtype=float)


def check_attractor(dynamics: GMRDynamics, attractor: np.ndarray, component: int):
    """Both stability checks at one attractor, whose fixed component is `component`."""
    attractor = np.asarray(attractor, dtype=float)
    sym = symmetric_part_eigenvalues(dynamics.A[component])
    equilibrium = find_equilibrium(dynamics, attractor)
    eig = np.linalg.eigvals(dynamics.jacobian(equilibrium))
    return AttractorStability(
        attractor=attractor.tolist(),
        component=int(component),
        symmetric_eigenvalues=sym.tolist(),
        paper_condition=bool(np.all(sym < 0)),
        jacobian_eigenvalues_real=eig.real.tolist(),
        jacobian_eigenvalues_imag=eig.imag.tolist(),
        jacobian_stable=bool(np.all(eig.real < 0)),
        speed_at_attractor=float(np.linalg.norm(dynamics.velocity(attractor))),
        equilibrium=equilibrium.tolist(),
        equilibrium_shift=float(np.linalg.norm(equilibrium - attractor)),
    )
