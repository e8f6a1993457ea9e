"""The Python module raycode (python/, docs/python.md): scenes, builds, tracing with every method
and mode against brute, the GIL and Ctrl-C. (Inputs and errors: test_module_inputs.py.)"""
import signal
import subprocess
import sys
import textwrap
import threading
import time
from importlib import resources

import numpy as np
import pytest

from module_support import MODULE_SCENE, ROOT, accel, bits, brute, import_raycode, rays, scene  # noqa: F401 (fixtures)

raycode = import_raycode()

# --- scenes -----------------------------------------------------------------------------------

def test_scene_load_and_attributes(scene):
    tris = scene.triangles
    assert scene.name == MODULE_SCENE and scene.triangle_count == len(scene) == len(tris) > 0
    assert tris.dtype == np.float32 and tris.shape == (scene.triangle_count, 3, 3)
    assert not tris.flags.writeable
    b = scene.bounds
    assert b.shape == (2, 3) and b.dtype == np.float32
    assert np.array_equal(b[0], tris.reshape(-1, 3).min(axis=0))
    assert np.array_equal(b[1], tris.reshape(-1, 3).max(axis=0))
    assert sorted(raycode.procedural_scenes()) == ["atrium", "soup", "spheres", "terrain"]


def test_from_arrays_as_trimesh_and_open3d_hold_meshes(scene):
    tris = scene.triangles.reshape(-1, 3)
    # Shared vertices: unique corners and the faces indexing them.
    verts, faces = np.unique(tris, axis=0, return_inverse=True)
    faces = faces.reshape(-1, 3)
    for v, f in [(verts, faces), (verts.astype(np.float64), faces.astype(np.int32)),
                 (np.asfortranarray(verts), faces.astype(np.uint32)), (verts.tolist(), faces.tolist())]:
        s = raycode.Scene.from_arrays(v, f)
        assert s.name == "arrays" and s.triangle_count == scene.triangle_count
        assert np.array_equal(s.triangles, scene.triangles)
    a = raycode.build(raycode.Scene.from_arrays(verts, faces), "sah")
    r = raycode.generate_rays(scene, "primary", width=32, height=24)
    b = raycode.build(scene, "sah")
    assert np.array_equal(bits(a.trace(r)["hits"]), bits(b.trace(r)["hits"]))


def test_empty_scene_traces_misses():
    s = raycode.Scene.from_arrays(np.zeros((0, 3)), np.zeros((0, 3), np.int64))
    assert s.triangle_count == 0
    a = raycode.build(s)
    h = a.trace(origins=[[0, 0, 0]], directions=[[0, 0, 1]])
    assert h["prim"][0] == raycode.MISS and np.isinf(h["t"][0])


# --- builds -----------------------------------------------------------------------------------

@pytest.mark.parametrize("builder", raycode.BUILDERS)
def test_build_statistics(scene, builder):
    a = raycode.build(scene, builder, threads=1, epo=True, methods=raycode.METHODS)
    assert a.builder == builder and a.triangle_count == scene.triangle_count
    assert a.nodes == 2 * a.leaves - 1 and a.depth >= 1 and a.refs >= scene.triangle_count
    if builder != "sbvh":
        assert a.refs == scene.triangle_count  # only spatial splits reference a triangle twice
    assert a.sah_cost > 0 and a.epo is not None and a.epo > 0 and a.build_ms > 0
    assert a.peak_bytes > 0
    assert set(a.methods) == set(raycode.METHODS)
    assert a.layout_bytes["brute"] == 0
    node_bytes = {"wide4": 128, "wide8": 256}  # the wide nodes (docs/wide.md); 32 for the binary ones
    for m in raycode.METHODS[1:]:
        assert a.layout_bytes[m] == node_bytes.get(m.split("-")[0], 32) * a.layout_nodes[m] > 0
    st = a.stats()
    assert st["nodes"] == a.nodes and st["epo"] == a.epo
    assert raycode.build(scene, builder).epo is None
    # The tree is the same whatever the thread count.
    b = raycode.build(scene, builder, threads=2)
    assert (b.nodes, b.refs, b.sah_cost) == (a.nodes, a.refs, a.sah_cost)


