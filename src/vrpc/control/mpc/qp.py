"""The convex MPC as a dense quadratic program: ``build_qp(problem, config, params) -> QP``.

Over a horizon of ``N`` steps of ``Δt`` the discrete model ``x_{k+1} = A_k x_k + B_k u_k``
(:mod:`vrpc.control.mpc.srb`) is condensed, ``X = A_qp x_0 + B_qp U``, and the QP

    minimise  ½ Uᵀ H U + gᵀ U,   H = 2 (B_qpᵀ Q B_qp + α I),   g = 2 B_qpᵀ Q (A_qp x_0 − X_ref)
    subject to  l ≤ C U ≤ u

is posed over the forces of the legs that are scheduled in stance only (swing legs' forces are
zero and not variables). Each stance force ``f = (f_x, f_y, f_z)`` is kept in the friction pyramid
and between normal-force limits:

    |f_x| ≤ μ f_z,   |f_y| ≤ μ f_z,   f_min ≤ f_z ≤ f_max.

Written as four rows ``±f_{x,y} − μ f_z ≤ 0`` (with the finite lower bound ``−2 μ f_max`` they
imply) and one row ``f_z ∈ [f_min, f_max]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from vrpc.control.legs import RobotParams
from vrpc.control.mpc.srb import NU, NX, continuous_matrices, discretize
from vrpc.control.rotation import euler_zyx_to_matrix, rot_z
from vrpc.errors import ControlError

FArray = NDArray[np.float64]


def _default_state_weights() -> tuple[float, ...]:
    # roll, pitch, yaw, x, y, z, ωx, ωy, ωz, vx, vy, vz, g
    return (40.0, 40.0, 10.0, 2.0, 2.0, 60.0, 0.5, 0.5, 0.5, 6.0, 6.0, 1.0, 0.0)


@dataclass(frozen=True)
class MpcConfig:
    """Convex-MPC settings.

    Attributes:
        horizon: Number of steps N.
        dt_s: Step length Δt [s].
        mu: Friction coefficient of the pyramid.
        fz_min_n: Smallest normal force of a stance foot [N].
        fz_max_n: Largest normal force of a stance foot [N].
        state_weights: Diagonal of Q, order (roll, pitch, yaw, x, y, z, ωx, ωy, ωz, vx, vy, vz, g).
        force_weight: α, the weight on each squared force component [1/N²].
    """

    horizon: int = 10
    dt_s: float = 0.03
    mu: float = 0.6
    fz_min_n: float = 2.0
    fz_max_n: float = 160.0
    state_weights: tuple[float, ...] = field(default_factory=_default_state_weights)
    force_weight: float = 2e-5

    def __post_init__(self) -> None:
        if self.horizon < 1 or self.dt_s <= 0.0:
            raise ControlError("MPC horizon and step must be positive")
        if len(self.state_weights) != NX:
            raise ControlError(f"MPC state_weights needs {NX} values")


@dataclass(frozen=True, eq=False)
class MpcProblem:
    """What one MPC solve is about.

    Attributes:
        x0: Current state (13,).
        x_ref: Reference states for steps 1…N, shape (N, 13).
        contacts: Scheduled contact of each leg during each step, shape (N, 4).
        feet: Foot positions relative to the CoM, world frame, during each step,
            shape (N, 4, 3) [m].
        yaw: Yaw used for each step's model, shape (N,) [rad].
    """

    x0: FArray
    x_ref: FArray
    contacts: NDArray[np.bool_]
    feet: FArray
    yaw: FArray


@dataclass(frozen=True, eq=False)
class QP:
    """A dense QP ``min ½xᵀHx + gᵀx  s.t.  l ≤ Cx ≤ u``, with how to read its solution.

    Attributes:
        H: Hessian (n, n).
        g: Linear term (n,).
        C: Constraint matrix (m, n).
        l: Lower bounds (m,).
        u: Upper bounds (m,).
        slots: ``(step, leg)`` of each 3-vector of variables, shape (n/3, 2).
        horizon: N.
        A_qp: Condensed free response (13N, 13).
        B_qp: Condensed input response for the variables (13N, n).
        x0: The initial state (13,).
    """

    H: FArray
    g: FArray
    C: FArray
    l: FArray
    u: FArray
    slots: NDArray[np.int64]
    horizon: int
    A_qp: FArray
    B_qp: FArray
    x0: FArray

    @property
    def n(self) -> int:
        """Number of variables."""
        return int(self.H.shape[0])

    @property
    def m(self) -> int:
        """Number of constraint rows."""
        return int(self.C.shape[0])

    def forces(self, sol: FArray) -> FArray:
        """Scatter a solution vector into forces of shape (N, 4, 3) [N] (zero for swing legs)."""
        out = np.zeros((self.horizon, 4, 3))
        if len(self.slots):
            out[self.slots[:, 0], self.slots[:, 1]] = sol.reshape(-1, 3)
        return out

    def gather(self, forces: FArray) -> FArray:
        """The variable vector of forces of shape (N, 4, 3) (the inverse of :meth:`forces`)."""
        if not len(self.slots):
            return np.zeros(0)
        return np.asarray(forces[self.slots[:, 0], self.slots[:, 1]].reshape(-1), dtype=float)

    def predict(self, sol: FArray) -> FArray:
        """Predicted states for steps 1…N, shape (N, 13)."""
        return (self.A_qp @ self.x0 + self.B_qp @ sol).reshape(self.horizon, NX)


def condense(problem: MpcProblem, config: MpcConfig, params: RobotParams) -> tuple[FArray, FArray]:
    """``(A_qp, B_full)`` with ``X = A_qp x0 + B_full U_full`` over all 12·N force components.

    Uses the closed forms of :func:`~vrpc.control.mpc.srb.discretize` applied to
    :func:`~vrpc.control.mpc.srb.continuous_matrices` (checked against them in the tests), with
    the world inertia of step k rotated by the reference yaw change.
    """
    n, dt = config.horizon, config.dt_s
    inertia = params.inertia_matrix()
    rpy0 = problem.x0[0:3]
    r0 = euler_zyx_to_matrix(rpy0)
    iw0_inv = np.linalg.inv(r0 @ inertia @ r0.T)
    a_qp = np.zeros((NX * n, NX))
    b_full = np.zeros((NX * n, NU * n))
    a_prev = np.eye(NX)
    h2 = dt * dt / 2.0
    eye_m = np.tile(np.eye(3), 4) / params.mass_kg
    ad = np.eye(NX)
    ad[3:6, 9:12] = np.eye(3) * dt
    ad[11, 12] = -dt
    ad[5, 12] = -h2
    sk = np.zeros((3, NU))
    bd = np.zeros((NX, NU))
    bd[9:12] = eye_m * dt
    bd[3:6] = eye_m * h2
    yaw0 = float(rpy0[2])
    for k in range(n):
        yaw = float(problem.yaw[k])
        rz = rot_z(yaw)
        dz = rot_z(yaw - yaw0)
        iw_inv = dz @ iw0_inv @ dz.T  # inverse of the yaw-rotated world inertia
        ad[0:3, 6:9] = rz.T * dt
        f = problem.feet[k]
        for i in range(4):
            x, y, z = f[i]
            c = 3 * i
            sk[0, c + 1], sk[0, c + 2] = -z, y
            sk[1, c], sk[1, c + 2] = z, -x
            sk[2, c], sk[2, c + 1] = -y, x
        bw = iw_inv @ sk  # ω̇ per unit force
        bd[6:9] = bw * dt
        bd[0:3] = (rz.T @ bw) * h2
        rows = slice(NX * k, NX * (k + 1))
        a_prev = ad @ a_prev
        a_qp[rows] = a_prev
        if k > 0:
            prev = slice(NX * (k - 1), NX * k)
            b_full[rows, : NU * k] = ad @ b_full[prev, : NU * k]
        b_full[rows, NU * k : NU * (k + 1)] = bd
    return a_qp, b_full


def condense_reference(
    problem: MpcProblem, config: MpcConfig, params: RobotParams
) -> tuple[FArray, FArray]:
    """:func:`condense` written plainly from the generic model functions (for tests).

    ``B_full[k, j] = A_k A_{k−1} ⋯ A_{j+1} B_j`` and ``A_qp[k] = A_k ⋯ A_0``.
    """
    n = config.horizon
    inertia = params.inertia_matrix()
    rpy = problem.x0[0:3]
    ads, bds = [], []
    for k in range(n):
        rpy_k = np.array([rpy[0], rpy[1], problem.yaw[k]])
        ac, bc = continuous_matrices(rpy_k, problem.feet[k], params.mass_kg, inertia)
        ad, bd = discretize(ac, bc, config.dt_s)
        ads.append(ad)
        bds.append(bd)
    a_qp = np.zeros((NX * n, NX))
    b_full = np.zeros((NX * n, NU * n))
    for k in range(n):
        prod = np.eye(NX)
        for kk in range(k + 1):
            prod = ads[kk] @ prod
        a_qp[NX * k : NX * (k + 1)] = prod
        for j in range(k + 1):
            blk = bds[j]
            for kk in range(j + 1, k + 1):
                blk = ads[kk] @ blk
            b_full[NX * k : NX * (k + 1), NU * j : NU * (j + 1)] = blk
    return a_qp, b_full


def build_qp(problem: MpcProblem, config: MpcConfig, params: RobotParams) -> QP:
    """Pose the condensed convex-MPC QP over the stance legs' forces (see the module docstring)."""
    n = config.horizon
    if problem.x_ref.shape != (n, NX) or problem.contacts.shape != (n, 4):
        raise ControlError(f"MPC problem shapes do not match the horizon {n}")
    a_qp, b_full = condense(problem, config, params)
    slots = np.argwhere(problem.contacts)  # rows (step, leg), step-major
    cols = (NU * slots[:, 0] + 3 * slots[:, 1])[:, None] + np.arange(3)[None, :]
    cols = cols.reshape(-1)
    b = b_full[:, cols]
    q = np.tile(np.asarray(config.state_weights, dtype=float), n)
    bq = b.T * q[None, :]
    h = 2.0 * (bq @ b + config.force_weight * np.eye(len(cols)))
    err0 = a_qp @ problem.x0 - problem.x_ref.reshape(-1)
    g = 2.0 * (bq @ err0)
    nf = len(slots)
    mu, fmax = config.mu, config.fz_max_n
    block = np.array(
        [[1.0, 0.0, -mu], [-1.0, 0.0, -mu], [0.0, 1.0, -mu], [0.0, -1.0, -mu], [0.0, 0.0, 1.0]]
    )
    c = np.zeros((5 * nf, 3 * nf))
    for i in range(nf):
        c[5 * i : 5 * i + 5, 3 * i : 3 * i + 3] = block
    lo = np.tile([-2.0 * mu * fmax - 1.0] * 4 + [config.fz_min_n], nf)
    hi = np.tile([0.0] * 4 + [fmax], nf)
    return QP(
        H=h,
        g=g,
        C=c,
        l=lo,
        u=hi,
        slots=slots.astype(np.int64),
        horizon=n,
        A_qp=a_qp,
        B_qp=b,
        x0=problem.x0.copy(),
    )


__all__ = ["QP", "MpcConfig", "MpcProblem", "build_qp", "condense", "condense_reference"]
