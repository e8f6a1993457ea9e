"""What the RaycastingScene parity tests (test_raycasting*.py) share: open3d (or a skip), the
meshes, the two scenes built from the same meshes, rays and points around them, and the
comparison of closest hits that allows ties."""
import numpy as np
import pytest

from module_support import import_raycode

raycode = import_raycode()
o3d = pytest.importorskip("open3d", reason="open3d is not installed (the parity tests compare "
                                           "raycode.RaycastingScene with it)")
O3DScene = o3d.t.geometry.RaycastingScene

REL_T = 1e-4


def legacy_mesh(kind, shift=(0.0, 0.0, 0.0)):
    """One of Open3D's own watertight meshes (the legacy TriangleMesh), moved by shift."""
    make = {"sphere": lambda: o3d.geometry.TriangleMesh.create_sphere(1.0, 16),
            "torus": lambda: o3d.geometry.TriangleMesh.create_torus(1.0, 0.35, 24, 10),
            "box": o3d.geometry.TriangleMesh.create_box,
            "cylinder": lambda: o3d.geometry.TriangleMesh.create_cylinder(0.5, 1.5, 20, 3)}[kind]
    mesh = make()
    mesh.translate(shift)
    return mesh


def arrays(mesh):
    """(vertices (V, 3) float32, triangles (F, 3) uint32): Open3D's add_triangles dtypes."""
    return (np.asarray(mesh.vertices).astype(np.float32),
            np.asarray(mesh.triangles).astype(np.uint32))


# Three closed meshes apart from each other: a sphere, a torus, a box.
CLOSED = [("sphere", (0.0, 0.0, 0.0)), ("torus", (3.2, 0.0, 0.0)), ("box", (-3.0, -0.5, -0.5))]


def closed_meshes():
    return [arrays(legacy_mesh(k, s)) for k, s in CLOSED]


def open_mesh():
    """The sphere's upper half (z > 0.1): a cap, open at its rim."""
    v, f = arrays(legacy_mesh("sphere"))
    keep = (v[f][:, :, 2] > 0.1).all(axis=1)
    return v, f[keep]


def both_scenes(meshes):
    """(raycode.RaycastingScene, open3d's) of the same meshes, with their geometry ids."""
    mine, theirs = raycode.RaycastingScene(), O3DScene()
    for v, f in meshes:
        assert mine.add_triangles(v, f) == theirs.add_triangles(o3d.core.Tensor(v),
                                                                 o3d.core.Tensor(f))
    return mine, theirs


# The fixtures of both parity files (imported there by name): the closed meshes and the two
# scenes made of them, once per test module.
@pytest.fixture(scope="module")
def meshes():
    return closed_meshes()


@pytest.fixture(scope="module")
def scenes(meshes):
    return both_scenes(meshes)


def bounds(meshes):
    v = np.concatenate([m[0] for m in meshes])
    return v.min(axis=0), v.max(axis=0)


def random_rays(meshes, n, seed=1):
    """(n, 6) float32 rays: from around the meshes' box towards points inside it (hits and
    misses, some from inside a mesh), a sixth parallel to a coordinate plane, and unnormalised
    directions of different lengths."""
    lo, hi = bounds(meshes)
    rng = np.random.default_rng(seed)
    o = lo + (hi - lo) * rng.uniform(-0.3, 1.3, (n, 3))
    d = lo + (hi - lo) * rng.uniform(0, 1, (n, 3)) - o
    d[::6, 2] = 0.0
    d *= rng.uniform(0.2, 3.0, (n, 1))
    return np.concatenate([o, d], axis=1).astype(np.float32)


def random_points(meshes, n, seed=2):
    lo, hi = bounds(meshes)
    rng = np.random.default_rng(seed)
    return (lo + (hi - lo) * rng.uniform(-0.2, 1.2, (n, 3))).astype(np.float32)


def numpy_result(result):
    """An Open3D result (a Tensor or a dict of them) as numpy."""
    if isinstance(result, dict):
        return {k: v.numpy() for k, v in result.items()}
    return result.numpy()


def triangle_t(meshes, geom, prim, rays):
    """t along each ray (float64) to the plane of triangle prim of mesh geom."""
    out = np.empty(len(rays))
    for g in np.unique(geom):
        sel = geom == g
        v, f = meshes[g]
        tri = v[f[prim[sel]]].astype(np.float64)
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        o, d = rays[sel, 0:3].astype(np.float64), rays[sel, 3:6].astype(np.float64)
        out[sel] = np.einsum("ij,ij->i", tri[:, 0] - o, n) / np.einsum("ij,ij->i", d, n)
    return out


def assert_same_closest_hits(meshes, rays, mine, theirs):
    """Open3D's keys, dtypes and shapes; hit/miss identical; t within REL_T; the same geometry
    and triangle, except at ties, where Open3D's triangle lies at the same t along the ray."""
    assert set(mine) == set(theirs)
    for k in theirs:
        assert mine[k].dtype == theirs[k].dtype and mine[k].shape == theirs[k].shape, k
    flat = {k: v.reshape(len(rays), -1) for k, v in mine.items()}
    ref = {k: v.reshape(len(rays), -1) for k, v in theirs.items()}
    hit = ref["geometry_ids"][:, 0] != raycode.INVALID_ID
    assert np.array_equal(flat["geometry_ids"][:, 0] != raycode.INVALID_ID, hit)
    assert (flat["primitive_ids"][~hit] == raycode.INVALID_ID).all()
    assert np.isinf(flat["t_hit"][~hit]).all()
    assert (flat["primitive_uvs"][~hit] == 0).all() and (flat["primitive_normals"][~hit] == 0).all()
    t, t_ref = flat["t_hit"][hit, 0], ref["t_hit"][hit, 0]
    assert np.all(np.abs(t - t_ref) <= REL_T * np.abs(t_ref))
    same = ((flat["geometry_ids"][hit, 0] == ref["geometry_ids"][hit, 0])
            & (flat["primitive_ids"][hit, 0] == ref["primitive_ids"][hit, 0]))
    # Ties: Open3D's triangle is at raycode's t as well.
    other = ~same
    if other.any():
        t_theirs_tri = triangle_t(meshes, ref["geometry_ids"][hit, 0][other],
                                  ref["primitive_ids"][hit, 0][other], rays[hit][other])
        assert np.allclose(t_theirs_tri, t[other], rtol=REL_T), "a different triangle, not a tie"
    assert same.mean() > 0.99
    uv, uv_ref = flat["primitive_uvs"][hit][same], ref["primitive_uvs"][hit][same]
    assert np.allclose(uv, uv_ref, atol=1e-4)
    n, n_ref = flat["primitive_normals"][hit][same], ref["primitive_normals"][hit][same]
    assert np.allclose(n, n_ref, atol=1e-5)
    return {"rays": len(rays), "hits": int(hit.sum()), "ties": int(other.sum()),
            "max_rel_t": float((np.abs(t - t_ref) / np.abs(t_ref)).max()) if hit.any() else 0.0}