def test_method_info_is_the_method_table(accel):
    info = raycode.method_info()
    assert list(info)[0] == "brute" and set(raycode.METHODS) <= set(info)
    assert "gpu-stack-aila" in info and info["gpu-stack-aila"]["runs"] == "gpu-only"
    keys = {"family", "layout", "width", "order", "state", "state_bytes", "stackless", "runs"}
    for m, d in info.items():
        assert set(d) == keys, m
        assert d == raycode.method_info(m)
        assert d["family"] == raycode.method_family(m)
        assert d["family"] in {"reference", "stack", "naive", "skip", "raycode", "trail",
                               "automaton"}
        assert d["order"] in {"none", "distance", "axis", "geometry", "fixed", "random"}
        assert d["state"] in {"none", "stack", "short-stack", "trail", "parent-links",
                              "skip-links"}
        assert d["stackless"] == (d["state"] not in ("stack", "none"))
        assert isinstance(d["width"], int) and isinstance(d["state_bytes"], int)
        if m in raycode.METHODS[1:]:  # the node size follows the width (wide: 32 per child)
            node = 32 if d["width"] == 2 else 32 * d["width"]
            assert accel.layout_bytes[m] == node * accel.layout_nodes[m]
    assert info["brute"] == {"family": "reference", "layout": "none", "width": 0,
                             "order": "none", "state": "none", "state_bytes": 0,
                             "stackless": False, "runs": "both"}
    assert info["stack-dist"]["state_bytes"] == 64 * 8 + 4
    assert info["wide8-stack"]["width"] == 8 and info["wide8-stack"]["family"] == "stack"
    assert info["dist-trail-short"]["stackless"] and info["dist-trail-short"]["state"] == "short-stack"
    with pytest.raises(ValueError, match="unknown method"):
        raycode.method_info("no-such-method")


def test_build_only_some_methods(scene, rays):
    # The methods of the layouts made: those of raycode-geo's node array, nothing else.
    a = raycode.build(scene, methods=["raycode-geo"])
    assert a.methods == ["raycode-geo", "raycode-trail", "dist-trail", "dist-trail-short"]
    a.trace(rays[:10], method="raycode-geo")
    # Any other method's layout is made on its first use (tests/python/test_pickle.py).
    a.trace(rays[:10], method="skip-fixed")
    a.trace(rays[:10], method="brute")
    assert {"skip-fixed", "brute"} <= set(a.methods)
    assert raycode.build(scene, methods="stack-dist").methods == ["stack-dist", "stack-axis",
                                                                   "stack-naive", "stack-random"]


# --- every method and mode against brute ------------------------------------------------------

def on_triangle_plane(scene, rays, hits):
    """Whether each hit point o + t d lies on its triangle's plane (to float rounding)."""
    tri = scene.triangles[hits["prim"]].astype(np.float64)
    p = rays[:, 0:3].astype(np.float64) + hits["t"][:, None].astype(np.float64) * rays[:, 4:7]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    dist = np.abs(np.einsum("ij,ij->i", p - tri[:, 0], n))
    scale = np.abs(p).max(axis=1) + np.abs(rays[:, 0:3]).max(axis=1) + 1.0
    return dist <= 1e-4 * scale


@pytest.mark.parametrize("method", raycode.METHODS)
def test_closest_hits_equal_brute(accel, rays, brute, method):
    h = accel.trace(rays, method=method, mode="closest")
    hit = brute["prim"] != raycode.MISS
    assert 0.2 * len(rays) < hit.sum() < len(rays)  # hits and misses both
    assert np.array_equal(h["prim"] != raycode.MISS, hit)
    assert np.array_equal(bits(h["t"]), bits(brute["t"]))
    # The same triangle, but for ties (two triangles at the same t: a shared edge).
    same = h["prim"] == brute["prim"]
    assert same.mean() > 0.999
    assert np.all(on_triangle_plane(accel.scene, rays[hit & ~same], h["hits"][hit & ~same]))


@pytest.mark.parametrize("method", raycode.METHODS)
def test_any_hits_agree_with_brute(accel, scene, rays, brute, method):
    h = accel.trace(rays, method=method, mode="any")
    hit = h["prim"] != raycode.MISS
    assert np.array_equal(hit, brute["prim"] != raycode.MISS)
    t = h["t"][hit]
    assert np.all(t >= brute["t"][hit]) and np.all(t >= rays[hit, 3]) and np.all(t <= rays[hit, 7])
    assert np.all(on_triangle_plane(scene, rays[hit], h["hits"][hit]))
    u, v = h["u"][hit], h["v"][hit]
    assert np.all((u >= 0) & (v >= 0) & (u + v <= 1 + 1e-6))
    assert np.all(np.isinf(h["t"][~hit]))


