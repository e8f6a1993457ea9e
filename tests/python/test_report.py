"""The report page (python/report/raycode_report.py, docs/report.md).

`raycode report --quick` on a small scene, its page opened from disk in headless Chromium
(Playwright driving Debian's /usr/bin/chromium): every image loads, nothing is fetched from the
network, every number on the page is the formatting of the value its data-json path names in
results.json, every section is there and the findings on the page are those of results.json.
Then the script alone: bad input ends with a clear error and exit 1, and its readings follow the
numbers (a synthetic results dict of report_fake.py, changed so that another method wins).

RAYCODE_BIN names the raycode binary. The page test is skipped when Playwright or Chromium is
missing (`make test` installs both).
"""

import copy
import io
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "python" / "report" / "raycode_report.py"
BIN = os.environ.get("RAYCODE_BIN", "build/release/bin/raycode")
CHROMIUM = "/usr/bin/chromium"
METHODS = ["stack-dist", "skip-fixed", "raycode-geo", "stack-naive"]
REPORT_ARGS = ["--scene", "proc:atrium:5000", "--quick", "--warp-model", "--methods", ",".join(METHODS)]
HEADINGS = [
    "Findings",
    "1. Direction dependence",
    "2. BVH vs SBVH",
    "3. Outside vs inside",
    "4. Naive traversal",
    "5. Speed and cost",
    "6. Pictures",
]
FINDING_IDS = ["direction", "bvh_vs_sbvh", "outside_inside", "naive"]

sys.path.insert(0, str(SCRIPT.parent))
import raycode_report as rr  # noqa: E402

from report_fake import fake_results  # noqa: E402


def run_script(out_dir):
    return subprocess.run([sys.executable, str(SCRIPT), str(out_dir)], capture_output=True, text=True, timeout=300)


