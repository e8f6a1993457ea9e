"""raycode.RaycastingScene against Open3D 0.20's RaycastingScene, ray calls: the same keys,
shapes, dtypes and miss values; hit/miss identical, t within 1e-4 relative, the same triangle
except at ties; occlusion identical; hit counts and hit lists identical except on rays that
cross an edge; several meshes with their geometry ids; Open3D's pinhole rays to the bit; Open3D
tensors and meshes in; bad input. (test_raycasting_points.py: the point queries.)"""
import numpy as np
import pytest

from raycasting_support import (O3DScene, assert_same_closest_hits, both_scenes,  # noqa: F401
                                legacy_mesh, meshes, numpy_result, o3d, random_rays, raycode,
                                scenes)
from module_support import shared_scene


@pytest.fixture(scope="module")
def rays(meshes):
    return random_rays(meshes, 6000)


def test_cast_rays_matches_open3d(meshes, scenes, rays, record_property):
    mine, theirs = scenes
    got = mine.cast_rays(rays)
    figures = assert_same_closest_hits(meshes, rays, got, numpy_result(theirs.cast_rays(rays)))
    record_property("cast_rays", figures)
    # Every mesh is hit, and its ids are its own.
    assert set(np.unique(got["geometry_ids"])) == {0, 1, 2, raycode.INVALID_ID}
    for g, (v, f) in enumerate(meshes):
        sel = got["geometry_ids"] == g
        assert got["primitive_ids"][sel].max() < len(f)


def test_leading_shapes_and_methods(meshes, scenes, rays):
    mine, theirs = scenes
    grid = rays[:6000].reshape(20, 30, 10, 6)
    got = mine.cast_rays(grid)
    assert_same_closest_hits(meshes, rays, got, numpy_result(theirs.cast_rays(grid)))
    assert got["t_hit"].shape == (20, 30, 10) and got["primitive_uvs"].shape == (20, 30, 10, 2)
    assert mine.test_occlusions(grid).shape == (20, 30, 10)
    assert mine.count_intersections(grid).shape == (20, 30, 10)
    # Every method gives the closest hits that auto gives, bit for bit in t.
    for method in ("stack-dist", "raycode-geo", "dist-trail"):
        other = mine.cast_rays(rays, method=method)
        assert np.array_equal(other["t_hit"], mine.cast_rays(rays)["t_hit"]), method
    # Strided and float64 rays are converted; the answers stay the same.
    wide = np.zeros((len(rays), 12), np.float64)
    wide[:, ::2] = rays
    assert np.array_equal(mine.cast_rays(wide[:, ::2])["t_hit"], mine.cast_rays(rays)["t_hit"])


def test_rays_that_cannot_be_traced_are_misses(scenes):
    mine, theirs = scenes
    bad = np.array([[0, 0, -5, 0, 0, 0], [np.nan, 0, -5, 0, 0, 1], [0, 0, -5, np.nan, 0, 1],
                    [0, 0, -5, np.inf, 0, 1], [0, 0, -5, 0, 0, 1]], np.float32)
    got, ref = mine.cast_rays(bad), numpy_result(theirs.cast_rays(bad))
    assert np.array_equal(got["geometry_ids"], ref["geometry_ids"])
    assert list(got["geometry_ids"][:4]) == [raycode.INVALID_ID] * 4
    assert np.isclose(got["t_hit"][4], ref["t_hit"][4], rtol=1e-4)
    assert np.array_equal(mine.test_occlusions(bad), numpy_result(theirs.test_occlusions(bad)))


@pytest.mark.parametrize("tnear,tfar", [(0.0, np.inf), (0.0, 0.5), (0.3, 2.0), (-2.0, 0.4),
                                        (2.0, 1.0), (0.0, float("nan"))])
def test_occlusions_match_open3d(scenes, rays, tnear, tfar):
    mine, theirs = scenes
    got = mine.test_occlusions(rays, tnear=tnear, tfar=tfar)
    # Embree wants tnear >= 0 and finds some hits behind the origin, not all: raycode takes a
    # negative tnear as 0, the value to compare with.
    ref = numpy_result(theirs.test_occlusions(rays, tnear=max(tnear, 0.0), tfar=tfar))
    assert got.dtype == ref.dtype == np.bool_ and got.shape == ref.shape
    # A ray whose hit lies at tnear or tfar itself may go either way (float rounding of t).
    assert np.mean(got != ref) < 1e-3
    if not tnear <= tfar:
        assert not got.any()


