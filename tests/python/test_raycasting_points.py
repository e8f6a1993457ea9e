"""raycode.RaycastingScene against Open3D 0.20's RaycastingScene, point calls: closest points
within float rounding (the same triangle except at ties), distances, signed distance and
occupancy of the same sign away from the surface for closed meshes and, by Open3D's parity
rule, for an open one; nsamples; the empty scene; bad points; pickling."""
import pickle

import numpy as np
import pytest

from module_support import shared_scene
from raycasting_support import (O3DScene, both_scenes, meshes, numpy_result, o3d,  # noqa: F401
                                open_mesh, random_points, raycode, scenes)

AWAY = 1e-3  # a point this far from the surface has a well-defined side


@pytest.fixture(scope="module")
def points(meshes):
    return random_points(meshes, 4000)


def test_closest_points_match_open3d(meshes, scenes, points, record_property):
    mine, theirs = scenes
    got = mine.compute_closest_points(points)
    ref = numpy_result(theirs.compute_closest_points(points))
    assert set(got) == set(ref) == {"points", "geometry_ids", "primitive_ids", "primitive_uvs",
                                    "primitive_normals"}
    for k in ref:
        assert got[k].dtype == ref[k].dtype and got[k].shape == ref[k].shape, k
    scale = float(np.abs(points).max())
    same = ((got["geometry_ids"] == ref["geometry_ids"])
            & (got["primitive_ids"] == ref["primitive_ids"]))
    assert np.allclose(got["points"][same], ref["points"][same], rtol=0, atol=1e-6 * scale)
    # Elsewhere a tie within float rounding: the distance moves only to second order along the
    # surface near its minimum, so two triangles (or points 1e-4 apart on a shared edge) can be
    # as close to the float; the distances agree.
    d = np.linalg.norm(got["points"] - points, axis=1)
    d_ref = np.linalg.norm(ref["points"] - points, axis=1)
    assert np.allclose(d, d_ref, rtol=1e-6, atol=1e-7 * scale)
    # Points outside a convex mesh are often closest to an edge or a vertex, which two or more
    # triangles share: the same point, another triangle.
    tie = ~same
    assert np.allclose(got["points"][tie], ref["points"][tie], rtol=0, atol=3e-4 * scale)
    assert same.mean() > 0.6
    assert np.allclose(got["primitive_uvs"][same], ref["primitive_uvs"][same], atol=1e-4)
    assert np.allclose(got["primitive_normals"][same], ref["primitive_normals"][same], atol=1e-5)
    for g, (v, f) in enumerate(meshes):
        assert got["primitive_ids"][got["geometry_ids"] == g].max() < len(f)
    record_property("closest", {"points": len(points), "ties": int((~same).sum())})


