"""The query bindings of _raycode (python/src/query.cpp) against numpy brute force on a small
scene: closest points (both methods and auto), hit counts, hit lists, and the Open3D-style cast;
bad input is a ValueError naming the problem."""
import numpy as np
import pytest

from module_support import import_raycode

MISS = 0xFFFFFFFF


@pytest.fixture(scope="module")
def rc():
    return import_raycode()


@pytest.fixture(scope="module")
def small(rc):
    scene = rc.Scene.load("proc:spheres:300")
    accel = rc.build(scene, "sbvh", methods=["auto", "stack-dist", "raycode-geo", "wide4-stack", "wide8-stack"])
    return scene, accel, np.asarray(scene.triangles, np.float64)  # (F, 3, 3)


def brute_closest(tris, points):
    """The nearest point of every triangle, densely: the exact closest point of each triangle's
    plane when it falls inside, else the nearest point on the three edges (segments)."""
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    best = np.full(len(points), np.inf)
    for i, p in enumerate(points.astype(np.float64)):
        n = np.cross(b - a, c - a)
        nn = np.einsum("ij,ij->i", n, n)
        q = p - (np.einsum("ij,ij->i", p - a, n) / np.where(nn > 0, nn, 1))[:, None] * n
        # barycentric test of q
        def inside(q):
            c0 = np.einsum("ij,ij->i", np.cross(b - a, q - a), n)
            c1 = np.einsum("ij,ij->i", np.cross(c - b, q - b), n)
            c2 = np.einsum("ij,ij->i", np.cross(a - c, q - c), n)
            return (c0 >= 0) & (c1 >= 0) & (c2 >= 0) & (nn > 0)
        d = np.where(inside(q), np.linalg.norm(p - q, axis=1), np.inf)
        for s, e in ((a, b), (b, c), (c, a)):
            se = e - s
            ll = np.einsum("ij,ij->i", se, se)
            t = np.clip(np.einsum("ij,ij->i", p - s, se) / np.where(ll > 0, ll, 1), 0, 1)
            d = np.minimum(d, np.linalg.norm(p - (s + t[:, None] * se), axis=1))
        best[i] = d.min()
    return best


def brute_hits(tris, rays):
    """Möller–Trumbore in float64: (ray, prim, t) of every hit within [tmin, tmax]."""
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    e1, e2 = b - a, c - a
    out = []
    for r in rays.astype(np.float64):
        o, d, tmin, tmax = r[0:3], r[4:7], r[3], r[7]
        pv = np.cross(d, e2)
        det = np.einsum("ij,ij->i", e1, pv)
        ok = np.abs(det) > 1e-12
        inv = np.where(ok, 1.0 / np.where(ok, det, 1), 0)
        tv = o - a
        u = np.einsum("ij,ij->i", tv, pv) * inv
        qv = np.cross(tv, e1)
        v = (qv @ d) * inv
        t = np.einsum("ij,ij->i", e2, qv) * inv
        hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t >= tmin) & (t <= tmax)
        out.append((np.nonzero(hit)[0], t[hit]))
    return out


def query_points(scene, n=200, seed=1):
    lo, hi = scene.bounds.astype(np.float64)
    rng = np.random.default_rng(seed)
    return (lo + (hi - lo) * rng.uniform(-0.3, 1.3, (n, 3))).astype(np.float32)


def test_closest_points_match_brute_force(rc, small):
    scene, accel, tris = small
    pts = query_points(scene)
    want = brute_closest(tris, pts)
    results = {}
    for method in ("auto", "closest-stack", "closest-trail", "closest-wide4", "closest-wide8"):
        op = np.empty((len(pts), 3), np.float32)
        prim = np.empty(len(pts), np.uint32)
        uv = np.empty((len(pts), 2), np.float32)
        rc._raycode.closest_points_into(accel._core, pts, op, prim, uv, method, 2)
        got = np.linalg.norm(op.astype(np.float64) - pts, axis=1)
        np.testing.assert_allclose(got, want, rtol=1e-4, atol=1e-5)
        # The point is the prim's barycentric point (u: second corner, v: third).
        t = tris[prim]
        rebuilt = t[:, 0] + uv[:, :1] * (t[:, 1] - t[:, 0]) + uv[:, 1:] * (t[:, 2] - t[:, 0])
        np.testing.assert_allclose(rebuilt, op, atol=1e-4)
        results[method] = prim
    assert np.array_equal(results["closest-stack"], results["closest-trail"])


def test_queries_on_a_wide_only_accel(rc, small):
    """An accel built for wide8-stack alone (auto's layout) answers every query."""
    scene, _, tris = small
    accel = rc.build(scene, "sah", methods=["wide8-stack"])
    pts = query_points(scene, 50)
    op = np.empty((50, 3), np.float32)
    rc._raycode.closest_points_into(accel._core, pts, op, np.empty(50, np.uint32),
                                    np.empty((50, 2), np.float32), "auto", 1)
    np.testing.assert_allclose(np.linalg.norm(op.astype(np.float64) - pts, axis=1),
                               brute_closest(tris, pts), rtol=1e-4, atol=1e-5)
    with pytest.raises(RuntimeError, match="closest-stack"):
        rc._raycode.closest_points_into(accel._core, pts, op, np.empty(50, np.uint32),
                                        np.empty((50, 2), np.float32), "closest-stack", 1)
    rays = np.zeros((4, 8), np.float32)
    rays[:, 6], rays[:, 7] = 1.0, np.inf
    rays[:, 0:3] = scene.bounds[0] - 1
    counts = np.empty(4, np.uint32)
    rc._raycode.count_hits_into(accel._core, rays, counts, 1)
    assert np.array_equal(rc._raycode.list_hits(accel._core, rays, 1)[0], counts)