def edge_rays(mine, rays, tol=1e-4):
    """Rays that cross a triangle within tol (barycentric) of its edge or vertex."""
    lx = mine.list_intersections(rays)
    uv = lx["primitive_uvs"]
    near = np.minimum(np.minimum(uv[:, 0], uv[:, 1]), 1 - uv[:, 0] - uv[:, 1]) < tol
    out = np.zeros(len(rays), bool)
    out[lx["ray_ids"][near]] = True
    return out


def test_count_intersections_matches_open3d(scenes, rays, record_property):
    mine, theirs = scenes
    got, ref = mine.count_intersections(rays), numpy_result(theirs.count_intersections(rays))
    assert got.dtype == ref.dtype == np.int32 and got.shape == ref.shape
    differ = got != ref
    record_property("count_differ", int(differ.sum()))
    # Open3D counts an edge shared by two triangles of one mesh once, raycode each triangle.
    assert not (differ & ~edge_rays(mine, rays)).any()
    assert (got > 1).mean() > 0.1


def test_list_intersections_matches_open3d(meshes, scenes, rays):
    mine, theirs = scenes
    got, ref = mine.list_intersections(rays), numpy_result(theirs.list_intersections(rays))
    assert set(got) == set(ref) == {"ray_splits", "ray_ids", "geometry_ids", "primitive_ids",
                                    "primitive_uvs", "t_hit"}
    for k in ref:
        assert got[k].dtype == ref[k].dtype and got[k].shape[1:] == ref[k].shape[1:], k
    assert got["ray_splits"].shape == (len(rays) + 1,)
    counts = np.diff(got["ray_splits"].astype(np.int64))
    assert np.array_equal(counts, mine.count_intersections(rays))
    assert np.array_equal(got["ray_ids"], np.repeat(np.arange(len(rays)), counts))
    ref_counts = np.diff(ref["ray_splits"].astype(np.int64))
    same = (counts == ref_counts) & ~edge_rays(mine, rays)
    assert same.mean() > 0.99
    # Per ray the same hits; raycode lists them by t, Open3D in its traversal's order.
    for i in np.nonzero(same & (counts > 0))[0][:400]:
        a, b = slice(*got["ray_splits"][i:i + 2]), slice(*ref["ray_splits"][i:i + 2])
        assert np.all(np.diff(got["t_hit"][a]) >= 0)
        order = np.lexsort((ref["primitive_ids"][b], ref["t_hit"][b]))
        assert np.allclose(got["t_hit"][a], ref["t_hit"][b][order], rtol=1e-4)
        key = sorted(zip(got["geometry_ids"][a], got["primitive_ids"][a]))
        assert key == sorted(zip(ref["geometry_ids"][b], ref["primitive_ids"][b]))


def test_empty_scene_is_open3d_s(rays):
    mine, theirs = raycode.RaycastingScene(), O3DScene()
    few = rays[:10]
    got, ref = mine.cast_rays(few), numpy_result(theirs.cast_rays(few))
    for k in ref:
        assert np.array_equal(got[k], ref[k]) and got[k].dtype == ref[k].dtype, k
    assert np.array_equal(mine.test_occlusions(few), numpy_result(theirs.test_occlusions(few)))
    assert np.array_equal(mine.count_intersections(few),
                          numpy_result(theirs.count_intersections(few)))
    lx, lref = mine.list_intersections(few), numpy_result(theirs.list_intersections(few))
    for k in lref:
        assert np.array_equal(lx[k], lref[k]) and lx[k].dtype == lref[k].dtype, k
    got = mine.cast_rays(np.zeros((0, 6), np.float32))
    assert got["t_hit"].shape == (0,) and got["primitive_normals"].shape == (0, 3)