def test_distances_match_open3d(scenes, points):
    mine, theirs = scenes
    grid = points.reshape(40, 100, 3)
    got, ref = mine.compute_distance(grid), numpy_result(theirs.compute_distance(grid))
    assert got.dtype == ref.dtype == np.float32 and got.shape == ref.shape == (40, 100)
    assert np.allclose(got, ref, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("nsamples", [1, 3, 5])
def test_signed_distance_and_occupancy_match_open3d(scenes, points, nsamples, record_property):
    mine, theirs = scenes
    sd = mine.compute_signed_distance(points, nsamples=nsamples)
    sd_ref = numpy_result(theirs.compute_signed_distance(points, nsamples=nsamples))
    occ = mine.compute_occupancy(points, nsamples=nsamples)
    occ_ref = numpy_result(theirs.compute_occupancy(points, nsamples=nsamples))
    assert sd.dtype == sd_ref.dtype == occ.dtype == occ_ref.dtype == np.float32
    away = np.abs(sd_ref) > AWAY
    assert np.array_equal(np.sign(sd[away]), np.sign(sd_ref[away]))
    assert np.array_equal(occ[away], occ_ref[away])
    assert np.allclose(np.abs(sd), np.abs(sd_ref), rtol=1e-5, atol=1e-6)
    # Closed meshes: inside is inside (the sphere's centre region, the box's middle).
    assert 0.05 < occ.mean() < 0.5
    assert np.array_equal(occ == 1, sd < 0)
    record_property("occupancy", {"nsamples": nsamples, "inside": int(occ.sum()),
                                  "differ": int((occ != occ_ref).sum())})


def test_open_mesh_sign_is_open3d_s_parity_rule():
    # An open cap: inside is the parity of the triangles crossed along Open3D's fixed
    # directions near (1, 1, 1); raycode follows the same rule, so the same sign.
    cap = [open_mesh()]
    mine, theirs = both_scenes(cap)
    pts = random_points(cap, 3000, seed=4)
    for n in (1, 3):
        sd = mine.compute_signed_distance(pts, nsamples=n)
        sd_ref = numpy_result(theirs.compute_signed_distance(pts, nsamples=n))
        away = np.abs(sd_ref) > AWAY
        assert np.array_equal(np.sign(sd[away]), np.sign(sd_ref[away]))
        assert (sd < 0).any() and (sd > 0).any()


def test_vote_directions_are_open3d_s():
    # The first samples of std::mt19937(42) through uniform_real_distribution<float>(-0.001,
    # 0.001), plus 1 (printed by a C++ program with libstdc++).
    from raycode._raycasting import vote_directions
    first = np.array([float.fromhex(x) for x in (
        "0x1.ffdf1cp-1", "0x1.0026dep+0", "0x1.003b14p+0", "0x1.ffad04p-1", "0x1.001e68p+0",
        "0x1.0024a8p+0", "0x1.000ceep+0", "0x1.000cb2p+0", "0x1.ffa5d4p-1")],
        np.float32).reshape(3, 3)
    assert np.array_equal(vote_directions(3), first)
    assert np.array_equal(vote_directions(5)[:3], first)


def test_empty_scene_and_bad_points(scenes):
    rs = raycode.RaycastingScene()
    pts = np.zeros((2, 3), np.float32)
    got = rs.compute_closest_points(pts)
    assert (got["geometry_ids"] == raycode.INVALID_ID).all()
    assert (got["primitive_ids"] == raycode.INVALID_ID).all()
    assert np.isinf(got["points"]).all()
    assert np.isinf(rs.compute_distance(pts)).all()
    assert np.isinf(rs.compute_signed_distance(pts)).all()
    assert (rs.compute_occupancy(pts) == 0).all()
    ref = numpy_result(O3DScene().compute_occupancy(pts))
    assert np.array_equal(rs.compute_occupancy(pts), ref)
    mine, _ = scenes
    for call in (mine.compute_closest_points, mine.compute_distance, mine.compute_signed_distance):
        with pytest.raises(ValueError, match="query_points: expected shape \\(\\.\\.\\., 3\\)"):
            call(np.zeros((3, 4), np.float32))
        with pytest.raises(ValueError):
            call(np.array([[0, np.nan, 0]], np.float32))
    for call in (mine.compute_signed_distance, mine.compute_occupancy):
        for n in (0, 2, -1, 1.0):
            with pytest.raises(RuntimeError, match="nsamples must be odd and >= 1"):
                call(pts, nsamples=n)
    # Open3D's tensors in, numpy out.
    out = mine.compute_distance(o3d.core.Tensor(pts))
    assert isinstance(out, np.ndarray) and out.shape == (2,)


def test_pickle_keeps_meshes_ids_and_answers(meshes, points):
    rs = raycode.RaycastingScene()
    for v, f in meshes:
        rs.add_triangles(v, f)
    rays = np.array([[0, 0, -5, 0, 0, 1], [3.2, 1.0, -5, 0, 0, 1]], np.float32)
    before = rs.cast_rays(rays)
    # Before a query (no BVH yet) the meshes travel alone.
    fresh = raycode.RaycastingScene()
    fresh.add_triangles(*meshes[1])
    assert pickle.loads(pickle.dumps(fresh)).cast_rays(rays)["geometry_ids"][1] == 0
    copy = pickle.loads(pickle.dumps(rs))
    assert copy.geometry_count == 3
    for k, v in copy.cast_rays(rays).items():
        assert np.array_equal(v, before[k]), k
    assert np.array_equal(copy.compute_signed_distance(points), rs.compute_signed_distance(points))
    with pytest.raises(ValueError, match="version"):
        copy.__setstate__({"version": 0})


def test_pickle_carries_the_built_bvh(meshes):
    rs = raycode.RaycastingScene()
    rs.add_triangles(*meshes[0])
    rs.add_triangles(np.zeros((2, 3), np.float32), np.zeros((0, 3), np.uint32))  # no triangles
    rs.add_triangles(*meshes[1])
    accel = rs.accel
    state = rs.__getstate__()
    assert state["accel"] is accel and "vertices" not in state  # the scene travels once
    copy = pickle.loads(pickle.dumps(rs))
    assert copy._accel is not None  # loaded, not rebuilt at the first query
    assert copy.accel.nodes == accel.nodes
    for mine, theirs in zip(copy._vertices + copy._triangles, rs._vertices + rs._triangles):
        assert mine.dtype == theirs.dtype and np.array_equal(mine, theirs)
    # A mesh added after loading joins the others as it would have before.
    copy.add_triangles(*meshes[2])
    rs.add_triangles(*meshes[2])
    rays = np.array([[-2.5, 0, -5, 0, 0, 1], [3.2, 1.0, -5, 0, 0, 1]], np.float32)
    assert list(copy.cast_rays(rays)["geometry_ids"]) == list(rs.cast_rays(rays)["geometry_ids"])
    assert list(copy.cast_rays(rays)["geometry_ids"]) == [3, 2]


def test_bunny_signs_match_open3d(record_property):
    # The scanned Bunny has holes (its base): an open mesh where the sign is Open3D's parity.
    scene = raycode.Scene.load(shared_scene("stanford_bunny_bun_zipper.ply.gz"))
    tris = scene.triangles.reshape(-1, 3)
    mesh = [(tris, np.arange(len(tris), dtype=np.uint32).reshape(-1, 3))]
    mine, theirs = both_scenes(mesh)
    pts = random_points(mesh, 1500, seed=6)
    sd = mine.compute_signed_distance(pts)
    sd_ref = numpy_result(theirs.compute_signed_distance(pts))
    extent = float(np.ptp(tris, axis=0).max())
    away = np.abs(sd_ref) > AWAY * extent
    assert np.array_equal(np.sign(sd[away]), np.sign(sd_ref[away]))
    assert np.allclose(np.abs(sd), np.abs(sd_ref), rtol=1e-5, atol=1e-7 * extent)
    record_property("bunny", {"points": len(pts), "inside": int((sd < 0).sum())})


def test_adversarial_meshes_match_open3d():
    # One triangle, the same triangle twice (every hit and closest point a tie), a degenerate
    # one (its normal is NaN in both), huge and tiny scales.
    tri = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    line = np.array([[0, 0, 2], [1, 0, 2], [2, 0, 2]], np.float32)
    one = np.array([[0, 1, 2]], np.uint32)
    for scale in (1.0, 1e-4, 1e4):
        mine, theirs = both_scenes([(tri * scale, one), (tri * scale, one), (line * scale, one)])
        pts = random_points([(tri * scale, one)], 200, seed=7)
        got = mine.compute_closest_points(pts)
        ref = numpy_result(theirs.compute_closest_points(pts))
        assert np.allclose(got["points"], ref["points"], rtol=1e-5, atol=1e-7 * scale)
        assert (got["geometry_ids"] <= 2).all()
        assert np.allclose(mine.compute_distance(pts), numpy_result(theirs.compute_distance(pts)),
                           rtol=1e-5, atol=1e-7 * scale)
        on_line = mine.compute_closest_points(np.array([[0.5, 1, 2]], np.float32) * scale)
        ref_line = numpy_result(theirs.compute_closest_points(np.array([[0.5, 1, 2]],
                                                                       np.float32) * scale))
        assert on_line["geometry_ids"][0] == ref_line["geometry_ids"][0] == 2
        assert np.isnan(on_line["primitive_normals"]).all()
        assert np.isnan(ref_line["primitive_normals"]).all()
        rays = np.array([[0.2 * scale, 0.2 * scale, -scale, 0, 0, 1],
                         [0.2 * scale, 0.2 * scale, scale, 0, 0, -1]], np.float32)
        c, c_ref = mine.cast_rays(rays), numpy_result(theirs.cast_rays(rays))
        assert np.allclose(c["t_hit"], c_ref["t_hit"], rtol=1e-4)
        assert set(c["geometry_ids"]) <= {0, 1}
        assert np.array_equal(mine.count_intersections(rays),
                              numpy_result(theirs.count_intersections(rays)))
