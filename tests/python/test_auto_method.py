"""method="auto", the default of the Python calls (docs/methods.md): the accel names the method
the library's rule chose, and auto traces exactly as that method named."""
import numpy as np

from module_support import import_raycode, mixed_rays

raycode = import_raycode()


def test_auto_is_the_rules_method_and_traces_as_it():
    scene = raycode.Scene.load("proc:spheres:3000")
    accel = raycode.build(scene, "sah")
    chosen = accel.auto_method
    assert chosen in accel.methods and accel.auto_reason
    rays = mixed_rays(raycode, scene, 500)
    for mode in ("closest", "any"):
        default = accel.trace(rays, mode=mode)["hits"]
        named = accel.trace(rays, mode=mode, method=chosen)["hits"]
        assert np.array_equal(default.view(np.uint8), named.view(np.uint8)), mode


def test_auto_passes_over_layouts_the_accel_lacks():
    scene = raycode.Scene.load("proc:spheres:3000")
    accel = raycode.build(scene, "sah", methods=["stack-dist"])
    assert accel.auto_method == "stack-dist"
    rays = mixed_rays(raycode, scene, 200)
    assert np.array_equal(accel.trace(rays)["t"], accel.trace(rays, method="stack-dist")["t"])
