"""The whole legged controller: gait clock, contact-force planner, stance and swing legs, modes.

:class:`LocomotionController` turns a measured :class:`~vrpc.control.planner.RobotState` into 12
joint torques at the physics rate. In ``"locomotion"`` mode it advances the
:class:`~vrpc.control.scheduler.GaitScheduler`, replans stance forces with a
:class:`~vrpc.control.planner.ContactForcePlanner` (the convex MPC by default) every
``mpc_period_s``, maps them to joint torques ``τ = −Jᵀ Rᵀ f`` (``f`` is the force *on* the robot,
so the leg pushes with ``−f``), and drives swing feet along
:class:`~vrpc.control.swing.SwingTrajectory` paths with a Cartesian PD, ``τ = Jᵀ Rᵀ F``.

Other modes: ``"stand_up"`` and ``"lie_down"`` interpolate the joints to the standing or folded
pose under joint PD; ``"lying"`` holds the folded pose; ``"fallen"`` is entered when the trunk is
lower than ``fall_height_m`` above the ground or tilted beyond ``fall_tilt_rad``, and leads to
lying down and standing up again (reported as events).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from numpy.typing import NDArray

from vrpc.control.footholds import plan_footholds
from vrpc.control.gait import Gait, get_gait
from vrpc.control.leg_torque import stance_torque, swing_torque
from vrpc.control.legs import RobotParams, stand_feedforward
from vrpc.control.locomotion_types import (
    CommandClampedWarning,
    ControlOutput,
    LocomotionConfig,
    Mode,
)
from vrpc.control.mpc.convex import ConvexMpc
from vrpc.control.planner import (
    ContactForcePlanner,
    ForcePlan,
    PlannerRequest,
    RobotState,
    forces_at,
)
from vrpc.control.rotation import skew
from vrpc.control.scheduler import GaitScheduler
from vrpc.control.stand import (
    level_pose,
    slope_pitch,
    stand_from_here,
    uneven_under,
    weight_feedforward,
)
from vrpc.control.swing import HeightMap, flat_ground, swing_path
from vrpc.control.wbc import WbcReference, WholeBodyController
from vrpc.events import Event

FArray = NDArray[np.float64]


def _min_jerk(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


_DAMP = 1e-4
"""Damping λ of the swing legs' least-squares joint velocity [m²/rad²]."""