# --- `raycode report` and its page in Chromium ----------------------------------------------


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    helped = subprocess.run([BIN, "report", "--help"], capture_output=True, text=True)
    assert helped.returncode == 0, f"{BIN} has no `report` command: {helped.stderr.strip()}"
    out = tmp_path_factory.mktemp("report") / "out"
    r = subprocess.run([BIN, "report", *REPORT_ARGS, "--out", out], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert (out / "results.json").is_file() and (out / "index.html").is_file()
    return out


@pytest.fixture(scope="module")
def results(report_dir):
    return json.loads((report_dir / "results.json").read_text())


@pytest.fixture(scope="module")
def browser():
    sync = pytest.importorskip("playwright.sync_api", reason="playwright is not installed (make venv installs it)")
    if not os.access(CHROMIUM, os.X_OK):
        pytest.skip(f"{CHROMIUM} is missing (apt-get install chromium; make deps installs it)")
    with sync.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        yield b
        b.close()


@pytest.fixture(scope="module")
def loaded(report_dir, browser):
    """The page once loaded, with the URLs it requested and its script errors."""
    pg = browser.new_page(viewport={"width": 1280, "height": 900})
    view = SimpleNamespace(page=pg, requests=[], errors=[])
    pg.on("request", lambda r: view.requests.append(r.url))
    pg.on("pageerror", lambda e: view.errors.append(str(e)))
    pg.goto((report_dir / "index.html").as_uri(), wait_until="load")
    yield view
    pg.close()


@pytest.fixture
def page(loaded):
    return loaded.page


def test_report_measures_what_it_was_asked(results):
    assert results["format"] == "raycode-report-1" and results["quick"] is True
    assert results["methods"] == METHODS
    scene = results["scenes"][0]
    assert [s["name"] for s in results["scenes"]] == [scene["name"]] and "atrium" in scene["name"]
    assert [b["builder"] for b in scene["builders"]] == ["sah", "sbvh"]
    for b in scene["builders"]:
        assert sorted(b["methods"]) == sorted(METHODS)


def test_report_has_the_warp_model_of_every_method(results):
    # raycode report --warp-model (docs/warp-model.md): per method and kind, SIMD efficiency in
    # (0, 1], lane steps = efficiency x 32 x warp steps, and stack figures for the stack methods.
    for b in results["scenes"][0]["builders"]:
        for m in METHODS:
            wm = b["methods"][m]["warp_model"]
            assert set(wm) >= {"primary", "diffuse"}, m
            for kind, w in wm.items():
                assert 0 < w["simd_efficiency"] <= 1, (m, kind)
                assert w["lane_steps"] == pytest.approx(w["simd_efficiency"] * w["lanes"] * w["warp_steps"]), (m, kind)
                assert (w["stack"] is not None) == m.startswith("stack-"), (m, kind)


def test_page_opens_from_disk_with_every_image(loaded, page, report_dir, results):
    assert not loaded.errors
    assert loaded.requests and all(u.startswith("file://") for u in loaded.requests), loaded.requests
    images = page.evaluate("[...document.images].map(i => [i.getAttribute('src'), i.complete && i.naturalWidth > 0])")
    srcs = {src for src, _ in images}
    assert images and all(ok for _, ok in images), [src for src, ok in images if not ok]
    assert all(not Path(s).is_absolute() and ":" not in s and (report_dir / s).is_file() for s in srcs)
    for b in results["scenes"][0]["builders"]:
        assert b["shaded_image"] in srcs
        assert set(b["heat"]["images"].values()) <= srcs
        assert set(b["heat"]["images"]) == set(METHODS)
    assert any(s.startswith("plots/direction-") for s in srcs)


def test_page_screenshot(page, tmp_path):
    from PIL import Image

    png = page.screenshot(full_page=True)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    (tmp_path / "page.png").write_bytes(png)
    im = Image.open(io.BytesIO(png)).convert("L")
    assert im.width >= 1280 and im.height >= 4000, im.size
    # Plots and pictures: many grey levels, not a blank page.
    assert len([n for n in im.histogram() if n]) > 64


def test_every_number_on_the_page_is_in_results_json(page, results):
    spans = page.evaluate(
        "[...document.querySelectorAll('span.num')].map("
        "s => [s.dataset.json, s.dataset.jsonOver || null, s.dataset.scale || null, s.textContent])"
    )
    assert len(spans) > 200
    for path, over, scale, text in spans:
        value = rr.num_value(results, path, over)
        assert value is not None, path
        assert text == rr.fmt_num(value, float(scale) if scale else 1.0), (path, over, scale, text)
    paths = {p for p, *_ in spans}
    # Rates are shown in M rays/s, ratios of rates as they are.
    rates = [(p, o, s) for p, o, s, _ in spans if ".rays_per_s." in p]
    assert rates and all(s == ("1e-6" if o is None else None) for _, o, s in rates)
    for m in METHODS:
        assert f"scenes.0.builders.1.methods.{m}.direction.spread" in paths
        assert f"scenes.0.builders.0.methods.{m}.inside.shares.behind" in paths


def test_page_has_every_section_with_a_reading(page):
    assert page.evaluate("[...document.querySelectorAll('h2')].map(h => h.textContent)") == HEADINGS
    counts = page.evaluate(
        "[...document.querySelectorAll('section')].map(s => "
        "[s.id, s.querySelectorAll('p.reading').length, s.querySelectorAll('p.reading span.num').length])"
    )
    assert [c[0] for c in counts] == [
        "findings",
        "direction",
        "builders",
        "outside-inside",
        "naive",
        "speed",
        "pictures",
    ]
    for sid, readings, numbers in counts[1:]:
        assert readings >= 1 and numbers >= 2, sid


def test_page_findings_are_those_of_results_json(page, results):
    shown = page.evaluate(
        "[...document.querySelectorAll('li.finding')].map(li => [li.dataset.id, "
        "li.querySelector('.question').textContent, li.querySelector('.answer').textContent])"
    )
    assert [f["id"] for f in results["findings"]] == FINDING_IDS
    assert shown == [[f["id"], f["question"], f["answer"]] for f in results["findings"]]
    for f in results["findings"]:
        assert f["numbers"] and all(rr.is_num(v) for v in f["numbers"].values()), f
    # They are what the script derives from the measurements now.
    assert results["findings"] == rr.findings(results)


def test_rerun_keeps_the_measurements(report_dir, results, tmp_path):
    again = tmp_path / "again"
    shutil.copytree(report_dir, again)
    before = {k: v for k, v in results.items() if k != "findings"}
    (again / "results.json").write_text(json.dumps(before))
    r = run_script(again)
    assert r.returncode == 0, r.stderr
    after = json.loads((again / "results.json").read_text())
    assert {k: v for k, v in after.items() if k != "findings"} == before
    assert after["findings"] == results["findings"]
    assert not [p.name for p in again.iterdir() if p.name.endswith(".tmp")]


# --- the script on its own: bad input -------------------------------------------------------


def assert_fails(out_dir, message):
    before = (out_dir / "results.json").read_bytes() if (out_dir / "results.json").is_file() else None
    r = run_script(out_dir)
    assert r.returncode == 1, r.stdout + r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("raycode_report: error: ") and message in lines[0], r.stderr
    assert not (out_dir / "index.html").exists()
    if before is not None:
        assert (out_dir / "results.json").read_bytes() == before


def test_missing_folder_or_file(tmp_path):
    assert_fails(tmp_path / "nowhere", "not a directory")
    assert_fails(tmp_path, "results.json: no such file")


@pytest.mark.parametrize(
    "text, message",
    [
        ("", "not valid JSON: line 1 column 1"),
        ('{"format": "raycode-report-1", "scenes": [', "not valid JSON: line 1"),
        ("[1, 2]", "expected an object at the top, got a list"),
        ('{"format": "raycode-stats-1"}', "format is 'raycode-stats-1', expected 'raycode-report-1'"),
        ('{"format": "raycode-report-1", "methods": [], "method_info": {}}', "scenes: missing"),
        ('{"format": "raycode-report-1", "x": NaN}', "NaN is not JSON"),
    ],
)
def test_garbled_results_json(tmp_path, text, message):
    (tmp_path / "results.json").write_text(text)
    assert_fails(tmp_path, message)


def test_results_json_breaking_the_schema(tmp_path):
    data = fake_results(tmp_path)
    cases = [
        (
            lambda d: d["scenes"][0]["builders"][0]["methods"]["skip-fixed"]["direction"].update(spread="wide"),
            "scenes.0.builders.0.methods.skip-fixed.direction.spread: expected a number, got a string",
        ),
        (
            lambda d: d["scenes"][0]["builders"][1]["methods"]["stack-dist"]["outside"].update(shares=[1]),
            "scenes.0.builders.1.methods.stack-dist.outside.shares: expected an object, got a list",
        ),
        (
            lambda d: d["scenes"][0]["builders"][0]["methods"].update({"warp-drive": {}}),
            "scenes.0.builders.0.methods.warp-drive: 'warp-drive' is not in methods",
        ),
        (
            lambda d: d["scenes"][0]["builders"][0].update(shaded_image="/etc/passwd"),
            "scenes.0.builders.0.shaded_image: '/etc/passwd' is not a relative path inside the report folder",
        ),
        (
            lambda d: d["scenes"][0]["builders"][0]["heat"]["images"].update({"stack-dist": "img/gone.png"}),
            "scenes.0.builders.0.heat.images.stack-dist: img/gone.png does not exist",
        ),
        (
            lambda d: d["scenes"][0]["builders"][0]["methods"]["raycode-geo"]["direction"][
                "box_tests_per_oracle"
            ].pop(),
            "scenes.0.builders.0.methods.raycode-geo.direction.box_tests_per_oracle: 71 values for 72 dirs",
        ),
    ]
    for change, message in cases:
        d = copy.deepcopy(data)
        change(d)
        (tmp_path / "results.json").write_text(json.dumps(d))
        assert_fails(tmp_path, message)


# --- the readings follow the numbers --------------------------------------------------------


def finding(data, fid):
    return next(f for f in rr.findings(data) if f["id"] == fid)


def set_all(data, method, keys, value):
    for b in data["scenes"][0]["builders"]:
        node = b["methods"][method]
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value


def test_direction_reading_names_the_method_with_the_lower_spread():
    base = fake_results()
    a, b = copy.deepcopy(base), copy.deepcopy(base)
    for d, geo, skip in ((a, 1.1, 2.0), (b, 2.0, 1.1)):
        set_all(d, "raycode-geo", ("direction", "spread"), geo)
        set_all(d, "skip-fixed", ("direction", "spread"), skip)
        set_all(d, "stack-dist", ("direction", "spread"), 1.5)
        set_all(d, "stack-naive", ("direction", "spread"), 1.8)
    fa, fb = finding(a, "direction"), finding(b, "direction")
    assert fa["answer"].startswith("Yes: ") and "the lowest spread is raycode-geo's in 2 of 2 cases" in fa["answer"]
    assert fb["answer"].startswith("No: ") and "the lowest spread is skip-fixed's in 2 of 2 cases" in fb["answer"]
    assert fa["numbers"]["median_spread_best_ray_code"] == 1.1 and fa["numbers"]["median_spread_best_skip"] == 2.0
    assert fb["numbers"]["median_spread_best_ray_code"] == 2.0 and fb["numbers"]["cases_ray_codes_lower"] == 0
    ra = rr.plain(sum(rr.reading_direction(rr.Case(a, 0, 0)), []))
    rb = rr.plain(sum(rr.reading_direction(rr.Case(b, 0, 0)), []))
    assert "raycode-geo depends least on the direction, skip-fixed most" in ra and "Ray codes cut the spread" in ra
    assert "skip-fixed depends least on the direction, raycode-geo most" in rb and "Ray codes do not cut" in rb


def test_builder_reading_follows_the_rates():
    base = fake_results()
    for factor, verdict in ((1.25, "sbvh wins on speed"), (0.8, "sbvh loses on speed"), (1.0, "sbvh ties on speed")):
        d = copy.deepcopy(base)
        sah, sbvh = d["scenes"][0]["builders"]
        for m in METHODS:
            sbvh["methods"][m]["rays_per_s"]["primary"]["all"] = (
                sah["methods"][m]["rays_per_s"]["primary"]["all"] * factor
            )
        f = finding(d, "bvh_vs_sbvh")
        assert f["answer"].startswith(verdict), f["answer"]
        assert f["numbers"]["median_rays_per_s_ratio"] == pytest.approx(factor)
        assert f["numbers"]["scenes_faster"] == (1 if factor > 1 else 0)


def test_outside_inside_reading_follows_the_shares():
    base = fake_results()
    holds, fails = copy.deepcopy(base), copy.deepcopy(base)
    for m in METHODS:
        for d, behind_in, change in (
            (holds, 0.3, 0.7 if m in ("skip-fixed", "raycode-geo") else 1.0),
            (fails, 0.05, 1.0 if m in ("skip-fixed", "raycode-geo") else 0.7),
        ):
            for b in d["scenes"][0]["builders"]:
                r = b["methods"][m]
                r["outside"]["shares"]["behind"] = 0.05
                r["inside"]["shares"]["behind"] = behind_in
                r["inside"]["box_tests_per_oracle"] = r["outside"]["box_tests_per_oracle"] * change
    fh, ff = finding(holds, "outside_inside"), finding(fails, "outside_inside")
    assert (
        fh["answer"].startswith("The thesis holds: it holds in 2 of 2")
        and "the stackless methods profit" in fh["answer"]
    )
    assert ff["answer"].startswith("The thesis fails: it holds in 0 of 2") and "do not profit" in ff["answer"]
    assert fh["numbers"]["cases_behind_grows"] == 2 and ff["numbers"]["cases_behind_grows"] == 0
    assert fh["numbers"]["median_change_stackless"] == pytest.approx(0.7)
    assert ff["numbers"]["median_change_stack"] == pytest.approx(0.7)


def test_naive_reading_follows_the_box_tests():
    base = fake_results()
    for ratio, verdict in ((2.0, "Naive order loses: "), (0.9, "Naive order holds up: ")):
        d = copy.deepcopy(base)
        for b in d["scenes"][0]["builders"]:
            bto = min(b["methods"][m]["outside"]["box_tests_per_oracle"] for m in METHODS if m != "stack-naive")
            b["methods"]["stack-naive"]["outside"]["box_tests_per_oracle"] = bto * ratio
        f = finding(d, "naive")
        assert f["answer"].startswith(verdict), f["answer"]
        assert f["numbers"]["stack-naive_box_tests_per_oracle_ratio"] == pytest.approx(ratio)


def test_findings_without_the_measurements_say_so():
    d = fake_results(methods=["stack-dist", "raycode-geo"], builders=("sah",))
    found = {f["id"]: f for f in rr.findings(d)}
    assert found["bvh_vs_sbvh"]["answer"] == "Not measured: the run built only sah, not an SBVH beside another builder."
    assert found["naive"]["answer"].startswith("Not measured: ")
    assert found["direction"]["answer"].startswith(("Yes: ", "No: ", "Partly: "))
    assert "other methods" in found["direction"]["answer"]


# --- the page's helpers ---------------------------------------------------------------------


@pytest.mark.parametrize(
    "value, scale, text",
    [
        (12345, 1, "12,345"),
        (0, 1, "0"),
        (1.234, 1, "1.23"),
        (1.2, 1, "1.20"),
        (0.05, 1, "0.0500"),
        (123.4, 1, "123"),
        (999.7, 1, "1,000"),
        (9.996, 1, "10.0"),
        (0.09996, 1, "0.100"),
        (1234.6, 1, "1,235"),
        (2.5e-5, 1, "2.50e-05"),
        (-1.5, 1, "-1.50"),
        (0.0, 1, "0"),
        (1.2e6, 1e-6, "1.20"),
        (2.345e9, 1e-6, "2,345"),
        (0.4567, 100, "45.7"),
        (3, 100, "300"),
        (None, 1, "n/a"),
    ],
)
def test_fmt_num(value, scale, text):
    assert rr.fmt_num(value, scale) == text


def test_esc_and_paths():
    assert rr.esc('<a href="x">&\'') == "&lt;a href=&quot;x&quot;&gt;&amp;&#x27;"
    d = {"a": [{"b": {"1": 5, "c-d": None}}]}
    assert rr.resolve(d, "a.0.b.1") == 5 and rr.resolve(d, "a.0.b.c-d") is None
    with pytest.raises(KeyError):
        rr.resolve(d, "a.1")
    assert rr.num_value({"x": 3, "y": 4}, "x", "y") == 0.75
    n = rr.Num("a.0.b.1", 5, "1e-6", "x")
    assert n.html() == '<span class="num" data-json="a.0.b.1" data-json-over="x" data-scale="1e-6">5.00e-06</span>'