def test_geometry_ids_and_lazy_rebuild(meshes):
    rs = raycode.RaycastingScene()
    ray = np.array([[0, 0, -5, 0, 0, 1], [3.2, 1.0, -5, 0, 0, 1]], np.float32)  # sphere; torus
    assert rs.add_triangles(*meshes[0]) == 0
    assert list(rs.cast_rays(ray)["geometry_ids"]) == [0, raycode.INVALID_ID]
    # An empty mesh takes an id too; a mesh added after a query is seen by the next one.
    assert rs.add_triangles(np.zeros((0, 3), np.float32), np.zeros((0, 3), np.uint32)) == 1
    assert rs.add_triangles(*meshes[1]) == 2
    got = rs.cast_rays(ray)
    assert list(got["geometry_ids"]) == [0, 2]
    assert got["primitive_ids"][1] < len(meshes[1][1])
    assert rs.geometry_count == 3 and rs.triangle_count == len(meshes[0][1]) + len(meshes[1][1])


def test_meshes_and_tensors_are_accepted(meshes, rays):
    o3d_rays = o3d.core.Tensor(rays)
    legacy = legacy_mesh("torus", (3.2, 0.0, 0.0))
    tmesh = o3d.t.geometry.TriangleMesh.from_legacy(legacy)  # Float32 positions, Int64 indices
    ref = O3DScene()
    ref.add_triangles(tmesh)
    expected = numpy_result(ref.cast_rays(o3d_rays))
    for mesh in (tmesh, legacy):
        rs = raycode.RaycastingScene(nthreads=1, device=o3d.core.Device("CPU:0"))
        assert rs.add_triangles(mesh) == 0
        got = rs.cast_rays(o3d_rays)
        assert isinstance(got["t_hit"], np.ndarray)
        assert np.array_equal(got["geometry_ids"], expected["geometry_ids"])
    trimesh = pytest.importorskip("trimesh")
    rs = raycode.RaycastingScene()
    rs.add_triangles(trimesh.Trimesh(*meshes[1], process=False))
    rs.add_triangles(o3d.core.Tensor(meshes[0][0]), o3d.core.Tensor(meshes[0][1]))
    assert (rs.cast_rays(rays)["geometry_ids"] != raycode.INVALID_ID).any()
    # The Accel and Scene calls take tensors too (they were refused as "dtype object").
    scene = raycode.Scene.from_arrays(o3d.core.Tensor(meshes[0][0]), o3d.core.Tensor(meshes[0][1]))
    down = np.zeros((3, 8), np.float32) + [0, 0, -5, 0, 0, 0, 1, np.inf]
    hits = raycode.build(scene).trace(o3d.core.Tensor(down))
    assert (hits["prim"] != raycode.MISS).all()


def test_pinhole_rays_are_open3d_s_to_the_bit():
    k = np.array([[300.0, 0.5, 160.0], [0, 280.0, 120.0], [0, 0, 1]])
    e = np.eye(4)
    e[:3, :3] = np.linalg.qr(np.random.default_rng(5).normal(size=(3, 3)))[0]
    e[:3, 3] = [0.3, -1.0, 4.0]
    cases = [((60.0, [0, 0, 0], [-1, -2, -5], [0, 1, 0], 64, 48), {}),
             ((), dict(fov_deg=90, center=[1, 2, 3], eye=[4, 5, 6], up=[0, 0, 1], width_px=33,
                       height_px=17)),
             ((k, e, 40, 30), {}),
             ((), dict(intrinsic_matrix=o3d.core.Tensor(k), extrinsic_matrix=e, width_px=7,
                       height_px=5))]
    for args, kwargs in cases:
        got = raycode.RaycastingScene.create_rays_pinhole(*args, **kwargs)
        ref = O3DScene.create_rays_pinhole(*args, **kwargs).numpy()
        assert got.dtype == ref.dtype and got.shape == ref.shape
        assert np.array_equal(got, ref)
    assert raycode.RaycastingScene().create_rays_pinhole(60, [0, 0, 0], [0, 0, -5], [0, 1, 0],
                                                         0, 3).shape == (3, 0, 6)