@pytest.mark.parametrize("method", ["brute", "stack-dist", "raycode-geo", "skip-random", "dist-trail"])
def test_counters(accel, rays, method):
    plain = accel.trace(rays, method=method)
    h = accel.trace(rays, method=method, count=True)
    assert np.array_equal(bits(h["hits"]), bits(plain["hits"]))  # the counting build finds the same
    for k in raycode.COUNTER_FIELDS + ("box_entered",):
        assert h[k].dtype == np.uint32 and h[k].shape == (len(rays),)
    assert np.array_equal(h["box_entered"] + h["box_beside"] + h["box_behind"] + h["box_beyond"],
                          h["box_tests"])
    if method == "brute":
        assert np.all(h["tri_tests"] == accel.triangle_count) and np.all(h["box_tests"] == 0)
    else:
        assert h["node_visits"].mean() > 1 and h["box_tests"].mean() > 1
        assert h["tri_tests"].mean() < accel.triangle_count / 10
    assert "box_tests" not in plain


def test_threads_and_seed(accel, rays):
    one = accel.trace(rays, method="stack-random", mode="any", threads=1, seed=4)
    two = accel.trace(rays, method="stack-random", mode="any", threads=2, seed=4)
    assert np.array_equal(bits(one["hits"]), bits(two["hits"]))
    c4 = accel.trace(rays, method="stack-random", count=True, seed=4)["box_tests"]
    c5 = accel.trace(rays, method="stack-random", count=True, seed=5)["box_tests"]
    assert not np.array_equal(c4, c5)


def test_sets_past_one_chunk_trace_as_one(scene, accel):
    # stack-random's order follows the index of a ray in the whole set, across the chunks.
    base = raycode.generate_rays(scene, "inside", width=300, height=300)
    n = raycode._raycode.TRACE_CHUNK
    assert len(base) > n
    whole = accel.trace(base, method="stack-random", mode="any", count=True)
    tail = accel.trace(base[n:], method="stack-random", mode="any", count=True)
    head = accel.trace(base[:n], method="stack-random", mode="any", count=True)
    assert np.array_equal(bits(whole["hits"][:n]), bits(head["hits"]))
    assert np.array_equal(whole["box_tests"][:n], head["box_tests"])
    # The tail traced alone starts again at index 0: a different order, the same closest hits.
    assert not np.array_equal(whole["box_tests"][n:], tail["box_tests"])


# --- Open3D's calls ---------------------------------------------------------------------------

def test_cast_rays_shapes_dtypes_and_misses(accel, scene, rays):
    r6 = rays[:600, [0, 1, 2, 4, 5, 6]].reshape(20, 30, 6)
    out = accel.cast_rays(r6)
    shapes = {"t_hit": ((20, 30), np.float32), "geometry_ids": ((20, 30), np.uint32),
              "primitive_ids": ((20, 30), np.uint32), "primitive_uvs": ((20, 30, 2), np.float32),
              "primitive_normals": ((20, 30, 3), np.float32)}
    assert set(out) == set(shapes)
    for k, (shape, dt) in shapes.items():
        assert out[k].shape == shape and out[k].dtype == dt, k
    ref = rays[:600].copy()
    ref[:, 3], ref[:, 7] = 0.0, np.inf
    h = accel.trace(ref)
    miss = (h["prim"] == raycode.MISS).reshape(20, 30)
    assert 0 < miss.sum() < miss.size
    assert np.array_equal(out["primitive_ids"].ravel(), h["prim"])
    assert np.array_equal(out["t_hit"].ravel(), h["t"])
    assert np.all(out["geometry_ids"][~miss] == 0) and np.all(out["geometry_ids"][miss] == raycode.MISS)
    assert np.all(out["primitive_uvs"][miss] == 0) and np.all(out["primitive_normals"][miss] == 0)
    n = out["primitive_normals"][~miss]
    assert np.allclose(np.linalg.norm(n, axis=1), 1, atol=1e-5)
    tri = scene.triangles[out["primitive_ids"][~miss]]
    g = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    assert np.all(np.einsum("ij,ij->i", n, g) > 0)
    occ = accel.test_occlusions(r6)
    assert occ.dtype == np.bool_ and occ.shape == (20, 30) and np.array_equal(occ, ~miss)
    # tfar below every hit: nothing occludes.
    near = accel.test_occlusions(r6, tnear=0.0, tfar=float(h["t"].min()) * 0.5)
    assert not near.any()


