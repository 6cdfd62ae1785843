"""Choosing the headless OpenGL backend for MuJoCo: EGL first, OSMesa as the fallback.

MuJoCo's Python bindings and PyOpenGL fix their platform when they are first imported, from the
``MUJOCO_GL`` and ``PYOPENGL_PLATFORM`` environment variables. :func:`configure_environment` runs
when the first renderer is made (vrpc makes its contexts with mujoco's EGL or OSMesa class
directly, so mujoco's own import-time choice does not matter): it leaves a user's explicit choice
alone, otherwise it probes EGL with ``ctypes`` (a device display that
initialises) and falls back to OSMesa when its library is present. :func:`create_context` then makes
an offscreen context with the chosen backend, or raises :class:`~vrpc.errors.RenderError` saying
what was tried.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys
from typing import Any, Literal, Protocol

from vrpc.errors import RenderError

Backend = Literal["egl", "osmesa"]

_chosen: Backend | None = None
_configured = False
_probe_notes: list[str] = []


class GLContext(Protocol):
    """The part of mujoco's ``GLContext`` that vrpc uses."""

    def make_current(self) -> None:
        """Make the context current on this thread."""

    def free(self) -> None:
        """Release the context."""


def _egl_works() -> bool:
    """Whether an EGL device display can be initialised (probed without PyOpenGL)."""
    name = ctypes.util.find_library("EGL") or "libEGL.so.1"
    try:
        egl = ctypes.CDLL(name)
    except OSError as exc:
        _probe_notes.append(f"egl: cannot load {name} ({exc})")
        return False
    egl.eglGetProcAddress.restype = ctypes.c_void_p
    egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
    query_addr = egl.eglGetProcAddress(b"eglQueryDevicesEXT")
    display_addr = egl.eglGetProcAddress(b"eglGetPlatformDisplayEXT")
    if not query_addr or not display_addr:
        _probe_notes.append("egl: no EGL_EXT_device_enumeration / platform_device")
        return False
    query = ctypes.CFUNCTYPE(ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p),
                             ctypes.POINTER(ctypes.c_int))(query_addr)
    get_display = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_uint, ctypes.c_void_p,
                                   ctypes.c_void_p)(display_addr)
    egl.eglInitialize.restype = ctypes.c_uint
    egl.eglInitialize.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    egl.eglTerminate.argtypes = [ctypes.c_void_p]
    devices = (ctypes.c_void_p * 8)()
    count = ctypes.c_int(0)
    if not query(8, devices, ctypes.byref(count)) or count.value == 0:
        _probe_notes.append("egl: no EGL devices")
        return False
    platform_device_ext = 0x313F
    wanted = os.environ.get("MUJOCO_EGL_DEVICE_ID")
    indices = [int(wanted)] if wanted is not None and wanted.isdigit() else range(count.value)
    for i in indices:
        if not 0 <= i < count.value:
            continue
        display = get_display(platform_device_ext, devices[i], None)
        if display and egl.eglInitialize(display, None, None):
            egl.eglTerminate(display)
            return True
    _probe_notes.append(f"egl: none of {count.value} device(s) initialised")
    return False


def _osmesa_present() -> bool:
    if ctypes.util.find_library("OSMesa"):
        return True
    _probe_notes.append("osmesa: libOSMesa not found (apt-get install libosmesa6)")
    return False


def configure_environment() -> Backend | None:
    """Pick the backend and set ``MUJOCO_GL`` / ``PYOPENGL_PLATFORM`` if the user did not.

    A user's ``MUJOCO_GL=egl`` or ``osmesa`` is kept when it works. When no headless backend
    works (or the user's choice cannot), and mujoco is not imported yet, ``MUJOCO_GL`` becomes
    ``disable`` so that ``import mujoco`` still succeeds (compiling worlds, kinematic robots
    without cameras); rendering then raises :class:`~vrpc.errors.RenderError` saying why. Other
    user values (``glfw``, ``glx``: windows) are left alone, and vrpc's renderers refuse them.

    Returns:
        The chosen backend, or ``None`` when none is usable.
    """
    global _chosen, _configured
    if _configured:
        return _chosen
    _configured = True
    user = os.environ.get("MUJOCO_GL", "").strip().lower()
    if user == "egl":
        _chosen = "egl" if _egl_works() else None
    elif user == "osmesa":
        _chosen = "osmesa" if _osmesa_present() else None
    elif user:
        _probe_notes.append(f"MUJOCO_GL={user!r} is not a headless backend (egl, osmesa)")
        return None
    elif _egl_works():
        _chosen = "egl"
    elif _osmesa_present():
        _chosen = "osmesa"
    if _chosen is None:
        if "mujoco" not in sys.modules:
            if user:
                _probe_notes.append(f"MUJOCO_GL={user!r} set by the user does not work here")
            os.environ["MUJOCO_GL"] = "disable"
        return None
    os.environ.setdefault("MUJOCO_GL", _chosen)
    # PyOpenGL must use the same platform as mujoco (an inherited value from a parent process
    # that chose another backend would make mujoco refuse to start)
    os.environ["PYOPENGL_PLATFORM"] = _chosen
    return _chosen


def backend() -> Backend:
    """The backend in use.

    Raises:
        RenderError: when neither EGL nor OSMesa works.
    """
    chosen = configure_environment()
    if chosen is None:
        tried = "; ".join(_probe_notes) or "nothing usable"
        raise RenderError("headless rendering needs EGL or OSMesa (Debian: apt-get install "
                          f"libegl1 libgl1 libegl-mesa0 libgl1-mesa-dri libosmesa6): {tried}")
    return chosen


def create_context(width: int, height: int) -> GLContext:
    """An offscreen OpenGL context of at least ``width`` × ``height`` [px], made current.

    Raises:
        RenderError: when the backend cannot create a context.
    """
    chosen = backend()
    platform = os.environ.get("PYOPENGL_PLATFORM", chosen)
    if platform != chosen:
        raise RenderError(f"PYOPENGL_PLATFORM={platform!r} does not match MUJOCO_GL={chosen!r}; "
                          "unset one of them (or import vrpc.sim before OpenGL)")
    try:
        ctx: Any
        if chosen == "egl":
            from mujoco.egl import GLContext as EglContext

            ctx = EglContext(width, height)
        else:
            from mujoco.osmesa import GLContext as OsmesaContext

            ctx = OsmesaContext(width, height)
        ctx.make_current()
    except Exception as exc:  # the backends raise RuntimeError, ImportError or GLError
        raise RenderError(f"cannot create an offscreen {chosen} OpenGL context: {exc}") from exc
    out: GLContext = ctx
    return out
