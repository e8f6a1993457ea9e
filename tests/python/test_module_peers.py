"""The Python module against the ray tracers people move over from: Open3D's RaycastingScene on
Sponza and the Bunny, trimesh (with embreex when it is installed) on the Bunny. The same hits
within 1e-4 relative t; the rays on which they disagree are a tiny share, each grazing an edge
or the surface of a triangle (where a watertight test and Embree's may decide differently)."""
import numpy as np
import pytest

from module_support import import_raycode, shared_scene

raycode = import_raycode()

REL_T = 1e-4
EDGE = 1e-3     # barycentric distance to an edge that counts as on it
GRAZING = 1e-2  # |cos| between the ray and the normal that counts as grazing


SPONZA, BUNNY = "dabrovic_sponza.obj.gz", "stanford_bunny_bun_zipper.ply.gz"
_cases = {}


def load_case(name):
    """(name, scene, accel, rays (N, 6)): primary rays of the default camera and rays from the
    centre."""
    if name not in _cases:
        scene = raycode.Scene.load(shared_scene(name))
        accel = raycode.build(scene, methods=["raycode-geo", "stack-dist"])
        rays = np.concatenate([raycode.primary_rays(scene, width=200, height=150),
                               raycode.inside_rays(scene, width=100, height=100, seed=2)])
        _cases[name] = name, scene, accel, np.ascontiguousarray(rays[:, [0, 1, 2, 4, 5, 6]])
    return _cases[name]


def edge_or_grazing(scene, r6, prim, u, v, hit):
    """Per ray: whether its hit (where hit) lies on an edge or grazes its triangle."""
    out = np.zeros(len(r6), bool)
    if not hit.any():
        return out
    tri = scene.triangles[prim[hit]].astype(np.float64)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    d = r6[hit, 3:6].astype(np.float64)
    cos = np.abs(np.einsum("ij,ij->i", n, d)) / (np.linalg.norm(n, axis=1) * np.linalg.norm(d, axis=1))
    bary = np.minimum(np.minimum(u[hit], v[hit]), 1 - u[hit] - v[hit])
    out[hit] = (bary < EDGE) | (cos < GRAZING)
    return out


def compare(name, scene, r6, mine, theirs_t, theirs_prim, theirs_u, theirs_v):
    """Asserts the agreement described above; returns the figures."""
    hm, ht = mine["primitive_ids"] != raycode.MISS, theirs_prim != raycode.MISS
    both = hm & ht
    rel = np.abs(mine["t_hit"][both] - theirs_t[both]) / np.maximum(np.abs(theirs_t[both]), 1e-30)
    close = np.zeros(len(r6), bool)
    close[both] = rel <= REL_T
    agree = (~hm & ~ht) | close
    bad = ~agree
    explained = (edge_or_grazing(scene, r6, mine["primitive_ids"], mine["primitive_uvs"][:, 0],
                                 mine["primitive_uvs"][:, 1], hm)
                 | edge_or_grazing(scene, r6, theirs_prim, theirs_u, theirs_v, ht))
    figures = {"scene": name, "rays": len(r6), "hits": int(hm.sum()), "both_hit": int(both.sum()),
               "disagree": int(bad.sum()), "unexplained": int((bad & ~explained).sum()),
               "max_rel_t_agreeing": float(rel[rel <= REL_T].max()) if both.any() else 0.0,
               "same_prim": float((mine["primitive_ids"][both] == theirs_prim[both]).mean())}
    assert hm.mean() > 0.5, figures
    assert bad.mean() < 1e-3, figures
    assert not (bad & ~explained).any(), figures
    return figures


@pytest.mark.parametrize("name", [SPONZA, BUNNY])
def test_against_open3d(name, record_property):
    o3d = pytest.importorskip("open3d", reason="the open3d wheel is not installed")
    name, scene, accel, r6 = load_case(name)
    tris = scene.triangles
    mesh = o3d.t.geometry.TriangleMesh()
    mesh.vertex.positions = o3d.core.Tensor(np.ascontiguousarray(tris.reshape(-1, 3)))
    mesh.triangle.indices = o3d.core.Tensor(np.arange(3 * len(tris), dtype=np.uint32).reshape(-1, 3))
    rs = o3d.t.geometry.RaycastingScene()
    rs.add_triangles(mesh)
    theirs = {k: v.numpy() for k, v in rs.cast_rays(o3d.core.Tensor(r6)).items()}
    mine = accel.cast_rays(r6)
    for k in theirs:
        assert mine[k].dtype == theirs[k].dtype and mine[k].shape == theirs[k].shape, k
    # Open3D's miss values and ids, and normals alike where both hit the same triangle.
    assert np.array_equal(mine["geometry_ids"] == raycode.MISS, mine["primitive_ids"] == raycode.MISS)
    same = (mine["primitive_ids"] == theirs["primitive_ids"]) & (mine["primitive_ids"] != raycode.MISS)
    assert np.allclose(mine["primitive_normals"][same], theirs["primitive_normals"][same], atol=1e-4)
    assert np.allclose(mine["primitive_uvs"][same], theirs["primitive_uvs"][same], atol=1e-3)
    assert np.array_equal(mine["geometry_ids"], theirs["geometry_ids"])
    figures = compare(name, scene, r6, mine, theirs["t_hit"], theirs["primitive_ids"],
                      theirs["primitive_uvs"][:, 0], theirs["primitive_uvs"][:, 1])
    record_property("open3d", figures)
    # Occlusion agrees wherever the closest hits did.
    occ = rs.test_occlusions(o3d.core.Tensor(r6)).numpy()
    assert np.mean(occ != accel.test_occlusions(r6)) < 1e-3


def test_against_trimesh(record_property):
    # The Bunny only: without embreex, trimesh's own tracer is slow on Sponza.
    trimesh = pytest.importorskip("trimesh", reason="trimesh is not installed")
    name, scene, accel, r6 = load_case(BUNNY)
    tris = scene.triangles.astype(np.float64)
    mesh = trimesh.Trimesh(vertices=tris.reshape(-1, 3), faces=np.arange(3 * len(tris)).reshape(-1, 3),
                           process=False)
    r6 = r6[::4]
    index_tri = mesh.ray.intersects_first(r6[:, 0:3], r6[:, 3:6])
    hit = index_tri >= 0
    prim = np.where(hit, index_tri, raycode.MISS).astype(np.uint32)
    # trimesh gives the triangle; its t is the distance along the direction to that plane.
    t = np.full(len(r6), np.inf, np.float32)
    u = np.zeros(len(r6))
    v = np.zeros(len(r6))
    if hit.any():
        tri = tris[index_tri[hit]]
        o, d = r6[hit, 0:3].astype(np.float64), r6[hit, 3:6].astype(np.float64)
        e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
        p = np.cross(d, e2)
        det = np.einsum("ij,ij->i", e1, p)
        s = o - tri[:, 0]
        u[hit] = np.einsum("ij,ij->i", s, p) / det
        q = np.cross(s, e1)
        v[hit] = np.einsum("ij,ij->i", d, q) / det
        t[hit] = np.einsum("ij,ij->i", e2, q) / det
    mine = accel.cast_rays(r6)
    figures = compare(name, scene, r6, mine, t, prim, u, v)
    record_property("trimesh", figures)
