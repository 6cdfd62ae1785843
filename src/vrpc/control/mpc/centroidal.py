"""The paper's centroidal model of a quadruped, written in CasADi for exact derivatives.

State ``x ∈ R²⁴`` and input ``u ∈ R²⁴`` as in the V-RPC paper (eq. 1, after Farshidian et al.'s
switched-system NMPC and Sleiman et al.'s unified MPC): ``x = (h_com, q_b, q_j)`` with the
centroidal momentum normalised by the mass, ``h_com = (v_G, L_G/m)`` (CoM velocity [m/s] and
angular momentum about the CoM per unit mass [m²/s], world frame), the base coordinates
``q_b = (p, Θ)`` (trunk origin [m], ZYX Euler angles roll, pitch, yaw [rad]) and the joint angles
``q_j`` [rad]; ``u = (f_c, v_j)``, the four feet's contact forces on the robot (world frame [N])
and the joint velocities [rad/s].

The dynamics (1c) are the centroidal dynamics

    v̇_G = Σ f_i / m + g,      L̇_G/m = Σ (p_i − p_G) × f_i / m,      q̇_j = v_j,
    ṗ = v_G − ω × (R c) − R ∂c/∂q_j v_j,   Θ̇ = E(Θ)⁻¹ ω,
    ω = R I_c⁻¹ (m Rᵀ L_G/m − h_j(q_j, v_j)),

which invert the centroidal momentum matrix for the base velocity: ``c(q_j)`` is the CoM in the
trunk frame, ``I_c(q_j)`` the locked (composite) inertia about it, ``h_j`` the angular momentum
about the CoM that the joints' motion alone carries (trunk frame), ``p_i`` the contact point of
foot ``i`` (the foot sphere's lowest point) and ``E(Θ)`` the Euler-rate matrix, ``ω = E Θ̇``. All
are built from the body's rigid-body tree (masses, inertias, joint axes; :func:`tree_from_mujoco`),
so nothing is lumped (OCS2 calls this the full centroidal dynamics); ``model="srbd"`` freezes
``c`` and ``I_c`` at the standing pose and drops ``h_j`` (OCS2's single-rigid-body variant).

Discretised by symplectic Euler over a step ``Δt``: the momentum first, then the coordinates from
the new momentum. :class:`CentroidalModel` returns the step and its Jacobians, and the foot
velocities with theirs, from CasADi functions evaluated over the whole horizon in one call.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import mujoco
import numpy as np
from numpy.typing import NDArray

from vrpc.errors import ControlError, DependencyNotInstalled

FArray = NDArray[np.float64]
NX = 24
NU = 24
GRAVITY = 9.81
ModelKind = Literal["centroidal", "srbd"]
CompileMode = Literal["auto", "c", "vm"]


def _casadi() -> Any:
    try:
        import casadi
    except ImportError as exc:
        raise DependencyNotInstalled("the nonlinear MPC", "nmpc") from exc
    return casadi


@dataclass(frozen=True)
class Link:
    """One rigid body of the legs' tree, in its parent's frame.

    Attributes:
        parent: Index of the parent link, ``-1`` for a child of the trunk.
        pos: Origin in the parent's frame [m].
        axis: Hinge axis in the link's frame, or ``None`` for a fixed link.
        joint: Index of the joint in controller order (0…11), ``-1`` when fixed.
        mass: Mass [kg].
        com: Centre of mass in the link's frame [m].
        inertia: Rotational inertia about the CoM in the link's frame (3, 3) [kg·m²].
    """

    parent: int
    pos: tuple[float, float, float]
    axis: tuple[float, float, float] | None
    joint: int
    mass: float
    com: tuple[float, float, float]
    inertia: tuple[tuple[float, ...], ...]


@dataclass(frozen=True)
class RigidBodyTree:
    """A trunk with legs of hinge joints, as the centroidal model needs it.

    Attributes:
        trunk_mass: Trunk mass [kg].
        trunk_com: Trunk CoM in the trunk frame [m].
        trunk_inertia: Trunk inertia about its CoM, trunk frame (3, 3) [kg·m²].
        links: The legs' links, parents before children.
        feet: Index of each foot link in ``links`` (4).
        foot_radius_m: Radius of the foot spheres [m].
    """

    trunk_mass: float
    trunk_com: tuple[float, float, float]
    trunk_inertia: tuple[tuple[float, ...], ...]
    links: tuple[Link, ...]
    feet: tuple[int, int, int, int]
    foot_radius_m: float

    @property
    def mass(self) -> float:
        """Total mass [kg]."""
        return self.trunk_mass + sum(lk.mass for lk in self.links)


def _body_inertia(model: mujoco.MjModel, b: int) -> FArray:
    q = np.asarray(model.body_iquat[b], dtype=float)
    r = np.empty(9)
    mujoco.mju_quat2Mat(r, q)
    rr = r.reshape(3, 3)
    return np.asarray(rr @ np.diag(model.body_inertia[b]) @ rr.T)


def tree_from_mujoco(
    model: mujoco.MjModel, trunk: str, joint_names: list[str] | tuple[str, ...], feet: list[str]
) -> RigidBodyTree:
    """The :class:`RigidBodyTree` of a MuJoCo model (hinge joints at body origins, no body quats).

    Raises:
        ControlError: A body under the trunk is rotated, has a joint away from its origin or a
            joint that is not a hinge.
    """
    tid = int(model.body(trunk).id)
    jnames = list(joint_names)
    index: dict[int, int] = {}
    links: list[Link] = []
    for b in range(model.nbody):
        p, under = b, False
        while p > 0:
            p = int(model.body_parentid[p])
            if p == tid:
                under = True
                break
        if not under:
            continue
        if not np.allclose(model.body_quat[b], (1.0, 0.0, 0.0, 0.0)):
            raise ControlError(f"centroidal model: body {model.body(b).name!r} is rotated")
        axis: tuple[float, float, float] | None = None
        joint = -1
        nj = int(model.body_jntnum[b])
        if nj > 1:
            raise ControlError(f"centroidal model: body {model.body(b).name!r} has {nj} joints")
        if nj == 1:
            j = int(model.body_jntadr[b])
            if model.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE or np.any(model.jnt_pos[j]):
                raise ControlError(f"centroidal model: joint {model.joint(j).name!r} unsupported")
            ax = model.jnt_axis[j]
            axis = (float(ax[0]), float(ax[1]), float(ax[2]))
            joint = jnames.index(model.joint(j).name)
        parent = int(model.body_parentid[b])
        inertia = _body_inertia(model, b)
        index[b] = len(links)
        links.append(
            Link(
                parent=index.get(parent, -1),
                pos=tuple(float(v) for v in model.body_pos[b]),  # type: ignore[arg-type]
                axis=axis,
                joint=joint,
                mass=float(model.body_mass[b]),
                com=tuple(float(v) for v in model.body_ipos[b]),  # type: ignore[arg-type]
                inertia=tuple(tuple(float(v) for v in row) for row in inertia),
            )
        )
    foot_idx = tuple(index[int(model.body(f).id)] for f in feet)
    radius = 0.02
    for g in range(model.ngeom):
        if int(model.geom_bodyid[g]) == int(model.body(feet[0]).id):
            radius = float(model.geom_size[g][0])
    ti = _body_inertia(model, tid)
    return RigidBodyTree(
        trunk_mass=float(model.body_mass[tid]),
        trunk_com=tuple(float(v) for v in model.body_ipos[tid]),  # type: ignore[arg-type]
        trunk_inertia=tuple(tuple(float(v) for v in row) for row in ti),
        links=tuple(links),
        feet=(foot_idx[0], foot_idx[1], foot_idx[2], foot_idx[3]),
        foot_radius_m=radius,
    )


def _rot_axis(ca: Any, axis: tuple[float, float, float], a: Any) -> Any:
    """CasADi rotation about a unit ``axis`` by angle ``a`` (Rodrigues)."""
    ax, ay, az = axis
    k = ca.SX(np.array([[0.0, -az, ay], [az, 0.0, -ax], [-ay, ax, 0.0]]))
    return ca.SX.eye(3) + ca.sin(a) * k + (1.0 - ca.cos(a)) * (k @ k)


def _skew(ca: Any, v: Any) -> Any:
    return ca.vertcat(
        ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]), ca.horzcat(-v[1], v[0], 0)
    )


def _euler_rot(ca: Any, th: Any) -> Any:
    r, p, y = th[0], th[1], th[2]
    cr, sr, cp, sp, cy, sy = ca.cos(r), ca.sin(r), ca.cos(p), ca.sin(p), ca.cos(y), ca.sin(y)
    rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, cr, -sr), ca.horzcat(0, sr, cr))
    ry = ca.vertcat(ca.horzcat(cp, 0, sp), ca.horzcat(0, 1, 0), ca.horzcat(-sp, 0, cp))
    rz = ca.vertcat(ca.horzcat(cy, -sy, 0), ca.horzcat(sy, cy, 0), ca.horzcat(0, 0, 1))
    return rz @ ry @ rx


def _euler_rate_inv(ca: Any, th: Any, w: Any) -> Any:
    """``Θ̇ = E(Θ)⁻¹ ω`` for ZYX angles, ``ω`` in the world frame."""
    p, y = th[1], th[2]
    cp, sp, cy, sy = ca.cos(p), ca.sin(p), ca.cos(y), ca.sin(y)
    # E = [[cy cp, −sy, 0], [sy cp, cy, 0], [−sp, 0, 1]]
    wx, wy, wz = w[0], w[1], w[2]
    rdot = (cy * wx + sy * wy) / cp
    pdot = -sy * wx + cy * wy
    ydot = wz + sp * rdot
    return ca.vertcat(rdot, pdot, ydot)


def _cache_dir() -> Path:
    root = os.environ.get("VRPC_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "vrpc"
    )
    return Path(root) / "casadi"


class _Evaluator:
    """Evaluates a two-input CasADi function with one dense output, returned as a numpy array."""

    def __init__(self, fn: Any) -> None:
        self.fn = fn
        self.rows = int(fn.size1_out(0))
        self.cols = int(fn.size2_out(0))

    def __call__(self, xs: FArray, us: FArray) -> FArray:
        """The output (rows, cols) for inputs given row-per-node, (N, 24) each."""
        out = self.fn(xs.T, us.T)
        return np.asarray(out.full()).reshape(self.rows, self.cols)


class _CompiledEvaluator(_Evaluator):
    """The same, calling CasADi's generated C code in a shared library through ``ctypes``.

    CasADi's own call converts its results element by element (about 0.6 ms for the NMPC's
    derivatives); the C entry point ``int f(const double** arg, double** res, casadi_int* iw,
    double* w, int mem)`` writes straight into numpy's buffers.
    """

    def __init__(self, fn: Any, lib: Path) -> None:
        super().__init__(fn)
        name = fn.name()
        self._lib = ctypes.CDLL(str(lib))
        self._f = getattr(self._lib, name)
        ci = ctypes.c_longlong
        sizes = [ci() for _ in range(4)]
        getattr(self._lib, name + "_work")(*[ctypes.byref(v) for v in sizes])
        n_arg, n_res, n_iw, n_w = (int(v.value) for v in sizes)
        self._iw = (ci * max(n_iw, 1))()
        self._w = np.zeros(max(n_w, 1))
        self._args = (ctypes.c_void_p * max(n_arg, 2))()
        self._res = (ctypes.c_void_p * max(n_res, 1))()
        self._out = np.zeros(self.rows * self.cols)
        self._res[0] = self._out.ctypes.data
        checkout = getattr(self._lib, name + "_checkout", None)
        self._mem = int(checkout()) if checkout is not None else 0
        self._f.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p,
                            ctypes.c_void_p, ctypes.c_int]

    def __call__(self, xs: FArray, us: FArray) -> FArray:
        """See :class:`_Evaluator`."""
        x = np.ascontiguousarray(xs, dtype=float)
        u = np.ascontiguousarray(us, dtype=float)
        self._args[0] = x.ctypes.data
        self._args[1] = u.ctypes.data
        code = self._f(self._args, self._res, self._iw, self._w.ctypes.data, self._mem)
        if code != 0:
            raise ControlError(f"the NMPC's derivative code returned {code}")
        return self._out.reshape(self.cols, self.rows).T.copy()


def _compiled(ca: Any, fn: Any, mode: CompileMode) -> _Evaluator:
    """An evaluator of ``fn``: its C code compiled with the system's compiler, or CasADi's VM.

    The C code CasADi generates is hashed; the library is built once per hash into
    ``$VRPC_CACHE/casadi`` (default ``~/.cache/vrpc/casadi``). Without a compiler (or when the
    build fails) ``"auto"`` falls back to CasADi's virtual machine.

    Raises:
        ControlError: ``mode="c"`` and no library could be built.
    """
    if mode == "vm":
        return _Evaluator(fn)
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        if mode == "c":
            raise ControlError("no C compiler found to compile the NMPC's derivatives")
        return _Evaluator(fn)
    name = fn.name()
    with tempfile.TemporaryDirectory() as tmp:
        gen = ca.CodeGenerator(name + ".c", {"with_header": False})
        gen.add(fn)
        gen.generate(tmp + os.sep)
        src = Path(tmp) / (name + ".c")
        digest = hashlib.sha1(src.read_bytes()).hexdigest()[:16]
        lib = _cache_dir() / f"{name}_{digest}.so"
        if not lib.exists():
            lib.parent.mkdir(parents=True, exist_ok=True)
            part = lib.with_suffix(f".{os.getpid()}.tmp")
            cmd = [cc, "-O1", "-shared", "-fPIC", str(src), "-o", str(part), "-lm"]
            done = subprocess.run(cmd, capture_output=True, check=False)
            if done.returncode != 0 or not part.exists():
                if mode == "c":
                    raise ControlError(f"compiling the NMPC's derivatives failed: {done.stderr!r}")
                return _Evaluator(fn)
            part.replace(lib)
    return _CompiledEvaluator(fn, lib)


class CentroidalModel:
    """The centroidal dynamics and the feet's kinematics as CasADi functions (module docstring).

    Args:
        tree: The body's rigid-body tree.
        dt_s: Discretisation step Δt [s].
        horizon: Number of steps the mapped functions evaluate at once.
        kind: ``"centroidal"`` (full) or ``"srbd"`` (frozen inertia, no joint momentum).
        q_nominal: Joint angles (12,) at which ``"srbd"`` freezes the CoM and inertia [rad].
        compile: ``"auto"`` compiles the derivative code with the system's C compiler when there
            is one (cached, see :func:`_compiled`), else evaluates it in CasADi's virtual
            machine (several times slower); ``"vm"`` never compiles; ``"c"`` must compile.
    """

    def __init__(
        self,
        tree: RigidBodyTree,
        dt_s: float,
        horizon: int,
        kind: ModelKind = "centroidal",
        q_nominal: FArray | None = None,
        compile: CompileMode = "auto",
    ) -> None:
        ca = _casadi()
        self.tree = tree
        self.dt_s = dt_s
        self.horizon = horizon
        self.kind = kind
        self.mass = tree.mass
        x = ca.SX.sym("x", NX)
        u = ca.SX.sym("u", NU)
        qj = x[12:24]
        vj = u[12:24]
        c, ic, dc, hj, feet_b, feet_v = self._kinematics(ca, qj, vj)
        if kind == "srbd":
            qn = np.zeros(12) if q_nominal is None else np.asarray(q_nominal, dtype=float)
            cf = ca.Function("cf", [qj], [c, ic])
            c0, ic0 = cf(qn)
            c, ic = ca.SX(c0), ca.SX(ic0)
            dc = ca.SX.zeros(3)
            hj = ca.SX.zeros(3)
        m = self.mass
        vg, lg, p, th = x[0:3], x[3:6], x[6:9], x[9:12]
        f = ca.reshape(u[0:12], 3, 4)
        rot = _euler_rot(ca, th)
        # momentum rates
        pg = p + rot @ c
        fsum = f[:, 0] + f[:, 1] + f[:, 2] + f[:, 3]
        torque = ca.SX.zeros(3)
        rad = tree.foot_radius_m
        for i in range(4):
            pc = p + rot @ feet_b[i] - ca.vertcat(0, 0, rad)
            torque += ca.cross(pc - pg, f[:, i])
        vg_next = vg + dt_s * (fsum / m + ca.vertcat(0, 0, -GRAVITY))
        lg_next = lg + dt_s * torque / m
        # base velocity from the new momentum (symplectic Euler)
        omega = rot @ ca.solve(ic, m * (rot.T @ lg_next) - hj)
        vbase = vg_next - ca.cross(omega, rot @ c) - rot @ dc
        p_next = p + dt_s * vbase
        th_next = th + dt_s * _euler_rate_inv(ca, th, omega)
        qj_next = qj + dt_s * vj
        xn = ca.vertcat(vg_next, lg_next, p_next, th_next, qj_next)
        # foot-centre velocities in the world (for the stance and swing constraints), at x, u
        omega0 = rot @ ca.solve(ic, m * (rot.T @ lg) - hj)
        vbase0 = vg - ca.cross(omega0, rot @ c) - rot @ dc
        vf = []
        pf = []
        for i in range(4):
            rel = rot @ feet_b[i]
            vf.append(vbase0 + ca.cross(omega0, rel) + rot @ feet_v[i])
            pf.append(p + rel)
        vfeet = ca.vertcat(*vf)
        outs = [xn, ca.jacobian(xn, x), ca.jacobian(xn, u)]
        outs += [vfeet, ca.jacobian(vfeet, x), ca.jacobian(vfeet, u), ca.vertcat(*pf)]
        flat = ca.vertcat(*[ca.vec(ca.densify(o)) for o in outs])
        lin = ca.Function("vrpc_centroidal_" + kind, [x, u], [flat], {"cse": True})
        self.lin_fn = lin
        self._compile: CompileMode = compile
        self._lin = _compiled(ca, lin.map(horizon), compile)
        self._sizes = [(int(o.shape[0]), int(o.shape[1])) for o in outs]
        self.last_feet = np.zeros((horizon, 12))
        # the momentum of a measured state, and the feet's positions
        vb = ca.SX.sym("vb", 3)
        wb = ca.SX.sym("w", 3)
        lin = vb + ca.cross(wb, rot @ c) + rot @ dc
        ang = rot @ (ic @ (rot.T @ wb) + hj) / m
        self.momentum_fn = ca.Function("momentum", [x, u, vb, wb], [ca.vertcat(lin, ang)])
        self.feet_pos_fn = ca.Function("feet_pos", [x], [ca.vertcat(*pf)])
        self.com_fn = ca.Function("com", [x], [pg, ic])

    def _kinematics(
        self, ca: Any, qj: Any, vj: Any
    ) -> tuple[Any, Any, Any, Any, list[Any], list[Any]]:
        """CoM ``c``, locked inertia ``I_c``, ``ċ`` from the joints, ``h_j``; feet and their speeds.

        Everything in the trunk frame, as functions of the joint angles (and velocities).
        """
        tree = self.tree
        rots: list[Any] = []
        poss: list[Any] = []
        omegas: list[Any] = []  # angular velocity relative to the trunk, trunk frame
        for lk in tree.links:
            if lk.parent < 0:
                r_p, p_p, w_p = ca.SX.eye(3), ca.SX.zeros(3), ca.SX.zeros(3)
            else:
                r_p, p_p, w_p = rots[lk.parent], poss[lk.parent], omegas[lk.parent]
            origin = p_p + r_p @ ca.SX(np.asarray(lk.pos))
            if lk.axis is not None:
                a = qj[lk.joint]
                r = r_p @ _rot_axis(ca, lk.axis, a)
                w = w_p + r @ ca.SX(np.asarray(lk.axis)) * vj[lk.joint]
            else:
                r, w = r_p, w_p
            rots.append(r)
            poss.append(origin)
            omegas.append(w)
        m = tree.mass
        coms = [poss[i] + rots[i] @ ca.SX(np.asarray(lk.com)) for i, lk in enumerate(tree.links)]
        c = ca.SX(np.asarray(tree.trunk_com)) * tree.trunk_mass
        for i, lk in enumerate(tree.links):
            c += lk.mass * coms[i]
        c = c / m
        def parallel(mass: float, d: Any) -> Any:
            return mass * (ca.dot(d, d) * ca.SX.eye(3) - d @ d.T)

        ic = ca.SX(np.asarray(tree.trunk_inertia)) + parallel(
            tree.trunk_mass, ca.SX(np.asarray(tree.trunk_com)) - c
        )
        for i, lk in enumerate(tree.links):
            ib = rots[i] @ ca.SX(np.asarray(lk.inertia)) @ rots[i].T
            ic += ib + parallel(lk.mass, coms[i] - c)
        dc = ca.jtimes(c, qj, vj)
        hj = ca.SX.zeros(3)
        for i, lk in enumerate(tree.links):
            ib = rots[i] @ ca.SX(np.asarray(lk.inertia)) @ rots[i].T
            vcom = ca.jtimes(coms[i], qj, vj)
            hj += ib @ omegas[i] + lk.mass * ca.cross(coms[i] - c, vcom)
        feet_b = [poss[f] for f in tree.feet]
        feet_v = [ca.jtimes(poss[f], qj, vj) for f in tree.feet]
        return c, ic, dc, hj, feet_b, feet_v

    # ------------------------------------------------------------------ numeric
    def linearise(
        self, xs: FArray, us: FArray
    ) -> tuple[FArray, FArray, FArray, FArray, FArray, FArray]:
        """Steps, foot velocities and their Jacobians at ``N`` nodes ``(xs, us)`` (N, 24) each.

        Returns:
            ``(x_next (N, 24), A (N, 24, 24), B (N, 24, 24), v_feet (N, 12), Gx (N, 12, 24),
            Gu (N, 12, 24))``; the foot-centre positions at the nodes (N, 12) [m] are left in
            :attr:`last_feet`.
        """
        n = xs.shape[0]
        if n != self._lin.cols:
            self._lin = _compiled(_casadi(), self.lin_fn.map(n), self._compile)
        flat = self._lin(xs, us)  # (rows, N): each column one node's outputs, vec'd
        parts = []
        row = 0
        for r, c in self._sizes:
            blk = flat[row : row + r * c].T.reshape(n, c, r).transpose(0, 2, 1)
            parts.append(blk[:, :, 0] if c == 1 else blk)
            row += r * c
        self.last_feet = parts[6]
        return parts[0], parts[1], parts[2], parts[3], parts[4], parts[5]

    def momentum(self, x: FArray, vj: FArray, v_base: FArray, omega: FArray) -> FArray:
        """Normalised centroidal momentum ``(v_G, L_G/m)`` of a measured state (6,)."""
        u = np.concatenate([np.zeros(12), vj])
        return np.asarray(self.momentum_fn(x, u, v_base, omega)).reshape(6)

    def feet_positions(self, x: FArray) -> FArray:
        """Foot-centre positions in the world (4, 3) [m]."""
        return np.asarray(self.feet_pos_fn(x)).reshape(4, 3)


__all__ = ["NU", "NX", "CentroidalModel", "Link", "ModelKind", "RigidBodyTree", "tree_from_mujoco"]
