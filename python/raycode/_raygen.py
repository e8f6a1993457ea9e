"""The ray sets of ``raycode rays``: primary, ao, diffuse, shadow, dir, inside."""
from __future__ import annotations

from typing import Any

import numpy as np

from . import _raycode
from ._arrays import non_negative, vec3
from ._scene import Scene

Vec3 = Any  # three numbers: a tuple, a list or a (3,) array


def generate_rays(scene: Scene, kind: str = "primary", *, accel: Any = None, width: int = 640,
                  height: int = 480, spp: int = 1, seed: int = 1, eye: Vec3 = None,
                  at: Vec3 = None, up: Vec3 = None, fov: float | None = None, dir: Vec3 = None,
                  origin: Vec3 = None, light: Vec3 = None,
                  ao_distance: float | None = None) -> np.ndarray:
    """The ray set ``raycode rays`` writes, as a (N, 8) float32 array (ox oy oz tmin dx dy dz
    tmax), bit for bit the CLI's for the same options.

    kind: ``primary`` (a pinhole camera: width x height pixels row-major from the top left, spp
    jittered samples each), ``ao``, ``diffuse``, ``shadow`` (spawned from the closest hits of the
    primary rays, so misses spawn none), ``dir`` (a width x height grid of parallel rays along
    ``dir``), ``inside`` (width*height directions from ``origin``). The camera (eye, at, up, fov
    in degrees), light and ao_distance default to :func:`default_view`'s. The secondary kinds
    trace the primary rays through accel (built with stack-dist among its methods), else
    through a SAH build of the scene (as the CLI does).
    """
    from ._accel import Accel

    if not isinstance(scene, Scene):
        raise ValueError(f"scene: expected a raycode.Scene, got {type(scene).__name__}")
    if accel is not None and not isinstance(accel, Accel):
        raise ValueError(f"accel: expected a raycode.Accel or None, got {type(accel).__name__}")
    return _raycode.generate_rays(
        scene._core, None if accel is None else accel._core, str(kind),
        non_negative(width, "width"), non_negative(height, "height"), non_negative(spp, "spp"),
        non_negative(seed, "seed"), vec3(eye, "eye"), vec3(at, "at"), vec3(up, "up"),
        None if fov is None else float(fov), vec3(dir, "dir"), vec3(origin, "origin"),
        vec3(light, "light"), None if ao_distance is None else float(ao_distance))

def default_view(scene: Scene) -> dict[str, Any]:
    """The defaults of a scene's ray sets: the camera ``eye``, ``at``, ``up``, ``fov`` (degrees),
    the shadow rays' ``light`` and the ao rays' ``ao_distance``."""
    return _raycode.default_view(scene._core)


def _kind(name: str):
    def make(scene: Scene, **options: Any) -> np.ndarray:
        return generate_rays(scene, name, **options)

    make.__name__ = make.__qualname__ = f"{name}_rays"
    make.__doc__ = f"``generate_rays(scene, {name!r}, **options)``."
    return make


primary_rays = _kind("primary")
ao_rays = _kind("ao")
diffuse_rays = _kind("diffuse")
shadow_rays = _kind("shadow")
dir_rays = _kind("dir")
inside_rays = _kind("inside")
