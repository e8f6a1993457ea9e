"""What the tests of the Python module (test_module*.py) share: the import, small scenes and rays.

`make test` installs the module first and sets RAYCODE_PYTHON_MODULE=required, so that a module
that does not import fails its tests there; anywhere else they are skipped (make python).
"""
import os
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
SHARED_SCENES = Path(os.environ.get("RAYCODE_SHARED_SCENES", ROOT.parent / "shared" / "scenes"))


def import_raycode():
    # The extension, not the package: the package imports without it (its pure-Python tools).
    if os.environ.get("RAYCODE_PYTHON_MODULE") == "required":
        import raycode._raycode  # noqa: F401
    else:
        pytest.importorskip("raycode._raycode",
                            reason="the raycode module is not installed (make python)")
    import raycode
    return raycode


def shared_scene(name):
    """A benchmark scene of shared/scenes, or a skip when that folder does not have it."""
    p = SHARED_SCENES / name
    if not p.is_file():
        pytest.skip(f"{p} is absent")
    return p


def mixed_rays(raycode, scene, n=3000, seed=3):
    """Primary rays of the default camera, rays from inside and random rays aimed at the scene
    with finite and infinite tmax: hits, misses, grazing and parallel rays."""
    w = int(np.sqrt(n // 3))
    prim = raycode.generate_rays(scene, "primary", width=w, height=w)
    inside = raycode.generate_rays(scene, "inside", width=w, height=w, seed=seed)
    rng = np.random.default_rng(seed)
    lo, hi = scene.bounds.astype(np.float64)
    m = n - len(prim) - len(inside)
    o = lo + (hi - lo) * rng.uniform(-0.2, 1.2, (m, 3))
    target = lo + (hi - lo) * rng.uniform(0, 1, (m, 3))
    d = target - o
    d[::7, 1] = 0.0  # rays parallel to a coordinate plane
    rnd = np.zeros((m, 8), np.float32)
    rnd[:, 0:3] = o
    rnd[:, 3] = rng.uniform(0, 0.3, m)
    rnd[:, 4:7] = d
    rnd[:, 7] = np.where(rng.uniform(size=m) < 0.5, np.inf, rng.uniform(0.3, 2.0, m))
    return np.ascontiguousarray(np.concatenate([prim, inside, rnd]).astype(np.float32))


# The scene, accel, rays and brute-force hits that test_module.py and test_module_inputs.py share
# (pytest fixtures: a test module imports the ones it uses).
MODULE_SCENE = "proc:spheres:3000"


@pytest.fixture(scope="module")
def scene():
    return import_raycode().Scene.load(MODULE_SCENE)


@pytest.fixture(scope="module")
def accel(scene):
    rc = import_raycode()
    return rc.build(scene, "sah", methods=rc.METHODS)  # every layout up front


@pytest.fixture(scope="module")
def rays(scene):
    return mixed_rays(import_raycode(), scene)


@pytest.fixture(scope="module")
def brute(accel, rays):
    return accel.trace(rays, method="brute", threads=1)


def bits(a):
    """The bytes of an array, for bit-for-bit comparisons (NaN and -0 included)."""
    return np.ascontiguousarray(a).view(np.uint8)