def test_closest_points_bad_input(rc, small):
    scene, accel, _ = small
    pts = query_points(scene, 5)
    pts[3, 1] = np.nan
    args = (np.empty((5, 3), np.float32), np.empty(5, np.uint32), np.empty((5, 2), np.float32))
    with pytest.raises(ValueError, match="point 3"):
        rc._raycode.closest_points_into(accel._core, pts, *args, "auto", 1)
    with pytest.raises(ValueError, match="closest-nope"):
        rc._raycode.closest_points_into(accel._core, query_points(scene, 5), *args, "closest-nope", 1)


def test_closest_points_empty_scene(rc):
    empty = rc.Scene.from_arrays(np.zeros((0, 3), np.float32), np.zeros((0, 3), np.int64))
    accel = rc.build(empty)
    prim = np.zeros(2, np.uint32)
    rc._raycode.closest_points_into(accel._core, np.zeros((2, 3), np.float32),
                                    np.empty((2, 3), np.float32), prim,
                                    np.empty((2, 2), np.float32), "auto", 1)
    assert (prim == MISS).all()


def test_hit_counts_and_lists_match_brute_force(rc, small):
    scene, accel, tris = small
    lo, hi = scene.bounds.astype(np.float64)
    rng = np.random.default_rng(2)
    n = 300
    o = lo + (hi - lo) * rng.uniform(-0.5, 1.5, (n, 3))
    d = lo + (hi - lo) * rng.uniform(0, 1, (n, 3)) - o
    rays = np.zeros((n, 8), np.float32)
    rays[:, 0:3], rays[:, 4:7], rays[:, 7] = o, d, np.inf
    rays[::3, 7] = 0.7  # bounded segments
    want = brute_hits(tris, rays)
    counts = np.empty(n, np.uint32)
    rc._raycode.count_hits_into(accel._core, rays, counts, 2)
    lc, prim, t, u, v = rc._raycode.list_hits(accel._core, rays, 2)
    assert np.array_equal(lc, counts)
    assert len(prim) == lc.sum() == len(t) == len(u) == len(v)
    starts = np.concatenate([[0], np.cumsum(lc, dtype=np.int64)])
    near_edge = 0
    for i, (wp, wt) in enumerate(want):
        gp, gt = prim[starts[i]:starts[i + 1]], t[starts[i]:starts[i + 1]]
        assert np.all(np.diff(gt) >= 0), i
        assert len(set(gp.tolist())) == len(gp), i  # each triangle once
        if set(gp.tolist()) != set(wp.tolist()):
            near_edge += 1  # float64 and the watertight test differ only on edges
            continue
        np.testing.assert_allclose(gt[np.argsort(gp)], wt[np.argsort(wp)], rtol=1e-4)
    assert near_edge <= n // 100


def test_cast_open3d_matches_trace(rc, small):
    scene, accel, tris = small
    f = len(tris)
    rng = np.random.default_rng(4)
    lo, hi = scene.bounds.astype(np.float64)
    n = 400
    o = lo + (hi - lo) * rng.uniform(-0.5, 1.5, (n, 3))
    d = lo + (hi - lo) * rng.uniform(0, 1, (n, 3)) - o
    rays6 = np.concatenate([o, d], axis=1).astype(np.float32)
    rays6[5, 3:] = 0  # zero direction: a miss, not an error
    geom = (np.arange(f) >= f // 2).astype(np.uint32)  # two geometries
    first = np.array([0, f // 2], np.uint32)
    normals = rng.normal(size=(f, 3)).astype(np.float32)
    out = dict(t=np.empty(n, np.float32), g=np.empty(n, np.uint32), p=np.empty(n, np.uint32),
               uv=np.empty((n, 2), np.float32), nrm=np.empty((n, 3), np.float32))
    rc._raycode.cast_open3d_into(accel._core, rays6, 0.0, np.inf, "closest", "auto", 2, geom,
                                 first, normals, out["t"], out["g"], out["p"], out["uv"],
                                 out["nrm"])
    keep = np.arange(n) != 5
    rays8 = np.zeros((n, 8), np.float32)
    rays8[:, 0:3], rays8[:, 4:7], rays8[:, 7] = rays6[:, :3], rays6[:, 3:], np.inf
    hits = accel.trace(rays8[keep], method="stack-dist", threads=1)
    hit = out["g"] != MISS
    assert not hit[5]
    assert np.isinf(out["t"][~hit]).all() and (out["p"][~hit] == MISS).all()
    assert (out["uv"][~hit] == 0).all() and (out["nrm"][~hit] == 0).all()
    assert np.array_equal(hit[keep], hits["prim"] != MISS)
    h = hits["prim"] != MISS
    gp = hits["prim"][h]
    np.testing.assert_array_equal(out["t"][keep][h], hits["t"][h])
    np.testing.assert_array_equal(out["g"][keep][h], geom[gp])
    np.testing.assert_array_equal(out["p"][keep][h], gp - first[geom[gp]])
    np.testing.assert_array_equal(out["nrm"][keep][h], normals[gp])
    anyo = np.empty(n, np.uint32)
    rc._raycode.cast_open3d_into(accel._core, rays6, 0.0, np.inf, "any", "auto", 2, geom, first,
                                 normals, np.empty(n, np.float32), np.empty(n, np.uint32), anyo,
                                 np.empty((n, 2), np.float32), np.empty((n, 3), np.float32))
    assert np.array_equal(anyo != MISS, hit)
    with pytest.raises(ValueError):
        rc._raycode.cast_open3d_into(accel._core, rays6, 0.0, np.inf, "closest", "auto", 2,
                                     geom[:-1], first, normals, out["t"], out["g"], out["p"],
                                     out["uv"], out["nrm"])
