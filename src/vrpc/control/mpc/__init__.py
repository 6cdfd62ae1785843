"""Convex model-predictive control of the stance forces on single-rigid-body dynamics."""

from vrpc.control.mpc.backends import (
    OsqpBackend,
    ProxsuiteBackend,
    QpBackend,
    QpResult,
    available_backends,
    make_backend,
)
from vrpc.control.mpc.convex import ConvexMpc, MpcSolution, solve
from vrpc.control.mpc.qp import QP, MpcConfig, MpcProblem, build_qp
from vrpc.control.mpc.srb import continuous_matrices, discretize, srb_dynamics

__all__ = [
    "QP",
    "ConvexMpc",
    "MpcConfig",
    "MpcProblem",
    "MpcSolution",
    "OsqpBackend",
    "ProxsuiteBackend",
    "QpBackend",
    "QpResult",
    "available_backends",
    "build_qp",
    "continuous_matrices",
    "discretize",
    "make_backend",
    "solve",
    "srb_dynamics",
]
