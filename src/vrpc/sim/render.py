"""Headless rendering of RGB, depth and instance segmentation from a compiled world.

One :class:`Renderer` owns an offscreen OpenGL context (EGL or OSMesa, see :mod:`vrpc.sim.gl`), a
MuJoCo render context and one scene. A frame updates the scene once and renders at most two
passes over it:

* a lit colour pass, only when RGB is asked for;
* a flat segmentation pass (``mjRND_SEGMENT`` with ``mjRND_IDCOLOR``: each geom drawn in a colour
  that encodes its index in the scene), when segmentation or depth is asked for. Its depth buffer
  gives the depth, so depth + segmentation cost one pass, and RGB + depth + segmentation two.

The segmentation colours are turned into object indices through a look-up table (scene geom →
model geom → object index) rebuilt only when the scene's geom list changes. Depth is read from
MuJoCo's reversed-Z depth buffer and converted to metres along the optical axis; pixels beyond
``range_m`` or without a hit are ``nan``. Shadows, reflections, skybox and multisampling are off.
"""

from __future__ import annotations

import atexit
import weakref
from collections.abc import Collection
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from vrpc.errors import RenderError
from vrpc.robot import NO_OBJECT, Channel
from vrpc.sim import gl
from vrpc.sim.camera import mujoco_xmat
from vrpc.sim.world import SimWorld

ALL_CHANNELS: tuple[Channel, ...] = ("rgb", "depth", "segmentation")
_KNOWN = frozenset(ALL_CHANNELS)
_LIVE: weakref.WeakSet[Renderer] = weakref.WeakSet()
_atexit_registered = False


def _close_all() -> None:
    """Close renderers still open at exit, before the GL backend's own teardown runs."""
    for r in list(_LIVE):
        try:
            r.close()
        except Exception:
            pass


def _register_atexit() -> None:
    # Registered after the first context exists, i.e. after mujoco.egl registered its own
    # eglTerminate: atexit runs last-in first-out, so renderers close while EGL still works.
    global _atexit_registered
    if not _atexit_registered:
        atexit.register(_close_all)
        _atexit_registered = True


@dataclass(frozen=True, eq=False)
class Images:
    """One rendered frame; channels not asked for are ``None``.

    Attributes:
        rgb: H×W×3 uint8.
        depth: H×W float32 depth along the optical axis [m], ``nan`` where invalid.
        segmentation: H×W int32 object index, :data:`~vrpc.robot.NO_OBJECT` where none.
        passes: Render passes it took (0, 1 or 2).
    """

    rgb: NDArray[np.uint8] | None = None
    depth: NDArray[np.float32] | None = None
    segmentation: NDArray[np.int32] | None = None
    passes: int = 0


