"""Pickling scenes and accels (compact bytes, nothing rebuilt on load, damaged bytes refused), the
indexed mesh of a scene, and lazy layouts: raycode.build makes auto's layout alone and any other
method's on first use, once, from several threads at once."""
import pickle
import threading

import numpy as np
import pytest

from module_support import bits, import_raycode, mixed_rays

raycode = import_raycode()

SCENE = "proc:spheres:3000"


@pytest.fixture(scope="module")
def scene():
    return raycode.Scene.load(SCENE)


@pytest.fixture(scope="module")
def rays(scene):
    return mixed_rays(raycode, scene, n=2000)


def quad_mesh():
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [-0.0, 2, 0]], np.float32)
    f = np.array([[0, 1, 2], [0, 2, 3], [3, 2, 4]], np.int64)
    return v, f


# --- the indexed mesh -------------------------------------------------------------------------

def test_from_arrays_keeps_the_indexed_mesh():
    v, f = quad_mesh()
    s = raycode.Scene.from_arrays(v, f.astype(np.int32))
    assert s.vertices.dtype == np.float32 and s.vertices.shape == (5, 3)
    assert s.faces.dtype == np.int64 and s.faces.shape == (3, 3)
    assert bits(s.vertices).tobytes() == bits(v).tobytes()  # -0 kept
    assert np.array_equal(s.faces, f)
    assert bits(s.vertices[s.faces]).tobytes() == bits(s.triangles).tobytes()
    for a in (s.vertices, s.faces):
        assert not a.flags.writeable
        with pytest.raises(ValueError):
            a[0, 0] = 7


def test_file_scenes_keep_their_mesh(tmp_path):
    p = tmp_path / "quad.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 9 9 9\nf 1 2 3\nf 1 3 4\n")
    s = raycode.Scene.load(p)
    assert s.vertices.shape == (4, 3)  # the file's shared vertices, the unused one gone
    assert s.faces.tolist() == [[0, 1, 2], [0, 2, 3]]
    assert np.array_equal(s.vertices[s.faces], s.triangles)


def test_a_soup_gets_a_welded_mesh(scene):
    v, f = scene.vertices, scene.faces
    assert len(f) == scene.triangle_count and len(v) < 3 * scene.triangle_count
    assert bits(v[f]).tobytes() == bits(scene.triangles).tobytes()
    assert len(np.unique(v, axis=0)) == len(v)  # each corner once


# --- pickling ---------------------------------------------------------------------------------

def test_scene_pickles_compactly_and_bit_exactly(scene):
    v, f = quad_mesh()
    for s in (scene, raycode.Scene.from_arrays(v, f, name="quad"),
              raycode.Scene.from_arrays(np.zeros((0, 3)), np.zeros((0, 3), int))):
        data = pickle.dumps(s)
        r = pickle.loads(data)
        assert isinstance(r, raycode.Scene) and r.name == s.name
        assert bits(r.triangles).tobytes() == bits(s.triangles).tobytes()
        assert np.array_equal(r.faces, s.faces) and np.array_equal(r.vertices, s.vertices)
    # The mesh is stored, not the soup: 12 bytes a vertex and 12 a face, against 36 a triangle.
    s = raycode.Scene.load(SCENE)
    assert len(pickle.dumps(s)) > 36 * s.triangle_count  # a soup not asked for its mesh
    s.vertices
    assert len(pickle.dumps(s)) < 24 * s.triangle_count + 4096


def test_accel_round_trip_traces_the_same_hits_with_every_method(scene, rays):
    a = raycode.build(scene, methods=raycode.METHODS)
    r = pickle.loads(pickle.dumps(a))
    assert r.methods == a.methods and r.layout_bytes == a.layout_bytes
    assert (r.nodes, r.refs, r.sah_cost, r.builder) == (a.nodes, a.refs, a.sah_cost, a.builder)
    for m in raycode.METHODS:
        for mode in raycode.MODES:
            assert bits(r.trace(rays, method=m, mode=mode)["hits"]).tobytes() == \
                bits(a.trace(rays, method=m, mode=mode)["hits"]).tobytes(), (m, mode)