def test_bad_input(scenes, rays):
    mine, _ = scenes
    cases = [
        (lambda: mine.cast_rays(rays[:, :3]), "rays: expected shape \\(\\.\\.\\., 6\\)"),
        (lambda: mine.cast_rays(rays[0]), "rays: expected shape"),
        (lambda: mine.cast_rays(rays.astype(complex)), "real-valued"),
        (lambda: mine.cast_rays(rays, nthreads=1.5), "nthreads"),
        (lambda: mine.test_occlusions(rays, tnear="a"), "tnear"),
        (lambda: mine.count_intersections(np.zeros((4, 5), np.float32)), "rays"),
        (lambda: mine.add_triangles(np.zeros((4, 2), np.float32), np.zeros((1, 3), np.uint32)),
         "vertex_positions: expected shape \\(N, 3\\)"),
        (lambda: mine.add_triangles(np.zeros((4, 3)), np.zeros((1, 3), np.float32)),
         "integer dtype"),
        (lambda: mine.add_triangles(np.zeros((4, 3)), [[0, 1, 4]]),
         "vertex index 4 is out of range"),
        (lambda: mine.add_triangles(np.zeros((4, 3)), [[0, 1, -1]]), "vertex index -1"),
        (lambda: mine.add_triangles([[0, 0, 0], [1, 0, np.nan], [0, 1, 0]], [[0, 1, 2]]),
         "vertex 1 is not finite"),
        (lambda: mine.add_triangles("mesh.ply"), "triangle mesh"),
        (lambda: raycode.RaycastingScene(device="CUDA:0"), "CPU"),
        (lambda: mine.create_rays_pinhole(np.eye(4), np.eye(4), 4, 3), "intrinsic_matrix"),
        (lambda: mine.create_rays_pinhole(60, [0, 0, 0], [0, 0, -1], [0, 0, 1], 4, 3), "parallel"),
        (lambda: mine.create_rays_pinhole(180, [0, 0, 0], [0, 0, -1], [0, 1, 0], 4, 3), "fov_deg"),
        (lambda: mine.create_rays_pinhole(60, [0, 0, 0], [0, 0, -1], [0, 1, 0], -4, 3), "width_px"),
    ]
    for call, message in cases:
        # A ValueError, and a RuntimeError as Open3D raises for the same.
        with pytest.raises(ValueError, match=message):
            call()
        with pytest.raises(RuntimeError):
            call()
    # A failed add leaves the scene as it was.
    assert mine.geometry_count == 3


def test_unknown_methods_offer_what_python_traces(scenes, rays):
    mine, _ = scenes
    with pytest.raises(ValueError, match="unknown method 'nope'") as e:
        mine.cast_rays(rays, method="nope")
    listed = str(e.value).split("valid: ")[1].rstrip(")").split(", ")
    assert listed == ["auto"] + list(raycode.METHODS)
    assert "all" not in listed and "gpu-stack-aila" not in listed
    with pytest.raises(ValueError, match="GPU only") as e:
        mine.accel.trace(np.zeros((1, 8), np.float32), method="gpu-stack-aila")
    assert "--device" not in str(e.value)
    with pytest.raises(ValueError, match="unknown method 'nope'"):
        raycode.build(mine.accel.scene, methods=["nope"])


def test_sponza_cast_rays_match_open3d(record_property):
    path = shared_scene("dabrovic_sponza.obj.gz")
    scene = raycode.Scene.load(path)
    tris = scene.triangles.reshape(-1, 3)
    faces = np.arange(len(tris), dtype=np.uint32).reshape(-1, 3)
    mine, theirs = both_scenes([(tris, faces)])
    rays = raycode.primary_rays(scene, width=120, height=90)[:, [0, 1, 2, 4, 5, 6]]
    rays = np.ascontiguousarray(rays)
    got, ref = mine.cast_rays(rays), numpy_result(theirs.cast_rays(rays))
    hit, hit_ref = got["geometry_ids"] == 0, ref["geometry_ids"] == 0
    # Sponza has cracks and coplanar duplicates: hit/miss identical on all but a few rays.
    assert np.mean(hit != hit_ref) < 1e-3
    both = hit & hit_ref
    rel = np.abs(got["t_hit"][both] - ref["t_hit"][both]) / ref["t_hit"][both]
    assert np.mean(rel > 1e-4) < 1e-3
    record_property("sponza", {"rays": len(rays), "hit_differ": int((hit != hit_ref).sum()),
                               "same_prim": float(np.mean(got["primitive_ids"][both]
                                                          == ref["primitive_ids"][both]))})