class Renderer:
    """Renders views of a :class:`~vrpc.sim.world.SimWorld`; close it (or use ``with``).

    Args:
        world: The world to draw.
        max_width: Largest image width this renderer draws [px] (at most the model's offscreen
            width, set by ``compile_world(max_render_size=...)``).
        max_height: Largest image height [px].

    Raises:
        RenderError: when no headless OpenGL backend works.
    """

    def __init__(self, world: SimWorld, max_width: int = 640, max_height: int = 480) -> None:
        self.world = world
        model = world.model
        off_w, off_h = int(model.vis.global_.offwidth), int(model.vis.global_.offheight)
        if max_width > off_w or max_height > off_h:
            raise RenderError(f"renderer of {max_width}×{max_height} px exceeds the model's "
                              f"offscreen buffer {off_w}×{off_h} (compile_world max_render_size)")
        self.max_width, self.max_height = int(max_width), int(max_height)
        self._gl: gl.GLContext | None = gl.create_context(off_w, off_h)
        try:
            self._con: mujoco.MjrContext | None = mujoco.MjrContext(
                model, mujoco.mjtFontScale.mjFONTSCALE_50)
            mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._con)
            self._con.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZERONEAR
        except Exception as exc:
            self._gl.free()
            self._gl = None
            raise RenderError(f"cannot create MuJoCo's render context: {exc}") from exc
        self._scene = mujoco.MjvScene(model, maxgeom=model.ngeom + 64)
        for flag in (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION,
                     mujoco.mjtRndFlag.mjRND_SKYBOX, mujoco.mjtRndFlag.mjRND_FOG,
                     mujoco.mjtRndFlag.mjRND_HAZE):
            self._scene.flags[flag] = 0
        self._opt = mujoco.MjvOption()
        self._pert = mujoco.MjvPerturb()
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._lut = np.full(1, NO_OBJECT, dtype=np.int32)
        self._lut_key: tuple[int, ...] = ()
        self._buffers: dict[tuple[int, int], tuple[NDArray[np.uint8], NDArray[np.float32]]] = {}
        self.frames = 0
        self.passes = 0
        _LIVE.add(self)
        _register_atexit()

    # -- lifetime
    def close(self) -> None:
        """Free the render and OpenGL contexts (idempotent)."""
        if self._con is not None:
            if self._gl is not None:
                self._gl.make_current()
            self._con.free()
            self._con = None
        if self._gl is not None:
            self._gl.free()
            self._gl = None

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # interpreter teardown: GL may already be gone
            pass

    # -- rendering
    def render(
        self,
        pose_cv: NDArray[np.float64],
        width: int,
        height: int,
        *,
        fovy_deg: float = 60.0,
        channels: Collection[Channel] = ALL_CHANNELS,
        range_m: float | None = None,
        camera: str = "robot",
        ortho_extent_m: float | None = None,
    ) -> Images:
        """Render the world seen from ``pose_cv`` (map ← camera, OpenCV axes).

        Args:
            pose_cv: 4×4 camera pose.
            width: Image width [px].
            height: Image height [px].
            fovy_deg: Vertical field of view [deg] (perspective cameras).
            channels: Any of ``"rgb"``, ``"depth"``, ``"segmentation"``; others are not rendered.
            range_m: Depth beyond this is ``nan`` (default: the far plane).
            camera: Which model camera to place: ``"robot"``, ``"view"`` (perspective) or
                ``"top"`` (orthographic, needs ``ortho_extent_m``).
            ortho_extent_m: Vertical extent of an orthographic view [m].

        Raises:
            RenderError: after :meth:`close`, or for a size over the renderer's maximum.
            ValueError: for an unknown channel.
        """
        if self._con is None or self._gl is None:
            raise RenderError("render after close()")
        want = frozenset(channels)
        if not want <= _KNOWN:
            raise ValueError(f"unknown channel(s) {sorted(want - _KNOWN)}; known: {ALL_CHANNELS}")
        if width > self.max_width or height > self.max_height or width < 1 or height < 1:
            raise RenderError(f"{width}×{height} px is outside this renderer's "
                              f"{self.max_width}×{self.max_height}")
        if not want:
            return Images()
        world, model, data = self.world, self.world.model, self.world.data
        cid = world.compiled.camera_ids[camera]
        ortho = bool(model.cam_orthographic[cid])
        if ortho:
            if ortho_extent_m is None:
                raise ValueError("an orthographic camera needs ortho_extent_m")
            model.cam_fovy[cid] = ortho_extent_m
        else:
            model.cam_fovy[cid] = fovy_deg
        world.forward()
        data.cam_xpos[cid] = pose_cv[:3, 3]
        data.cam_xmat[cid] = mujoco_xmat(pose_cv)
        self._cam.fixedcamid = cid
        self._gl.make_current()
        scene = self._scene
        mujoco.mjv_updateScene(model, data, self._opt, self._pert, self._cam,
                               mujoco.mjtCatBit.mjCAT_ALL, scene)
        rect = mujoco.MjrRect(0, 0, width, height)
        color, zbuf = self._buffer(width, height)
        rgb = depth = seg = None
        passes = 0
        if "rgb" in want:
            scene.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = 0
            scene.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = 0
            mujoco.mjr_render(rect, scene, self._con)
            passes += 1
            depth_here = "depth" in want and "segmentation" not in want
            mujoco.mjr_readPixels(color, zbuf if depth_here else None, rect, self._con)
            rgb = color[::-1].copy()
        if "segmentation" in want or ("depth" in want and rgb is None):
            scene.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = 1
            scene.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = 1
            mujoco.mjr_render(rect, scene, self._con)
            passes += 1
            mujoco.mjr_readPixels(color if "segmentation" in want else None,
                                  zbuf if "depth" in want else None, rect, self._con)
            scene.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = 0
            scene.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = 0
            if "segmentation" in want:
                seg = self._segment(color)
        if "depth" in want:
            depth = self._depth(zbuf, ortho, range_m)
        self.frames += 1
        self.passes += passes
        return Images(rgb, depth, seg, passes)

    def _buffer(self, width: int, height: int) -> tuple[NDArray[np.uint8], NDArray[np.float32]]:
        key = (width, height)
        if key not in self._buffers:
            self._buffers[key] = (np.empty((height, width, 3), dtype=np.uint8),
                                  np.empty((height, width), dtype=np.float32))
        return self._buffers[key]

    def _segment(self, color: NDArray[np.uint8]) -> NDArray[np.int32]:
        scene = self._scene
        n = scene.ngeom
        key = (n, *(int(scene.geoms[k].objid) for k in (0, n // 2, n - 1) if n))
        if key != self._lut_key:
            geom_object = self.world.compiled.geom_object
            lut = np.full(1 << 16, NO_OBJECT, dtype=np.int32)
            for k in range(n):
                g = scene.geoms[k]
                if (g.objtype == mujoco.mjtObj.mjOBJ_GEOM and 0 <= g.objid < len(geom_object)
                        and g.segid + 1 < len(lut)):
                    lut[g.segid + 1] = geom_object[g.objid]
            self._lut, self._lut_key = lut, key
        flipped = color[::-1]
        if n < 255:  # segment ids fit the red channel
            return self._lut[flipped[:, :, 0]]
        ids = flipped[:, :, 0].astype(np.uint16)
        ids |= flipped[:, :, 1].astype(np.uint16) << 8
        return self._lut[ids]

    def _depth(self, zbuf: NDArray[np.float32], ortho: bool,
               range_m: float | None) -> NDArray[np.float32]:
        model = self.world.model
        near = float(model.vis.map.znear * model.stat.extent)
        far = float(model.vis.map.zfar * model.stat.extent)
        limit = far if range_m is None else min(far, float(range_m))
        z = zbuf[::-1]
        d = np.empty(z.shape, dtype=np.float32)
        # Window depth read with mjDEPTH_ZERONEAR: z = 0 at the near plane, 1 at the far plane.
        if ortho:
            np.multiply(z, np.float32(far - near), out=d)
            d += np.float32(near)
            z_limit = (limit - near) / (far - near)
        else:
            # Perspective: z = (1/n − 1/d) / (1/n − 1/f), so d = n·f / (f − z·(f − n)).
            np.multiply(z, np.float32(-(far - near)), out=d)
            d += np.float32(far)
            np.divide(np.float32(near * far), d, out=d)
            z_limit = (1.0 / near - 1.0 / limit) / (1.0 / near - 1.0 / far)
        # No hit leaves z = 1 (the far plane); beyond the range is invalid too.
        d[z >= np.float32(min(z_limit, 1.0 - 1e-7))] = np.nan
        return d