class LocomotionController:
    """Twist and gait in, joint torques out.

    Args:
        params: Robot numbers (mass, inertia, legs, poses).
        config: Controller settings.
        planner: Contact-force planner; default a :class:`~vrpc.control.mpc.ConvexMpc`.
        terrain: Ground height map used for footholds and the trunk height; default flat.
        gait: Starting gait name.
        mode: Starting mode (``"locomotion"`` for a robot spawned standing).
        wbc: A whole-body controller that turns the plan into torques in locomotion mode, instead
            of ``τ = −Jᵀ Rᵀ f`` on stance legs and the Cartesian PD on swing legs.
    """

    def __init__(
        self,
        params: RobotParams,
        config: LocomotionConfig | None = None,
        planner: ContactForcePlanner | None = None,
        terrain: HeightMap | None = None,
        gait: str = "trot",
        mode: Mode = "locomotion",
        wbc: WholeBodyController | None = None,
    ) -> None:
        self.params = params
        self.wbc = wbc
        self._pitch_ref = 0.0
        self.config = config or LocomotionConfig()
        self.planner: ContactForcePlanner = planner or ConvexMpc(params, self.config.mpc)
        self.terrain: HeightMap = terrain or flat_ground
        self.scheduler = GaitScheduler(get_gait(gait))
        self.events: list[Event] = []
        self.mpc_times_ms: list[float] = []
        self.needs_righting = False
        self._recovering = False
        self._mode: Mode = mode
        self._mode_t0: float | None = None
        self._q_from = np.zeros(12)
        self._stand_goal: FArray | None = None  # the stand-up's second goal (control.stand)
        self._levelled = False
        self._cmd_target = (0.0, 0.0, 0.0)
        self._cmd = np.zeros(3)
        self._last_clamp: tuple[float, float, float] | None = None
        self._plan: ForcePlan | None = None
        self._next_plan_t = -math.inf
        self._last_t: float | None = None
        self._prev_contact = np.ones(4, dtype=bool)
        self._swing_start = np.zeros((4, 3))
        self._stance_pos = np.zeros((4, 3))
        self._z_ref: float | None = None
        self._footholds_now: FArray | None = None
        self._last_plan_t: float | None = None
        self._com = np.asarray(params.com_offset_m, dtype=float)
        lim = params.legs.torque_limit
        self._tau_max = np.tile(np.asarray(lim, dtype=float), 4)
        self._hips_body = np.asarray(params.legs.hip_offsets, dtype=float)

    # ------------------------------------------------------------------ commands
    @property
    def mode(self) -> Mode:
        """The current mode."""
        return self._mode

    @property
    def gait(self) -> Gait:
        """The gait in use (a requested switch may be pending)."""
        return self.scheduler.gait

    @property
    def command(self) -> tuple[float, float, float]:
        """The (clamped) command being tracked, before acceleration limiting."""
        return self._cmd_target

    @property
    def recovering(self) -> bool:
        """True from a detected fall until the robot has stood up again."""
        return self._recovering

    @property
    def qp_failures(self) -> int:
        """How many planner solves failed and fell back to the previous plan."""
        return int(self.planner.failures)

    def set_command(self, vx: float, vy: float, wz: float, gait: str | None = None) -> None:
        """Set the body-frame velocity command and, optionally, the gait.

        A command beyond the limits of the gait (of both gaits while a switch is pending) is
        clamped, with a :class:`CommandClampedWarning` and a ``command_clamped`` event.

        Raises:
            ControlError: Unknown gait name.
        """
        if gait is not None:
            g = get_gait(gait)
            if g != self.scheduler.gait or self.scheduler.pending is not None:
                self.scheduler.request(g)
        c = self.scheduler.gait.limits.clamp(vx, vy, wz)
        pending = self.scheduler.pending
        if pending is not None:
            c = pending.limits.clamp(*c)
        if any(abs(a - b) > 1e-9 for a, b in zip(c, (vx, vy, wz), strict=True)):
            if self._last_clamp != (vx, vy, wz):
                warnings.warn(
                    f"command ({vx:.3g}, {vy:.3g}, {wz:.3g}) is beyond the "
                    f"{self.scheduler.gait.name} gait's limits; clamped to "
                    f"({c[0]:.3g}, {c[1]:.3g}, {c[2]:.3g})",
                    CommandClampedWarning,
                    stacklevel=2,
                )
                t = self._last_t or 0.0
                self.events.append(
                    Event(t, "command_clamped", {"asked": [vx, vy, wz], "used": list(c)})
                )
            self._last_clamp = (vx, vy, wz)
        else:
            self._last_clamp = None
        self._cmd_target = c

    def stand_up(self) -> None:
        """Stand up from whatever pose the joints are in, then walk (step in place)."""
        self._enter("stand_up")

    def lie_down(self) -> None:
        """Fold the legs and lie down."""
        self._enter("lie_down")

    def righted(self) -> None:
        """Tell the controller that the body was put back on its belly (after a bad fall)."""
        self.needs_righting = False
        self._enter("stand_up")

    def _enter(self, mode: Mode) -> None:
        self._mode = mode
        self._mode_t0 = None

    # ------------------------------------------------------------------ helpers
    def _feet(self, st: RobotState) -> tuple[FArray, FArray, FArray]:
        """Foot positions and velocities in the world (4, 3), body-frame Jacobians (4, 3, 3)."""
        pb, vb, jac = self.params.legs.feet_motion(st.q, st.qd, jacobians=True)
        assert jac is not None
        r = st.base_rot
        pw = pb @ r.T
        # v = v_base + ω × (R p_b) + R J q̇
        vel = st.base_vel + pw @ skew(st.base_omega).T + vb @ r.T
        return st.base_pos + pw, vel, jac

    def _joint_pd(self, st: RobotState, q_des: FArray, qd_des: FArray | None = None) -> FArray:
        cfg = self.config
        qd_des = np.zeros(12) if qd_des is None else qd_des
        return np.asarray(cfg.joint_kp * (q_des - st.q) + cfg.joint_kd * (qd_des - st.qd))

    def ground_under_hips(self, st: RobotState) -> float:
        """Mean terrain height under the four hips [m] (the trunk's ground on stairs)."""
        return sum(self._ground_at_hips(st)) / 4.0

    def _ground_at_hips(self, st: RobotState) -> list[float]:
        """Terrain height under each hip [m], order ``LF, LH, RH, RF``."""
        hips = (self._hips_body @ st.base_rot.T + st.base_pos).tolist()
        return [self.terrain(h[0], h[1]) for h in hips]

    def _fallen(self, st: RobotState) -> bool:
        rpy, tilt, low = st.rpy(), self.config.fall_tilt_rad, self.config.fall_height_m
        tilted = bool(abs(rpy[0]) > tilt or abs(rpy[1]) > tilt)
        hs = self._ground_at_hips(st)
        if tilted or st.base_pos[2] - sum(hs) / 4.0 >= low:
            return tilted
        # a hip over higher ground than its leg stands on (beside a ledge, the side of a
        # flight): that leg's ground is its foot's, else standing there reads as a fall
        pos, _, _ = self._feet(st)
        g = [min(h, self.terrain(float(p[0]), float(p[1]))) if c else h
             for h, p, c in zip(hs, pos.tolist(), st.contact.tolist(), strict=True)]
        return bool(st.base_pos[2] - sum(g) / 4.0 < low)

    def _height_ref(self, st: RobotState, dt: float) -> tuple[float, float]:
        """Filtered CoM height reference and pitch reference from the terrain under the hips."""
        hs = self._ground_at_hips(st)
        ground = sum(hs) / 4.0
        pitch = slope_pitch(0.5 * (hs[0] + hs[3]), 0.5 * (hs[1] + hs[2]), self.params.legs,
                            self.config.pitch_follow)
        target = ground + self.params.stand_height_m + self._com[2]
        if self._z_ref is None:
            self._z_ref = target
        else:
            a = min(1.0, dt / max(self.config.height_filter_s, 1e-6))
            self._z_ref += a * (target - self._z_ref)
        return self._z_ref, pitch

    # ------------------------------------------------------------------ main
    def compute(self, st: RobotState) -> ControlOutput:
        """Joint torques for the state ``st`` (call at the physics rate)."""
        dt = 0.0 if self._last_t is None else max(0.0, st.t - self._last_t)
        self._last_t = st.t
        if self._mode_t0 is None:
            self._mode_t0 = st.t
            self._q_from = st.q.copy()
            if self._mode == "locomotion":
                self._reset_locomotion(st)
        if self._mode == "locomotion" and self._fallen(st):
            rpy = st.rpy()
            self.events.append(
                Event(
                    st.t,
                    "fall",
                    {
                        "height_m": float(st.base_pos[2]),
                        "roll": float(rpy[0]),
                        "pitch": float(rpy[1]),
                    },
                )
            )
            self._enter("fallen")
            self._mode_t0 = st.t
            self._recovering = True
        t_in = st.t - (self._mode_t0 if self._mode_t0 is not None else st.t)
        mode = self._mode
        all_down = np.ones(4, dtype=bool)
        if mode == "locomotion":
            return self._locomotion(st, dt)
        if mode == "passive":
            tau = -self.config.joint_kd * st.qd
        elif mode == "fallen":
            tau = -self.config.joint_kd * st.qd
            if t_in >= self.config.fallen_wait_s and self.config.recover:
                self._enter(self._after_fall(st))
        elif mode in ("stand_up", "lie_down"):
            dur = self.config.stand_up_s if mode == "stand_up" else self.config.lie_down_s
            goal = np.tile(
                np.asarray(self.params.q_stand if mode == "stand_up" else self.params.q_lie), 4
            ) if self._stand_goal is None or mode != "stand_up" else self._stand_goal
            s = _min_jerk(t_in / dur)
            q_des = self._q_from + s * (goal - self._q_from)
            tau = self._joint_pd(st, q_des)
            if mode == "stand_up" and self._stand_goal is not None:
                pos, _, _ = self._feet(st)
                tau = tau + weight_feedforward(self.params, st.q, st.base_pos, st.base_rot, pos)
            elif mode == "stand_up" and t_in < dur:
                tau = tau + stand_feedforward(self.params, st.q, st.base_rot)
            if mode == "stand_up" and not self._levelled and t_in >= dur + 0.2:
                self._levelled = True
                # then over the feet where they are (a flight of stairs), see control.stand
                pos, _, _ = self._feet(st)
                uneven = self._uneven_under(pos)
                self._stand_goal = (level_pose(self.params, st.base_rot, pos,
                                               self.config.pitch_follow) if uneven else None)
                if self._stand_goal is not None:
                    self._q_from, self._mode_t0, t_in = st.q.copy(), st.t, 0.0
            if t_in >= dur + 0.2:
                if mode == "stand_up":
                    self._stand_goal, self._levelled = None, False
                    self.events.append(Event(st.t, "stand_up", {}))
                    self._recovering = False
                    self._enter("locomotion")
                else:
                    self.events.append(Event(st.t, "lie_down", {}))
                    self._enter("lying")
        else:  # lying
            tau = self._joint_pd(st, np.tile(np.asarray(self.params.q_lie), 4))
            if self.config.recover and self._recovering:
                rpy = st.rpy()
                if abs(rpy[0]) < 0.6 and abs(rpy[1]) < 0.6:
                    self._enter("stand_up")
                elif not self.needs_righting:
                    self.needs_righting = True
                    self.events.append(Event(st.t, "righting_needed", {}))
        tau = np.clip(tau, -self._tau_max, self._tau_max)
        pos, _, _ = self._feet(st)
        return ControlOutput(tau, self._mode, all_down, pos)

    def _uneven_under(self, feet: FArray) -> bool:
        return uneven_under(self.terrain, feet, self.config.uneven_m)

    def _after_fall(self, st: RobotState) -> Mode:
        """Lie down before standing up again, or on uneven ground stand up from here."""
        pos, _, _ = self._feet(st)
        here = stand_from_here(st.rpy(), st.contact, self._uneven_under(pos),
                               self.config.fall_tilt_rad)
        return "stand_up" if here else "lie_down"

    def _reset_locomotion(self, st: RobotState) -> None:
        pos, _, _ = self._feet(st)
        self._stance_pos = pos.copy()
        self._swing_start = pos.copy()
        self._prev_contact = np.ones(4, dtype=bool)
        self.scheduler.reset(phase=0.0)
        self._plan = None
        self._next_plan_t = -math.inf
        self._z_ref = None
        self._footholds_now = None
        self._last_plan_t = None
        self._cmd = np.zeros(3)

    def _ramp_command(self, dt: float) -> None:
        cfg = self.config
        lims = (cfg.accel_limit * dt, cfg.accel_limit * dt, cfg.yaw_accel_limit * dt)
        self._cmd = np.array([c + min(max(t - c, -m), m) for c, t, m in
                              zip(self._cmd.tolist(), self._cmd_target, lims, strict=True)])

    def _locomotion(self, st: RobotState, dt: float) -> ControlOutput:
        cfg = self.config
        self._ramp_command(dt)
        switch = self.scheduler.advance(dt)
        if switch is not None:
            self._next_plan_t = -math.inf  # replan at once with the new contact plan
            self.events.append(
                Event(
                    st.t,
                    "gait_switch",
                    {"from": switch.old, "to": switch.new, "mismatch": round(switch.mismatch, 3)},
                )
            )
        gait = self.scheduler.gait
        contact = self.scheduler.contacts()
        pos, vel, jac = self._feet(st)
        for i in range(4):
            if self._prev_contact[i] and not contact[i]:
                self._swing_start[i] = pos[i]
            if contact[i] and not self._prev_contact[i]:
                self._stance_pos[i] = pos[i]
        self._prev_contact = contact.copy()
        if st.t >= self._next_plan_t - 1e-9 or self._footholds_now is None:
            # footholds and the height reference change slowly: update them at the MPC rate
            since = st.t - self._last_plan_t if self._last_plan_t is not None else 0.0
            z_ref, pitch_ref = self._height_ref(st, since)
            height = z_ref - self.terrain(float(st.base_pos[0]), float(st.base_pos[1]))
            self._footholds_now = plan_footholds(st, self.scheduler, self.params.legs,
                                                 self._cmd, height, self.terrain,
                                                 self.config.swing, self._footholds_now)
            self._pitch_ref = pitch_ref
            self._replan(st, gait, pos, self._footholds_now, z_ref, pitch_ref)
            self._last_plan_t = st.t
            self._next_plan_t = st.t + cfg.mpc_period_s
        progress = self.scheduler.progress()
        forces, targets, foot_vel, foot_acc, tau = self._leg_torques(
            st, gait, contact, progress, pos, vel, jac, self._footholds_now)
        z_ref = self._z_ref if self._z_ref is not None else float(st.base_pos[2])
        wz = float(self._cmd[2])
        # the WBC holds the planned stance feet and the early touchdowns (consistent_contacts)
        held = contact.copy() if self.wbc is None else self.wbc.held(contact, st.contact, progress)
        ref = WbcReference(held, forces, targets.copy(), foot_vel, foot_acc,
                           z_ref - float(self._com[2]), 0.0, self._pitch_ref, np.array([0, 0, wz]))
        wbc_ms = None
        if self.wbc is not None:
            sol = self.wbc.solve(st, ref)
            wbc_ms = sol.solve_ms
            if sol.found:  # else keep the direct mapping for this tick
                tau = sol.tau
        tau = np.minimum(np.maximum(tau, -self._tau_max), self._tau_max)
        return ControlOutput(tau, "locomotion", contact, targets, ref, wbc_ms)

    def _leg_torques(
        self, st: RobotState, gait: Gait, contact: NDArray[np.bool_], progress_now: FArray,
        pos: FArray, vel: FArray, jac: FArray, footholds: FArray,
    ) -> tuple[FArray, FArray, FArray, FArray, FArray]:
        """The direct mapping (:mod:`vrpc.control.leg_torque`) for this tick.

        Returns the planned stance forces (4, 3) [N], the feet's targets (4, 3) [m], the swing
        paths' velocities (4, 3) [m/s] and accelerations (4, 3) [m/s²] (for the WBC), and the
        torques (12,) [N·m].
        """
        cfg, sw = self.config, self.config.swing
        progress = progress_now.tolist()
        rot = st.base_rot.tolist()
        base, base_vel = st.base_pos.tolist(), st.base_vel.tolist()
        omega, qd = st.base_omega.tolist(), st.qd.tolist()
        pos_l, vel_l, jac_l = pos.tolist(), vel.tolist(), jac.tolist()
        hip_z = (self._hips_body @ st.base_rot[2] + base[2]).tolist()
        planned = (forces_at(self._plan, st.t).tolist() if self._plan is not None
                   else [[0.0, 0.0, 0.0]] * 4)
        zero = [0.0, 0.0, 0.0]
        forces, targets = [zero] * 4, list(pos_l)
        foot_vel, foot_acc = [zero] * 4, [zero] * 4
        tau: list[float] = []
        gains = (sw.kp, sw.kd, cfg.swing_joint_kd, _DAMP)
        for i in range(4):
            if contact[i]:
                forces[i] = planned[i]
                tau.extend(stance_torque(planned[i], rot, jac_l[i]))
                continue
            traj = swing_path(self._swing_start[i], footholds[i], gait.swing_height_m,
                              gait.swing_s, hip_z[i], sw)
            t_sw = progress[i] * gait.swing_s
            p_des, v_des = traj.at_xyz(t_sw)
            foot_vel[i] = list(v_des)
            if self.wbc is not None:  # the swing path's acceleration, for the WBC's task
                foot_acc[i] = traj.accel(t_sw).tolist()
            tau.extend(swing_torque(p_des, v_des, pos_l[i], vel_l[i], base, base_vel, omega,
                                    rot, jac_l[i], qd[3 * i : 3 * i + 3], gains))
            targets[i] = list(p_des)
        return (np.array(forces), np.array(targets), np.array(foot_vel), np.array(foot_acc),
                np.array(tau))

    def _replan(
        self,
        st: RobotState,
        gait: Gait,
        pos: FArray,
        footholds: FArray,
        z_ref: float,
        pitch_ref: float,
    ) -> None:
        n, dt = int(self.planner.horizon), float(self.planner.step_s)
        sched = self.scheduler.schedule(n, dt)
        now = self.scheduler.contacts()
        feet = np.empty((n, 4, 3))
        for i in range(4):
            swung = not now[i]
            for k in range(n):
                if not sched[k, i]:
                    swung = True
                feet[k, i] = footholds[i] if swung else pos[i]
        req = PlannerRequest(
            state=st,
            command=(float(self._cmd[0]), float(self._cmd[1]), float(self._cmd[2])),
            gait=gait,
            contacts=sched,
            dt_s=dt,
            feet=feet,
            com_height_m=z_ref,
            pitch_ref=pitch_ref,
        )
        before = self.planner.failures
        plan = self.planner.plan(req)
        if self.planner.failures > before:
            self.events.append(
                Event(st.t, "qp_failure", {"failures": self.planner.failures})
            )
        self.mpc_times_ms.append(float(plan.total_ms))
        self._plan = plan


__all__ = ["LocomotionController"]
