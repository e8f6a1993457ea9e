"""The study driver, python -m raycode.bench (docs/bench.md): the pairing and rotation of its
rounds, its tables on a made-up run, and real runs on a tiny procedural scene through
$RAYCODE_BIN (`make test` sets it): the run.json it writes and the tables it prints and
re-prints. The driver runs from python/ of this checkout, where the package imports without its
compiled extension; the `python` mode needs that extension and is skipped where python/raycode
has none beside it and the installed package has no driver.
"""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def import_driver():
    """raycode.bench of this checkout in this process, beside whichever raycode the other tests
    import (the installed one, with its extension, under `make test`): python/raycode joins the
    package's search path, after its own folder."""
    try:
        import raycode
    except ImportError:
        sys.path.append(str(ROOT / "python"))
        import raycode
    source = str(ROOT / "python" / "raycode")
    if source not in raycode.__path__:
        raycode.__path__.append(source)
    from raycode.bench import _record, _tables
    return _record, _tables


_record, _tables = import_driver()

BIN = os.environ.get("RAYCODE_BIN")
SOURCE_ENV = {**os.environ, "PYTHONPATH": str(ROOT / "python")}


def driver(*args, env=SOURCE_ENV, timeout=120):
    done = subprocess.run([sys.executable, "-m", "raycode.bench", *args], capture_output=True,
                          text=True, env=env, timeout=timeout)
    assert done.returncode == 0, done.stdout + done.stderr
    return done.stdout


def test_every_item_runs_once_in_every_position_over_n_rounds():
    items = ["a", "b", "c", "d"]
    orders = [_record.rotated(items, r) for r in range(len(items))]
    assert orders[0] == items
    for pos in range(len(items)):
        assert sorted(o[pos] for o in orders) == items
    assert _record.rotated(items, 5) == orders[1]


def test_series_pair_by_round_and_refuse_a_gap():
    key = {"binary": "new", "scene": "s", "builder": "sah", "isa": "auto", "kind": "primary",
           "threads": 1}
    s = _record.Series()
    for r in range(3):
        s.add(r, {**key, "method": "a"}, 1.0 + r, rays=10)
        s.add(r, {**key, "method": "b"}, 2.0 + r, rays=10)
    s.check_complete(3)
    assert [x["seconds"] for x in s.as_list()] == [[1.0, 2.0, 3.0], [2.0, 3.0, 4.0]]
    with pytest.raises(RuntimeError, match="sample 4 after 3"):
        s.add(4, {**key, "method": "a"}, 1.0)
    with pytest.raises(RuntimeError, match="first appeared in round 1"):
        s.add(1, {**key, "method": "c"}, 1.0)
    with pytest.raises(RuntimeError, match="lack samples"):
        s.add(3, {**key, "method": "a"}, 1.0)
        s.check_complete(4)


def made_up_run(rounds=6):
    """stack-dist against a method twice as fast and one as fast, with drift shared by round."""
    drift = np.array([1.0, 1.2, 0.9, 1.0, 1.3, 1.0][:rounds])  # median 1
    key = {"binary": "new", "scene": "/x/sponza.obj.gz", "isa": "auto", "kind": "primary",
           "threads": 1}
    series = []
    for builder, scale in (("sah", 1.0), ("sbvh", 0.8)):
        for method, speed in (("stack-dist", 1.0), ("fast", 2.0), ("same", 1.0)):
            series.append({**key, "builder": builder, "method": method, "rays": 1000,
                           "seconds": list(scale * drift / speed * 1e-3),
                           "counters": {"box_tests": 10.0, "box_tests_per_oracle": 1.5}})
    return {"schema": 1, "mode": "cli", "name": "t", "date": "d", "settings": {},
            "machine": {"cpu": "c", "cores": 2, "load_average": [1, 1, 1]},
            "raycode": {"commit": "abc"}, "rounds": [{}] * rounds, "series": series}


def test_tables_give_ratio_interval_and_verdict():
    text = _tables.tables(made_up_run())
    assert "### sponza, sah, primary, 1 thread (1000 rays, 6 rounds)" in text
    assert "| fast | 2.000 | 2.000 [2.000, 2.000] wins | 10.0 | 1.500 |" in text
    assert "| same | 1.000 | 1.000 [1.000, 1.000] within noise |" in text
    assert "### builder sbvh × builder sah" in text
    assert "| sponza | primary | 1 | fast | 2.000 | 2.500 | 1.250 [1.250, 1.250] wins |" in text
    with_base = _tables.tables(made_up_run(), baseline="fast")
    assert "| stack-dist | 1.000 | 0.500 [0.500, 0.500] loses |" in with_base
    few = _tables.tables(made_up_run(rounds=3))
    assert "2.000 [2.000, 2.000] within noise" in few  # fewer rounds than a verdict needs


