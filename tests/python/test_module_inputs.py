"""The Python module's inputs (docs/python.md): other dtypes and layouts converted, origins and
directions, empty arrays, and every wrong shape, dtype, ray, argument, scene and limit as the
error a Python user expects (ValueError, FileNotFoundError, RuntimeError)."""
import errno
import tracemalloc

import numpy as np
import pytest

from module_support import accel, bits, import_raycode, rays, scene  # noqa: F401 (fixtures)

raycode = import_raycode()


# --- inputs: dtypes, layouts, shapes ----------------------------------------------------------

def test_other_dtypes_and_layouts_are_converted(accel, rays):
    ref = accel.trace(rays)
    variants = {
        "float64": rays.astype(np.float64),
        "fortran": np.asfortranarray(rays),
        "strided rows": np.repeat(rays, 2, axis=0)[::2],
        "column view": np.concatenate([rays, rays], axis=1)[:, :8],
        "list": rays.tolist(),
        "big-endian": rays.astype(">f4"),
        "unaligned": np.frombuffer(b"x" + rays.tobytes(), np.float32, offset=1).reshape(-1, 8),
    }
    for name, r in variants.items():
        h = accel.trace(r)
        assert np.array_equal(bits(h["hits"]), bits(ref["hits"])), name
    # Integer rays: converted to float32 like any other real dtype.
    ir = np.array([[0, 0, -100, 0, 0, 0, 1, 1000], [0, 0, -100, 0, 0, 1, 0, 1000]], np.int64)
    assert np.array_equal(bits(accel.trace(ir)["hits"]), bits(accel.trace(ir.astype(np.float32))["hits"]))


def test_origins_and_directions(accel, rays):
    ref = accel.trace(rays)
    h = accel.trace(origins=rays[:, 0:3], directions=rays[:, 4:7], tmin=rays[:, 3], tmax=rays[:, 7])
    assert np.array_equal(bits(h["hits"]), bits(ref["hits"]))
    # Scalar tmin / tmax, float64 inputs.
    r = rays.copy()
    r[:, 3], r[:, 7] = 0.0, np.inf
    h = accel.trace(origins=rays[:, 0:3].astype(np.float64), directions=rays[:, 4:7].astype(np.float64))
    assert np.array_equal(bits(h["hits"]), bits(accel.trace(r)["hits"]))


def test_results_are_views_of_one_hits_array(accel, rays):
    h = accel.trace(rays)
    assert h["hits"].dtype == raycode.HIT_DTYPE and h["hits"].shape == (len(rays),)
    for k, dt in [("t", np.float32), ("prim", np.uint32), ("u", np.float32), ("v", np.float32)]:
        assert h[k].dtype == dt and h[k].shape == (len(rays),)
        assert np.shares_memory(h[k], h["hits"])


def test_empty_arrays(accel):
    for empty in [np.empty((0, 8), np.float32), np.empty((0, 8)), []]:
        if isinstance(empty, list):
            with pytest.raises(ValueError, match=r"\(N, 8\)"):
                accel.trace(empty)
            continue
        h = accel.trace(empty, count=True)
        assert all(len(h[k]) == 0 for k in h)
        assert h["t"].dtype == np.float32 and h["box_tests"].dtype == np.uint32
    o = accel.cast_rays(np.empty((0, 6)))
    assert o["t_hit"].shape == (0,) and o["primitive_normals"].shape == (0, 3)
    assert accel.test_occlusions(np.empty((0, 6))).shape == (0,)


@pytest.mark.parametrize("bad", [np.zeros((5, 7)), np.zeros(8), np.zeros((2, 4, 8)), np.zeros((5, 8, 1)),
                                 np.array([["a"] * 8]), np.zeros((3, 8), dtype=object),
                                 np.zeros((3, 8), dtype=np.complex64)])
def test_wrong_shapes_and_dtypes(accel, bad):
    with pytest.raises(ValueError, match="rays"):
        accel.trace(bad)


def test_wrong_origin_direction_arguments(accel):
    with pytest.raises(ValueError, match="differ in shape"):
        accel.trace(origins=np.zeros((3, 3)), directions=np.ones((4, 3)))
    with pytest.raises(ValueError, match="origins"):
        accel.trace(origins=np.zeros((3, 2)), directions=np.ones((3, 2)))
    with pytest.raises(ValueError, match="tmax"):
        accel.trace(origins=np.zeros((3, 3)), directions=np.ones((3, 3)), tmax=np.ones(4))
    with pytest.raises(ValueError, match="not both"):
        accel.trace(np.zeros((3, 8)), origins=np.zeros((3, 3)), directions=np.ones((3, 3)))
    with pytest.raises(ValueError, match="give rays"):
        accel.trace()


@pytest.mark.parametrize("column,value,message", [(4, np.nan, "ray 2: direction is NaN"),
                                                  (0, np.inf, "ray 2: origin is NaN or infinite"),
                                                  (3, -1.0, "ray 2: tmin is negative"),
                                                  (7, np.nan, "ray 2: tmin or tmax is NaN")])
def test_untraceable_rays_are_value_errors(accel, rays, column, value, message):
    r = rays[:5].copy()
    r[2, column] = value
    with pytest.raises(ValueError, match=message):
        accel.trace(r)


