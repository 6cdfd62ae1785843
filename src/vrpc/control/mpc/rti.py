"""One real-time iteration's QP: the equalities projected out, the dynamics condensed.

At each node ``k`` the linearised equalities of the NMPC (stance feet still, swing feet's
vertical speed), ``G_x δx_k + G_v δv_k + r_k = 0``, are solved for the joint velocities,
``δv_k = −G_v⁺ (G_x δx_k + r_k) + Z w_k`` with ``G_v⁺ = Q₁ R₁⁻ᵀ`` and ``Z = Q₂`` from the QR
decomposition ``G_vᵀ = Q R``; swing feet's forces are fixed at zero, so ``δu_k = K_k δx_k +
T_k w_k + t_k`` with the stance forces and ``w_k`` free. The linearised dynamics
``δx_{k+1} = A_k δx_k + B_k δu_k + d_k`` (``d_k`` the shooting defect) then give
``δx_{k+1} = (A_k + B_k K_k) δx_k + B_k T_k w_k + (B_k t_k + d_k)``, condensed from
``δx_0 = 0`` into ``δx = Γ W + c`` and ``δu = Ψ W + ψ``; the cost
``‖x̄ + δx − x_ref‖²_Q + ‖ū + δu − u_ref‖²_R`` becomes ``½ Wᵀ H W + gᵀ W`` and the friction
pyramid of each stance force ``f̄ + δf`` its only constraints.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from vrpc.control.mpc.centroidal import NU, NX

FArray = NDArray[np.float64]
_EYE3 = np.eye(3)


@dataclass(frozen=True, eq=False)
class CondensedQp:
    """The RTI's dense QP in the free variables (a :class:`~vrpc.control.mpc.backends.DenseQp`).

    Attributes:
        H: Hessian. g: Linear term. C: Friction rows. l: Lower bounds. u: Upper bounds.
        gamma: ``∂δx_{1…N}/∂W`` (24N, n). c: ``δx_{1…N}`` at ``W = 0`` (24N,).
        psi: ``∂δu_{0…N−1}/∂W`` (24N, n). psi0: ``δu`` at ``W = 0`` (24N,).
    """

    H: FArray
    g: FArray
    C: FArray
    l: FArray
    u: FArray
    gamma: FArray
    c: FArray
    psi: FArray
    psi0: FArray

    @property
    def n(self) -> int:
        """Number of variables."""
        return int(self.H.shape[0])

    @property
    def m(self) -> int:
        """Number of constraint rows."""
        return int(self.C.shape[0])


@dataclass
class Trajectory:
    """A linearisation point: states x_0…x_N (N + 1, 24), inputs (N, 24), contacts (N, 4).

    Attributes:
        t0: Time of node 0 [s].
        x: States.
        u: Inputs.
        contacts: Scheduled stance legs per node.
    """

    t0: float
    x: FArray  # (N + 1, 24)
    u: FArray  # (N, 24)
    contacts: NDArray[np.bool_] = field(default_factory=lambda: np.zeros((0, 4), dtype=bool))


@dataclass(frozen=True, eq=False)
class RtiWeights:
    """Diagonal cost weights of one iteration.

    Attributes:
        q: State weights over x_1…x_N (24N,).
        r: Input weights over u_0…u_{N−1} (24N,).
        w_swing_joint_vel: Weight of swing legs' joint velocities about their reference.
    """

    q: FArray
    r: FArray
    w_swing_joint_vel: float


@dataclass(frozen=True)
class FrictionBounds:
    """Friction pyramid and normal-force bounds of stance feet.

    Attributes:
        mu: Friction coefficient.
        fz_min_n: Smallest normal force [N].
        fz_max_n: Largest normal force [N].
    """

    mu: float
    fz_min_n: float
    fz_max_n: float


def _cone(mu: float) -> FArray:
    return np.array(
        [[1.0, 0.0, -mu], [-1.0, 0.0, -mu], [0.0, 1.0, -mu], [0.0, -1.0, -mu], [0.0, 0.0, 1.0]]
    )


def _force_slots(
    fslots: list[list[int]], offs: NDArray[np.int64]
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """QP columns of the stance forces and their rows in the stacked input vector."""
    cols, rows = [], []
    for k, stance in enumerate(fslots):
        for j, i in enumerate(stance):
            cols += [int(offs[k]) + 3 * j + a for a in range(3)]
            rows += [NU * k + 3 * i + a for a in range(3)]
    return np.asarray(cols, dtype=np.int64), np.asarray(rows, dtype=np.int64)


def condense(
    traj: Trajectory,
    lin: tuple[FArray, FArray, FArray, FArray, FArray, FArray],
    x_ref: FArray,
    u_ref: FArray,
    vz_ref: FArray,
    swing_v: FArray,
    weights: RtiWeights,
    bounds: FrictionBounds,
) -> CondensedQp:
    """The projected, condensed QP of one real-time iteration at ``traj`` (module docstring).

    Args:
        traj: The linearisation point (x_0 is the measured state).
        lin: :meth:`~vrpc.control.mpc.centroidal.CentroidalModel.linearise` at ``traj``.
        x_ref: State references for x_1…x_N (N, 24).
        u_ref: Input references (N, 24); swing legs' joint velocities are replaced here.
        vz_ref: Vertical velocity targets of swinging feet (N, 4) [m/s].
        swing_v: Velocity targets of swinging feet (N, 4, 3) [m/s].
        weights: Cost weights.
        bounds: Friction pyramid and normal-force bounds.
    """
    n = traj.u.shape[0]
    xn, a_mat, b_mat, vf, gx, gu = lin
    defects = xn - traj.x[1:]
    contacts = traj.contacts
    # per node: δu = K δx + T w + t; the equalities solved in groups of nodes with the same
    # contacts (batched QR of G_vᵀ: G_v⁺ = Q₁ R₁⁻ᵀ, null space Z = Q₂)
    pinvs: list[FArray] = [np.zeros(0)] * n
    zs: list[FArray] = [np.zeros(0)] * n
    rowss: list[list[int]] = [[]] * n
    groups: dict[tuple[bool, ...], list[int]] = {}
    for k in range(n):
        groups.setdefault(tuple(bool(c) for c in contacts[k]), []).append(k)
    for pattern, nodes in groups.items():
        rows = []
        for i in range(4):
            rows += [3 * i, 3 * i + 1, 3 * i + 2] if pattern[i] else [3 * i + 2]
        idx = np.asarray(nodes)
        g_v = gu[idx][:, rows, 12:24]
        q_mat, r_mat = np.linalg.qr(np.transpose(g_v, (0, 2, 1)), mode="complete")
        ne = len(rows)
        r_inv = np.linalg.inv(r_mat[:, :ne, :ne])
        pinv = q_mat[:, :, :ne] @ np.transpose(r_inv, (0, 2, 1))
        for j, k in enumerate(nodes):
            pinvs[k] = pinv[j]
            zs[k] = q_mat[j, :, ne:]
            rowss[k] = rows
    ks, ts, t0s, nws, fslots = [], [], [], [], []
    for k in range(n):
        rows = rowss[k]
        target = np.zeros(len(rows))
        for j, r_i in enumerate(rows):
            if r_i % 3 == 2 and not contacts[k, r_i // 3]:
                target[j] = vz_ref[k, r_i // 3]
        res = vf[k][rows] - target
        pinv, z_mat = pinvs[k], zs[k]
        stance = [i for i in range(4) if contacts[k, i]]
        nf = 3 * len(stance)
        nw = nf + z_mat.shape[1]
        kk = np.zeros((NU, NX))
        tt = np.zeros((NU, nw))
        t0 = np.zeros(NU)
        kk[12:24] = -pinv @ gx[k][rows]
        t0[12:24] = -pinv @ res
        for j, i in enumerate(stance):
            tt[3 * i : 3 * i + 3, 3 * j : 3 * j + 3] = _EYE3
        for i in range(4):
            if not contacts[k, i]:
                t0[3 * i : 3 * i + 3] = -traj.u[k, 3 * i : 3 * i + 3]
        tt[12:24, nf:] = z_mat
        ks.append(kk)
        ts.append(tt)
        t0s.append(t0)
        nws.append(nw)
        fslots.append(stance)
    offs = np.concatenate([[0], np.cumsum(nws)]).astype(int)
    nvar = int(offs[-1])
    gamma = np.zeros((NX * n, nvar))
    cvec = np.zeros(NX * n)
    psi = np.zeros((NU * n, nvar))
    psi0 = np.zeros(NU * n)
    g_prev = np.zeros((NX, nvar))
    c_prev = np.zeros(NX)  # δx_0 = 0: node 0 is linearised at the measured state
    for k in range(n):
        o0, o1 = int(offs[k]), int(offs[k + 1])
        bk = b_mat[k]
        su = slice(NU * k, NU * (k + 1))
        psi[su, :o0] = ks[k] @ g_prev[:, :o0]
        psi[su, o0:o1] = ts[k]
        psi0[su] = ks[k] @ c_prev + t0s[k]
        a_t = a_mat[k] + bk @ ks[k]
        sx = slice(NX * k, NX * (k + 1))
        gamma[sx, :o0] = a_t @ g_prev[:, :o0]
        gamma[sx, o0:o1] = bk @ ts[k]
        c_new = a_t @ c_prev + bk @ t0s[k] + defects[k]
        cvec[sx] = c_new
        g_prev, c_prev = gamma[sx], c_new
    # swing legs: joint velocities that carry the foot toward its foothold (the reference);
    # the foot's velocity is affine in the leg's joint velocities, v = v̄ + G (v_j − v̄_j)
    u_ref = u_ref.copy()
    r_w = weights.r.copy()
    sk, si = np.nonzero(~contacts)
    if len(sk):
        cols = 12 + 3 * si[:, None] + np.arange(3)[None, :]
        vrows = 3 * si[:, None] + np.arange(3)[None, :]
        g_blk = gu[sk[:, None, None], vrows[:, :, None], cols[:, None, :]]
        dv = swing_v[sk, si] - vf[sk[:, None], vrows]
        vj = traj.u[sk[:, None], cols] + np.linalg.solve(g_blk, dv[:, :, None])[:, :, 0]
        u_ref[sk[:, None], cols] = vj
        r_w[(NU * sk[:, None] + cols).ravel()] = weights.w_swing_joint_vel
    ex = traj.x[1:].reshape(-1) + cvec - x_ref.reshape(-1)
    eu = traj.u.reshape(-1) + psi0 - u_ref.reshape(-1)
    gq = gamma.T * weights.q[None, :]
    # inputs: forces enter Ψ through a selection (T), so only the joint-velocity rows need
    # the product; the stance-force rows add w_force on their own variables
    jrows = (NU * np.arange(n)[:, None] + 12 + np.arange(12)[None, :]).ravel()
    psi_j = psi[jrows]
    pr = psi_j.T * r_w[jrows][None, :]
    hess = gq @ gamma + pr @ psi_j
    grad = gq @ ex + pr @ eu[jrows]
    fcols, frows = _force_slots(fslots, offs)
    hess[fcols, fcols] += r_w[frows]
    grad[fcols] += r_w[frows] * eu[frows]
    hess[np.diag_indices(nvar)] += 1e-8
    # friction pyramid on f̄ + δf of each stance slot
    nrow = 5 * sum(len(s) for s in fslots)
    c_in = np.zeros((nrow, nvar))
    lo = np.zeros(nrow)
    hi = np.zeros(nrow)
    r0 = 0
    base_lo = np.array([-2.0 * bounds.mu * bounds.fz_max_n - 1.0] * 4 + [bounds.fz_min_n])
    base_hi = np.array([0.0] * 4 + [bounds.fz_max_n])
    cone = _cone(bounds.mu)
    for k in range(n):
        for j, i in enumerate(fslots[k]):
            col = int(offs[k]) + 3 * j
            c_in[r0 : r0 + 5, col : col + 3] = cone
            cf = cone @ traj.u[k, 3 * i : 3 * i + 3]
            lo[r0 : r0 + 5] = base_lo - cf
            hi[r0 : r0 + 5] = base_hi - cf
            r0 += 5
    return CondensedQp(hess, grad, c_in, lo, hi, gamma, cvec, psi, psi0)


__all__ = ["CondensedQp", "FrictionBounds", "RtiWeights", "Trajectory", "condense"]
