"""Test-session setup: headless OpenGL for MuJoCo's offscreen renderer.

MuJoCo reads ``MUJOCO_GL`` once, when its rendering module is first imported, so it is set here,
before any test module imports mujoco. EGL (Mesa's software ``llvmpipe`` driver on a machine
without a GPU) is the default; OSMesa only if the EGL library is missing and OSMesa is present.
A value already in the environment (e.g. ``MUJOCO_GL=glfw`` on a desktop) is kept. The system
libraries are installed by ``.ci/run`` (Debian: ``libegl1 libegl-mesa0 libgl1-mesa-dri
libopengl0``).
"""

from __future__ import annotations

import ctypes.util
import os


def _headless_backend() -> str:
    if ctypes.util.find_library("EGL") is None and ctypes.util.find_library("OSMesa"):
        return "osmesa"
    return "egl"


os.environ.setdefault("MUJOCO_GL", _headless_backend())
