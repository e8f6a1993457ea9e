"""The Python module against the CLI (RAYCODE_BIN): the same ray sets bit for bit, the same hits
bit for bit for every method, mode and builder, the same counter means."""
import json
import os
import subprocess

import numpy as np
import pytest

from module_support import import_raycode, shared_scene

raycode = import_raycode()

BIN = os.environ.get("RAYCODE_BIN")
pytestmark = pytest.mark.skipif(not BIN, reason="RAYCODE_BIN (the raycode CLI) is not set")
SCENE = "proc:atrium:20000"
SIZE = ["--width", "80", "--height", "60"]


def cli(*args):
    r = subprocess.run([BIN, *map(str, args)], capture_output=True, text=True,
                       env={**os.environ, "RAYCODE_CACHE": "off"})
    assert r.returncode == 0, r.stderr
    return r


def bits(a):
    return np.ascontiguousarray(a).view(np.uint8)


@pytest.fixture(scope="module")
def scene():
    return raycode.Scene.load(SCENE)


@pytest.fixture(scope="module")
def cli_rays(scene, tmp_path_factory):
    """Every kind of ray set, from the CLI: {kind: path}."""
    d = tmp_path_factory.mktemp("cli_rays")
    out = {}
    for kind in raycode.RAY_KINDS:
        out[kind] = d / f"{kind}.npy"
        cli("rays", SCENE, "--kind", kind, *SIZE, "--seed", 5, "--out", out[kind])
    return out


@pytest.mark.parametrize("kind", ["primary", "ao", "diffuse", "shadow", "dir", "inside"])
def test_ray_generators_equal_the_cli(scene, cli_rays, kind):
    mine = raycode.generate_rays(scene, kind, width=80, height=60, seed=5)
    theirs = np.load(cli_rays[kind])
    assert mine.dtype == np.float32 and mine.flags.c_contiguous and len(mine) > 1000
    assert mine.shape == theirs.shape and np.array_equal(bits(mine), bits(theirs))


def test_camera_options_equal_the_cli(scene, tmp_path):
    out = tmp_path / "r.npy"
    cli("rays", SCENE, "--kind", "primary", "--width", 40, "--height", 30, "--spp", 2, "--eye", "1,2,3",
        "--at", "0,5,0", "--up", "0,0,1", "--fov", 40, "--out", out)
    mine = raycode.primary_rays(scene, width=40, height=30, spp=2, eye=(1, 2, 3), at=[0, 5, 0],
                                up=np.array([0, 0, 1]), fov=40)
    assert np.array_equal(bits(mine), bits(np.load(out)))


@pytest.mark.parametrize("builder", raycode.BUILDERS)
@pytest.mark.parametrize("mode", raycode.MODES)
def test_hits_equal_the_cli(scene, cli_rays, tmp_path, builder, mode):
    rays_file = cli_rays["diffuse"]
    rays = np.load(rays_file)
    out = tmp_path / "h.npy"
    cli("trace", "--scene", SCENE, "--rays", rays_file, "--builder", builder, "--mode", mode,
        "--method", ",".join(raycode.METHODS), "--repeat", 1, "--seed", 9, "--out", out)
    accel = raycode.build(scene, builder)
    for m in raycode.METHODS:
        theirs = np.load(tmp_path / f"h.{m}.npy")
        mine = accel.trace(rays, method=m, mode=mode, seed=9)["hits"]
        assert mine.dtype == theirs.dtype and np.array_equal(bits(mine), bits(theirs)), m


@pytest.mark.parametrize("method", ["stack-dist", "raycode-geo", "stack-random", "hapala"])
def test_counter_means_equal_the_cli(scene, cli_rays, tmp_path, method):
    rays_file = cli_rays["primary"]
    stats = tmp_path / "s.json"
    cli("trace", "--scene", SCENE, "--rays", rays_file, "--method", method, "--count", "--repeat", 1,
        "--stats", stats)
    theirs = json.loads(stats.read_text())["counters"]
    h = raycode.build(scene).trace(np.load(rays_file), method=method, count=True)
    for k in ["node_visits", "box_tests", "tri_tests", "parent_steps", "box_entered", "box_beside",
              "box_behind", "box_beyond"]:
        assert h[k].mean() == pytest.approx(theirs[k], rel=1e-9, abs=1e-9), k
    assert int(np.percentile(h["box_tests"], 50, method="inverted_cdf")) == theirs["box_tests_p50"]


def test_a_file_scene_equals_the_cli(tmp_path):
    bunny = shared_scene("stanford_bunny_bun_zipper.ply.gz")
    scene = raycode.Scene.load(bunny)
    rays_file, out = tmp_path / "r.npy", tmp_path / "h.npy"
    cli("rays", bunny, "--kind", "inside", *SIZE, "--out", rays_file)
    cli("trace", "--scene", bunny, "--rays", rays_file, "--method", "raycode-geo", "--repeat", 1,
        "--out", out)
    rays = np.load(rays_file)
    assert np.array_equal(bits(raycode.inside_rays(scene, width=80, height=60)), bits(rays))
    mine = raycode.build(scene).trace(rays)["hits"]
    assert np.array_equal(bits(mine), bits(np.load(out)))
    assert (mine["prim"] != raycode.MISS).mean() > 0.9  # from the centre of a closed mesh