# --- the GIL and Ctrl-C -----------------------------------------------------------------------

def test_gil_is_released_while_tracing(scene):
    a = raycode.build(scene, methods=["brute"])
    rays = raycode.generate_rays(scene, "inside", width=128, height=128)
    ticks = [0]
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks[0] += 1

    t = threading.Thread(target=count)
    t.start()
    try:
        time.sleep(0.05)
        before = ticks[0]
        t0 = time.perf_counter()
        a.trace(rays, method="brute", threads=1)  # one chunk: the GIL is not taken back in it
        seconds = time.perf_counter() - t0
        during = ticks[0] - before
    finally:
        done.set()
        t.join()
    assert seconds > 0.05
    assert during > 1000, f"{during} ticks of the other thread in {seconds:.2f} s of tracing"


def test_one_accel_traced_from_many_python_threads(accel, rays, brute):
    results = [None] * 6
    methods = ["brute", "stack-dist", "raycode-geo", "dist-trail", "skip-fixed", "hapala"]

    def work(i):
        results[i] = accel.trace(rays, method=methods[i], threads=1 + i % 2)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(methods))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for m, r in zip(methods, results):
        assert np.array_equal(bits(r["t"]), bits(brute["t"])), m


def test_ctrl_c_stops_a_long_trace(tmp_path):
    script = tmp_path / "long_trace.py"
    script.write_text(textwrap.dedent("""
        import sys, time
        import numpy as np
        import raycode
        scene = raycode.Scene.load("proc:soup:2000")
        accel = raycode.build(scene, methods=["brute"])
        rays = np.tile(raycode.generate_rays(scene, "inside", width=256, height=256), (200, 1))
        print("tracing", flush=True)
        t0 = time.perf_counter()
        try:
            accel.trace(rays, method="brute", threads=1)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(3)
        print("finished", time.perf_counter() - t0, flush=True)
    """))
    p = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    try:
        assert p.stdout.readline().strip() == "tracing"
        time.sleep(1.0)
        t0 = time.perf_counter()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
        stopped = time.perf_counter() - t0
    finally:
        p.kill()
        p.wait()
    # 13M rays × 2000 triangles take minutes; a chunk of them, about 0.25 s (65536 rays at least).
    assert p.returncode == 3 and out.strip() == "interrupted", (p.returncode, out, err)
    # The whole trace takes minutes: stopping within a few chunks, even on a loaded machine, is
    # the interrupt at work.
    assert stopped < 30.0


# --- the package ------------------------------------------------------------------------------

def test_quickstart_and_the_readme_example_run(tmp_path):
    example = ROOT / "examples" / "quickstart.py"
    r = subprocess.run([sys.executable, str(example), "proc:soup:3000"], capture_output=True,
                       text=True, cwd=tmp_path, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "primary rays" in r.stdout and "cast_rays" in r.stdout
    readme = (ROOT / "README.md").read_text()
    block = readme.split("## Python", 1)[1].split("```python\n", 1)[1].split("```", 1)[0]
    scope = {}
    exec(compile(block, "README.md", "exec"), scope)
    assert scope["hits"]["t"].shape == (640 * 480,) and "box_tests" in scope["c"]
    assert scope["ans"]["primitive_normals"].shape == (640 * 480, 3)


def test_stubs_and_docstrings_are_shipped():
    files = resources.files("raycode")
    assert files.joinpath("py.typed").is_file()
    stub = files.joinpath("_raycode.pyi").read_text()
    assert "def trace_into(" in stub and "class Scene" in stub and "class Accel" in stub
    for f in [raycode.Scene.load, raycode.Scene.from_arrays, raycode.build, raycode.Accel.trace,
              raycode.Accel.cast_rays, raycode.Accel.test_occlusions, raycode.generate_rays]:
        assert f.__doc__ and len(f.__doc__) > 80, f
    assert set(raycode.__all__) <= set(dir(raycode))
