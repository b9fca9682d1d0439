"""Headless RGB-D rendering of one fixed camera, on MuJoCo's public rendering API.

Colour and depth come from one lit (reflective) pass when the model renders offscreen
without multisampling (``vis.quality.offsamples = 0``, as the simulator sets it): then its
depth buffer is exact (the same as a flat pass's, to float precision). With multisampling
the resolved depth is off by millimetres on planes and by up to a metre at edges, so depth
then comes from a second, segmentation-mode pass, as MuJoCo's own ``Renderer`` does. The
segmentation pass also gives the per-pixel geom ids, and is rendered when they are asked
for. On Mesa's software rasteriser the single pass is 3-4x cheaper than the two.

Example:
    >>> import mujoco
    >>> m = mujoco.MjModel.from_xml_string(
    ...     '<mujoco><worldbody><geom type="plane" size="1 1 .1"/>'
    ...     '<camera name="c" pos="0 0 1"/></worldbody></mujoco>')
    >>> d = mujoco.MjData(m); mujoco.mj_forward(m, d)
    >>> r = RgbdRenderer(m, 32, 24)
    >>> rgb, depth, _ = r.render(d, 0)
    >>> round(float(depth[12, 16]), 3)
    1.0
    >>> r.close()
"""

from __future__ import annotations

import atexit
import contextlib
import os
import weakref

import cv2
import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
from mujoco import gl_context


class RgbdRenderer:
    """Offscreen renderer of one fixed camera: ``render`` gives (RGB uint8, z-depth m)."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int) -> None:
        self._model = model
        self.width, self.height = width, height
        self._gl: gl_context.GLContext | None = gl_context.GLContext(width, height)
        _OPEN.add(self)
        self._gl.make_current()
        self._scene = mujoco.MjvScene(model=model, maxgeom=20000)
        self._option = mujoco.MjvOption()
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._ctx = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100.value)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self._ctx)
        self._ctx.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._single_pass = int(model.vis.quality.offsamples) == 0
        self._rgb = np.empty((height, width, 3), np.uint8)
        self._depth = np.empty((height, width), np.float32)
        extent = model.stat.extent
        znear = np.float32(model.vis.map.znear * extent)
        zfar = np.float32(model.vis.map.zfar * extent)
        c = -(zfar + znear) / (zfar - znear)
        d = -(np.float32(2) * zfar * znear) / (zfar - znear)
        # Reversed-Z depth buffer (MuJoCo's ZEROFAR map): z = d' / (buffer + c').
        self._c = float(np.float32(-0.5) * c - np.float32(0.5))
        self._d = float(np.float32(-0.5) * d)

    def _update(self, data: mujoco.MjData, camera_id: int) -> None:
        if self._gl is None:
            raise RuntimeError("the renderer was closed")
        self._gl.make_current()
        self._camera.fixedcamid = camera_id
        mujoco.mjv_updateScene(self._model, data, self._option, None, self._camera,
                               mujoco.mjtCatBit.mjCAT_ALL.value, self._scene)

    def render(self, data: mujoco.MjData, camera_id: int, *, segmentation: bool = False
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """Colour (H x W x 3 RGB uint8), z-depth (H x W float32 m) and, when asked, the
        per-pixel geom id (int32, -1 for nothing).

        Renders once without multisampling (colour and depth), or a second time with
        segmentation colouring for exact depth under multisampling and for the ids. Rows
        are flipped from OpenGL's bottom-up order. Depth is not masked: pixels that see
        nothing get the far clipping distance, not NaN.

        Args:
            data: MuJoCo state to render.
            camera_id: id of the MuJoCo camera to render from.
            segmentation: also return the per-pixel geom ids.

        Returns:
            ``(rgb, depth, ids)``; ``rgb`` is RGB, not BGR; ``ids`` is None unless
            ``segmentation``.
        """
        self._update(data, camera_id)
        mujoco.mjr_render(self._rect, self._scene, self._ctx)
        one_pass = self._single_pass and not segmentation
        mujoco.mjr_readPixels(self._rgb, self._depth if one_pass else None, self._rect,
                              self._ctx)
        rgb = cv2.flip(self._rgb, 0)       # GL rows run bottom-up
        if one_pass:
            buf0: np.ndarray = cv2.flip(self._depth, 0)
            return rgb, np.float32(self._d) / (buf0 + np.float32(self._c)), None
        flags = self._scene.flags
        old = flags.copy()
        flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = True
        flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = True
        try:
            mujoco.mjr_render(self._rect, self._scene, self._ctx)
            mujoco.mjr_readPixels(self._rgb if segmentation else None, self._depth,
                                  self._rect, self._ctx)
        finally:
            np.copyto(flags, old)
        buf: np.ndarray = cv2.flip(self._depth, 0)
        # float32 is exact to < 1 um at these ranges.
        depth = np.float32(self._d) / (buf + np.float32(self._c))
        return rgb, depth, self._geom_ids() if segmentation else None

    def upload_texture(self, texture_id: int) -> None:
        """Send texture ``texture_id`` to this renderer's GL context again, after its pixels
        in ``model.tex_data`` were changed (no model recompile needed).

        Raises:
            RuntimeError: the renderer was closed.
        """
        if self._gl is None:
            raise RuntimeError("the renderer was closed")
        self._gl.make_current()
        mujoco.mjr_uploadTexture(self._model, self._ctx, texture_id)

    def _geom_ids(self) -> np.ndarray:
        img = self._rgb[::-1].astype(np.int64)
        segid = img[..., 0] + (img[..., 1] << 8) + (img[..., 2] << 16)
        n = self._scene.ngeom
        table = np.full(n + 2, -1, np.int32)
        for g in self._scene.geoms[:n]:
            if g.segid != -1 and g.objtype == int(mujoco.mjtObj.mjOBJ_GEOM):
                table[g.segid + 1] = g.objid
        return table[np.clip(segid, 0, n + 1)]

    def close(self) -> None:
        """Free the GL objects and the context.

        The GL objects are freed with this renderer's own context current: freeing them
        under another context would delete *that* context's objects (GL names are reused
        between contexts), which garbles another simulator's images.
        """
        gl = self._gl
        if gl is None:
            return
        self._gl = None
        gl.make_current()
        self._ctx.free()
        gl.free()

    def __del__(self) -> None:
        # No module globals here: at interpreter exit they may be None already (that gave
        # "Exception ignored in RgbdRenderer.__del__"); renderers still open then are
        # closed by the atexit hook below, while the modules are still whole.
        try:  # noqa: SIM105 (contextlib may be None at exit)
            self.close()
        except BaseException:
            pass


_OPEN: weakref.WeakSet[RgbdRenderer] = weakref.WeakSet()


@atexit.register
def _close_open_renderers() -> None:
    """Close every renderer nobody closed, before the interpreter tears modules down."""
    for r in list(_OPEN):
        with contextlib.suppress(Exception):
            r.close()
