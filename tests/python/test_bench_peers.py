"""The `peers` mode of the study driver (python -m raycode.bench peers, docs/bench.md): one round
on a tiny procedural scene writes a run.json of the documented structure, every installed peer
takes part, and the tools' answers agree on the benchmark's own rays and points (a benchmark of
different answers compares nothing). warp-lang is left out here: its kernels compile for about
a minute on a machine's first run (the benchmark itself checks its answers in every run).
The agreement check is also shown to catch a wrong answer."""
import importlib.util
import json

import numpy as np
import pytest

from test_bench_driver import driver, import_driver, python_mode_env

import_driver()
from raycode.bench import _peers  # noqa: E402
from raycode.bench._peer_tools import CALLS, PEER_MODULES  # noqa: E402

PEERS = [p for p in PEER_MODULES if p != "warp"]
HIT_CALLS = ("cast_rays", "test_occlusions")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    env = python_mode_env()
    if env is None:
        pytest.skip("no raycode with both the driver and the compiled extension (make python)")
    out = tmp_path_factory.mktemp("peers") / "run.json"
    printed = driver("peers", "--scene", "proc:spheres:2000", "--width", "24", "--height", "16",
                     "--points", "200", "--rounds", "1", "--threads-list", "1,2",
                     "--tools", ",".join(PEERS), "--out", str(out), env=env, timeout=300)
    return json.loads(out.read_text()), printed


def test_run_json_has_raw_times_medians_ratios_and_overhead(run):
    run, printed = run
    assert run["mode"] == "peers" and len(run["rounds"]) == 1
    assert {"raycode", "raycode-core"} <= set(run["tools"])
    for s in run["series"]:
        assert len(s["seconds"]) == 1 and s["seconds"][0] > 0
        assert s["median_s"] == s["seconds"][0]
        assert s["call"] in CALLS and s["kind"] == f"{s['call']} {s['set']}"
        sizes = run["inputs"][s["scene"]]
        assert s["rays"] == (200 if s["set"] == "points" else sizes[f"rays_{s['set']}"])
        assert s["threads"] == 1 or run["tools"][s["tool"]]["threading"] != "single"
    ours = {(s["kind"], s["threads"]) for s in run["series"] if s["tool"] == "raycode"}
    assert {("cast_rays primary", 1), ("cast_rays diffuse", 2),
            ("test_occlusions primary", 2)} <= ours
    for r in run["ratios"]:
        assert r["lo"] <= r["ratio"] <= r["hi"] and r["pairs"] == 1
        assert np.isclose(r["ratio"], r["peer_median_s"] / r["raycode_median_s"])
    assert {(o["call"], o["set"], o["threads"]) for o in run["overhead"]} >= {
        ("cast_rays", "primary", 1), ("test_occlusions", "diffuse", 2)}
    assert "raycode × peer [95%]" in printed and "million queries/s" in printed
    # Every call of every tool ran: raycode.RaycastingScene has all seven (a call that raises in
    # the warm-up would be left out and named here).
    assert all(not failed for failed in run["failed_calls"].values()), run["failed_calls"]
    assert set(run["tools"]["raycode"]["calls"]) == set(CALLS)


def test_every_installed_peer_runs(run):
    run, _ = run
    for pid in PEERS:
        if importlib.util.find_spec(PEER_MODULES[pid]) is None:
            continue
        assert pid in run["tools"], run["left_out"]
        assert any(s["tool"] == pid for s in run["series"])
        if "open3d" in run["tools"] and pid != "open3d":
            assert any(r["tool"] == pid for r in run["ratios"])


def test_tools_agree_on_hit_or_miss_and_distances(run):
    run, _ = run
    rows = [a for a in run["agreement"] if a["tool"] != a["reference"]]
    assert rows, "no tool was compared with the reference"
    for call in HIT_CALLS:
        on_call = [a for a in rows if a["call"] == call]
        assert {a["set"] for a in on_call} == {"primary", "diffuse"}, call
        for a in on_call:
            assert a["agrees"] and a["disagree"] <= 1e-3, a
    for a in rows:
        assert a["agrees"], a
    # The rays are not all hits or all misses: the agreement says something.
    casts = [a for a in rows if a["call"] == "cast_rays" and a["set"] == "primary"]
    assert 0 < casts[0]["hits"] < 24 * 16


def test_a_wrong_answer_is_caught():
    rng = np.random.default_rng(1)
    hit = rng.uniform(size=2000) < 0.5
    t = np.where(hit, rng.uniform(1, 2, 2000), np.inf).astype(np.float32)
    points = rng.uniform(size=(2000, 3)).astype(np.float32)
    same = _peers.compare("cast_rays", (hit, t), (hit, t), points, 1.0)
    assert same["agrees"] and same["disagree"] == 0 and same["t_rel_median"] == 0
    flipped = hit.copy()
    flipped[:10] = ~flipped[:10]
    assert not _peers.compare("cast_rays", (flipped, t), (hit, t), points, 1.0)["agrees"]
    assert not _peers.compare("test_occlusions", flipped, hit, points, 1.0)["agrees"]
    d = rng.uniform(0.1, 1, 2000).astype(np.float32)
    assert _peers.compare("compute_distance", d, d, points, 1.0)["agrees"]
    assert not _peers.compare("compute_distance", d * 1.01, d, points, 1.0)["agrees"]
    signed = _peers.compare("compute_signed_distance", -d, d, points, 1.0)
    assert signed["agrees"] and signed["sign_disagree"] == 1.0  # |d| agrees, the sign is shown