def test_accel_pickle_holds_no_rebuild_and_is_compact(scene, rays):
    a = raycode.build(scene)
    auto = a.auto_method
    data = pickle.dumps(a)
    scene_bytes = len(pickle.dumps(scene))
    # The scene once, the tree (44 bytes a node, 4 a reference) and auto's layout (its nodes and,
    # for a wide one, its leaf blocks: 160 bytes for up to four references), little more.
    tree = 44 * a.nodes + 4 * a.refs
    assert len(data) < scene_bytes + tree + a.layout_bytes[auto] + 60 * a.refs + 8192
    r = pickle.loads(data)
    assert r.methods == a.methods  # only what was made, nothing rebuilt on load
    assert bits(r.trace(rays)["hits"]).tobytes() == bits(a.trace(rays)["hits"]).tobytes()
    # A method not made before the pickle is made after it, from the scene that came with it.
    assert "skip-fixed" not in r.methods
    assert bits(r.trace(rays, method="skip-fixed")["hits"]).tobytes() == \
        bits(a.trace(rays, method="skip-fixed")["hits"]).tobytes()
    # One scene object in the pickle of a scene and its accel.
    s2, a2 = pickle.loads(pickle.dumps((scene, a)))
    assert a2.scene is s2


def test_damaged_or_foreign_bytes_are_value_errors(scene):
    from raycode._accel import _accel_from_state
    from raycode._scene import _scene_from_bytes
    a = raycode.build(scene, methods=["stack-dist"])
    data = raycode._raycode.accel_to_bytes(a._core, scene._core)
    for n in (0, 10, 31, 32, 100, len(data) // 2, len(data) - 1):
        with pytest.raises(ValueError, match="truncated"):
            _accel_from_state(scene, data[:n], False)
    flipped = bytearray(data)
    flipped[len(data) // 2] ^= 1
    with pytest.raises(ValueError, match="checksum"):
        _accel_from_state(scene, bytes(flipped), False)
    other_version = bytearray(data)
    other_version[8] = 77
    with pytest.raises(ValueError, match="version 77"):
        _accel_from_state(scene, bytes(other_version), False)
    with pytest.raises(ValueError, match="bad magic"):
        _accel_from_state(scene, b"RCSCENE1" + data[8:], False)
    with pytest.raises(ValueError, match="another scene"):
        _accel_from_state(raycode.Scene.load("proc:spheres:2000"), data, False)
    sdata = scene._core.to_bytes()
    for n in (0, 79, 80, len(sdata) - 1):
        with pytest.raises(ValueError, match="truncated"):
            _scene_from_bytes(sdata[:n])
    with pytest.raises(ValueError, match="version"):
        _scene_from_bytes(sdata[:8] + b"\x09" + sdata[9:])
    with pytest.raises(ValueError, match="bad magic"):
        _scene_from_bytes(data)


# --- lazy layouts -----------------------------------------------------------------------------

def test_build_makes_only_autos_layout(scene, rays):
    a = raycode.build(scene)
    every = raycode.build(scene, methods=raycode.METHODS)
    assert a.auto_method == every.auto_method
    assert a.auto_method in a.methods and len(a.methods) < len(every.methods)
    assert sum(a.layout_bytes.values()) < sum(every.layout_bytes.values()) / 2
    # Every other method works, its layout made on first use, with the hits of a full build.
    for m in raycode.METHODS:
        assert bits(a.trace(rays, method=m)["hits"]).tobytes() == \
            bits(every.trace(rays, method=m)["hits"]).tobytes(), m
    assert set(a.methods) == set(every.methods)
    assert a.prepare("auto") == a.auto_method and a.prepare("stack-dist") == "stack-dist"
    with pytest.raises(ValueError, match="unknown method"):
        a.prepare("no-such-method")


def test_two_threads_making_one_layout_at_once(scene, rays):
    for _ in range(3):
        a = raycode.build(scene)
        results, errors = {}, []
        barrier = threading.Barrier(4)

        def work(i, method):
            try:
                barrier.wait()
                results[i] = a.trace(rays, method=method, threads=1)["hits"]
            except Exception as e:  # noqa: BLE001 (reported below)
                errors.append(e)

        methods = ["raycode-geo", "raycode-geo", "stack-dist", "auto"]
        threads = [threading.Thread(target=work, args=(i, m)) for i, m in enumerate(methods)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert not errors, errors
        assert bits(results[0]).tobytes() == bits(results[1]).tobytes()
        assert np.array_equal(results[0]["t"], results[2]["t"])
        assert np.array_equal(results[0]["t"], results[3]["t"])