def test_zero_direction_is_a_value_error_but_an_open3d_miss(accel, rays):
    r = rays[:5].copy()
    r[3, 4:7] = 0.0
    with pytest.raises(ValueError, match="ray 3: direction is zero"):
        accel.trace(r)
    o = accel.cast_rays(r[:, [0, 1, 2, 4, 5, 6]])
    assert o["primitive_ids"][3] == raycode.MISS and np.isinf(o["t_hit"][3])


def test_contiguous_float32_rays_are_not_copied(accel):
    # tracemalloc sees numpy's buffers: tracing C-order float32 rays allocates the results
    # (16 bytes a ray) and no copy of the rays (32 bytes a ray); float64 rays need one.
    n = 400_000
    rng = np.random.default_rng(1)
    rays = np.zeros((n, 8), np.float32)
    rays[:, 0:3] = rng.uniform(-1, 1, (n, 3))
    rays[:, 4:7] = rng.normal(size=(n, 3))
    rays[:, 7] = np.inf
    rays64 = rays.astype(np.float64)

    def peak(r):
        tracemalloc.start()
        try:
            out = accel.trace(r, method="stack-dist")
            return tracemalloc.get_traced_memory()[1], out
        finally:
            tracemalloc.stop()

    p32, _ = peak(rays)
    p64, _ = peak(rays64)
    assert p32 < 16 * n + 0.25 * rays.nbytes, p32
    assert p64 >= rays.nbytes + 16 * n, p64


# --- errors -----------------------------------------------------------------------------------

def test_missing_file_is_file_not_found(tmp_path):
    missing = tmp_path / "no" / "such.obj"
    with pytest.raises(FileNotFoundError, match="no such file") as e:
        raycode.Scene.load(missing)
    assert e.value.errno == errno.ENOENT and str(e.value).startswith(str(missing))


def test_bad_scenes_are_value_errors(tmp_path):
    garbage = tmp_path / "garbage.obj.gz"
    garbage.write_bytes(b"not gzip at all")
    with pytest.raises(ValueError, match="garbage.obj.gz"):
        raycode.Scene.load(garbage)
    with pytest.raises(ValueError, match="unknown procedural scene"):
        raycode.Scene.load("proc:nope")
    with pytest.raises(ValueError, match="SIZE must be a positive integer"):
        raycode.Scene.load("proc:soup:0")
    with pytest.raises(ValueError, match="empty scene name"):
        raycode.Scene.load("")
    with pytest.raises(ValueError):
        raycode.Scene.load(tmp_path)  # a folder


def test_limits_are_runtime_errors(scene, accel):
    with pytest.raises(RuntimeError, match="too large"):
        raycode.Scene.load("proc:soup:999999999")
    with pytest.raises(RuntimeError, match="more than the maximum"):
        accel.trace(np.zeros((0, 8), np.float32), threads=raycode.MAX_THREADS + 1)
    with pytest.raises(RuntimeError, match="more than the maximum"):
        raycode.build(scene, threads=raycode.MAX_THREADS + 1)
    with pytest.raises(RuntimeError, match="2\\^31"):
        raycode.generate_rays(scene, "primary", width=65536, height=65536)


def test_bad_arguments_are_value_errors(scene, accel, rays):
    with pytest.raises(ValueError, match="unknown method 'nope'"):
        accel.trace(rays, method="nope")
    with pytest.raises(ValueError, match="closest"):
        accel.trace(rays, mode="nearest")
    with pytest.raises(ValueError, match="sah"):
        raycode.build(scene, "kd")
    with pytest.raises(ValueError, match="unknown method"):
        raycode.build(scene, methods=["stack-dist", "bogus"])
    with pytest.raises(ValueError, match="threads"):
        accel.trace(rays, threads=-1)
    with pytest.raises(ValueError, match="threads"):
        accel.trace(rays, threads=1.5)
    with pytest.raises(ValueError, match="scene"):
        raycode.build("proc:soup")
    with pytest.raises(ValueError, match="kind"):
        raycode.generate_rays(scene, "sideways")
    with pytest.raises(ValueError, match="positive"):
        raycode.generate_rays(scene, "primary", width=0)
    with pytest.raises(ValueError, match="eye"):
        raycode.generate_rays(scene, "primary", eye=(0, np.nan, 0))


def test_bad_meshes_are_value_errors():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    with pytest.raises(ValueError, match="face 1: vertex index 3 is out of range"):
        raycode.Scene.from_arrays(v, [[0, 1, 2], [0, 1, 3]])
    with pytest.raises(ValueError, match="out of range"):
        raycode.Scene.from_arrays(v, [[0, 1, -1]])
    with pytest.raises(ValueError, match="integer"):
        raycode.Scene.from_arrays(v, np.array([[0, 1, 2]], np.float64))
    with pytest.raises(ValueError, match=r"\(V, 3\)"):
        raycode.Scene.from_arrays(v[:, :2], [[0, 1, 2]])
    with pytest.raises(ValueError, match=r"\(F, 3\)"):
        raycode.Scene.from_arrays(v, [0, 1, 2])
    bad = v.copy()
    bad[1, 2] = np.nan
    with pytest.raises(ValueError, match="triangle 0 has a NaN"):
        raycode.Scene.from_arrays(bad, [[0, 1, 2]])