@pytest.mark.skipif(not BIN, reason="RAYCODE_BIN (the raycode CLI) is not set")
def test_cli_mode_writes_every_sample_and_prints_the_tables(tmp_path):
    out = tmp_path / "run.json"
    printed = driver("cli", "--raycode", BIN, "--against", BIN, "--scene", "proc:soup:2000",
                     "--builders", "sah,sbvh", "--methods", "stack-dist,raycode-geo",
                     "--kinds", "primary", "--width", "32", "--height", "32", "--rounds", "2",
                     "--out", str(out))
    run = json.loads(out.read_text())
    assert run["schema"] == _record.SCHEMA and run["mode"] == "cli"
    assert run["machine"]["cores"] == os.cpu_count() and run["machine"]["cpu"]
    assert "commit" in run["raycode"] and set(run["raycode"]["binaries"]) == {"new", "old"}
    # 2 binaries x 2 builders, rotated: the second round starts with the first's second call.
    orders = [r["order"] for r in run["rounds"]]
    assert len(orders) == 2 and len(orders[0]) == 4 and orders[1] == orders[0][1:] + orders[0][:1]
    assert run["rounds"][1]["methods"] == "raycode-geo,stack-dist"
    methods = {"stack-dist", "raycode-geo"} | (set(_tables.EMBREE_ROWS) if run["embree"]["new"] else set())
    assert len(run["series"]) == 4 * len(methods)
    for s in run["series"]:
        assert s["method"] in methods and s["rays"] == 1024 and s["kind"] == "primary"
        assert len(s["seconds"]) == 2 and all(t > 0 for t in s["seconds"])
    assert "| raycode-geo |" in printed and "× stack-dist [95%]" in printed
    assert "### binary new × binary old (2 rounds)" in printed
    assert "### builder sbvh × builder sah (2 rounds)" in printed
    assert driver("show", str(out)) == printed


def python_mode_env():
    """An environment whose raycode has both the driver and the compiled extension, or None."""
    probe = "import importlib.util as u, raycode.bench; assert u.find_spec('raycode._raycode')"
    for env in (SOURCE_ENV, {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}):
        done = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True)
        if done.returncode == 0:
            return env
    return None


def test_python_mode_times_the_module_in_rounds(tmp_path):
    env = python_mode_env()
    if env is None:
        pytest.skip("no raycode with both the driver and the compiled extension (make python)")
    out = tmp_path / "run.json"
    printed = driver("python", "--scene", "proc:soup:2000", "--width", "32", "--height", "32",
                     "--threads-list", "1", "--repeat", "1", "--rounds", "2", "--no-peers",
                     "--out", str(out), env=env)
    run = json.loads(out.read_text())
    assert run["mode"] == "python" and len(run["rounds"]) == 2
    labels = {s["method"] for s in run["series"]}
    assert "raycode auto (trace)" in labels and "raycode stack-dist (trace)" in labels
    assert all(len(s["seconds"]) == 2 and s["rays"] == 1024 for s in run["series"])
    assert "× raycode auto (trace) [95%]" in printed


def test_embree_baseline_is_the_faster_of_default_and_high():
    """Ratios against Embree divide by the faster of its default and HIGH builds (issue 19); the
    robust build, slower by design, is never the baseline even when it is the only fast one."""
    def series(method, secs):
        return {"binary": "new", "scene": "s", "builder": "sah", "isa": "auto", "kind": "primary",
                "threads": 1, "method": method, "seconds": secs, "rays": 100}
    by = {"embree-default": series("embree-default", [2.0] * 5),
          "embree-high": series("embree-high", [1.5] * 5),
          "embree-robust": series("embree-robust", [1.0] * 5)}
    assert _tables.embree_baseline(by)["method"] == "embree-high"
    by["embree-default"]["seconds"] = [1.2] * 5
    assert _tables.embree_baseline(by)["method"] == "embree-default"
    assert _tables.embree_baseline({"embree-robust": by["embree-robust"]}) is None
    run = {"series": [*by.values(), series("wide8-stack", [0.6] * 5)], "rounds": [{}] * 5}
    table = _tables.embree_table(run)
    assert "| wide8-stack |" in table and "embree-default" in table
    assert "2.000 [" in table  # 1.2 s / 0.6 s


def test_cost_model_recovers_exact_constants():
    """On series that follow the model exactly, the fit gives its constants back and every
    method sits at 1.00 of it."""
    from raycode.bench import _cost
    series = []
    for i, (method, nodes, boxes, tris) in enumerate([("wide8-stack", 10, 80, 20),
                                                      ("wide8-stack", 14, 112, 12),
                                                      ("stack-dist", 0, 90, 8),
                                                      ("stack-dist", 0, 60, 30)]):
        ns = 20.0 * nodes + 3.0 * (boxes if not method.startswith("wide") else 0) + 10.0 * tris
        series.append({"method": method, "threads": 1, "rays": 1000, "seconds": [ns * 1e-6] * 3,
                       "counters": {"node_visits": nodes, "box_tests": boxes, "tri_tests": tris}})
    coef, methods = _cost.fit({"series": series})
    assert np.allclose(coef, [20.0, 3.0, 10.0])
    assert all(abs(med - 1) < 1e-9 for _, med, _, _ in methods)
    assert "| wide8-stack | 1.00 |" in _cost.table({"series": series})
