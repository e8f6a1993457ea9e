"""The report page (the package raycode.report, docs/report.md).

`raycode report --quick` on a small scene: its results.json against the one schema (the C++
writer's test), its page opened from disk in headless Chromium (Playwright driving Debian's
/usr/bin/chromium): every image loads, nothing is fetched from the network, every number on the
page is the formatting of the value its data-json path names in results.json or findings.json,
every section is there, the findings on the page are those of findings.json, every speed
comparison is shown with its interval, and a rerun leaves results.json byte for byte as it was.
Then the package alone on synthetic results (report_fake.py): bad input ends with one error line,
exit 1 and nothing written; the page escapes what it shows and has the Embree row or says why
not. test_report_rules.py has the rules and the readings.

RAYCODE_BIN names the raycode binary. The page test is skipped when Playwright or Chromium is
missing (`make test` installs both).
"""

import copy
import hashlib
import io
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

import raycode.report as report
from raycode._ratio import paired_ratio
from raycode.report import numbers as rn
from report_fake import fake_results

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "python" / "raycode" / "report"
BIN = os.environ.get("RAYCODE_BIN", "build/release/bin/raycode")
CHROMIUM = "/usr/bin/chromium"
METHODS = ["stack-dist", "skip-fixed", "raycode-geo", "stack-naive"]
REPORT_ARGS = ["--scene", "proc:atrium:5000", "--quick", "--warp-model", "--methods", ",".join(METHODS)]
HEADINGS = ["Findings", "1. Direction dependence", "2. BVH vs SBVH", "3. Outside vs inside", "4. Naive traversal",
            "5. Speed and cost", "6. Pictures"]
FINDING_IDS = ["direction", "bvh_vs_sbvh", "outside_inside", "naive", "embree"]
VERDICTS = ("wins", "loses", "within noise")


def run_page(out_dir, *args):
    return subprocess.run([sys.executable, "-m", "raycode.report", str(out_dir), *args], capture_output=True,
                          text=True, timeout=300)


def sha(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


# --- `raycode report` and its page in Chromium ----------------------------------------------


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    helped = subprocess.run([BIN, "report", "--help"], capture_output=True, text=True)
    assert helped.returncode == 0, f"{BIN} has no `report` command: {helped.stderr.strip()}"
    out = tmp_path_factory.mktemp("report") / "out"
    r = subprocess.run([BIN, "report", *REPORT_ARGS, "--out", out], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    for name in ("results.json", "index.html", "findings.json"):
        assert (out / name).is_file(), name
    return out


@pytest.fixture(scope="module")
def results(report_dir):
    return json.loads((report_dir / "results.json").read_text())


@pytest.fixture(scope="module")
def found(report_dir):
    return json.loads((report_dir / "findings.json").read_text())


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
    assert "findings" not in results  # the page writes its own file


def test_results_json_matches_the_schema(report_dir, results):
    # The writer's side of the one schema (results.schema.json): what `raycode report` writes.
    report.check(results, report_dir)
    speed = results["scenes"][0]["speed"]
    assert speed["rounds"] >= 5 and set(speed["sets"]) >= {"primary", "diffuse"}
    for b in results["scenes"][0]["builders"]:
        for m in METHODS:
            for t in speed["threads"]:
                assert len(speed["sets"]["primary"]["seconds"][b["builder"]][m][t]) == speed["rounds"], (m, t)
    assert (results["embree"] is None) == isinstance(results.get("embree_unavailable"), str)
    for m in METHODS:
        assert set(results["method_info"][m]) >= {"family", "layout", "width", "order", "state", "state_bytes",
                                                 "stackless", "runs"}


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


def test_every_number_on_the_page_is_in_results_json(page, results, found):
    spans = page.evaluate(
        "[...document.querySelectorAll('span.num')].map(s => [s.dataset.json, s.dataset.jsonOver || null, "
        "s.dataset.scale || null, s.dataset.file || null, s.textContent])")
    assert len(spans) > 200
    files = {None: results, rn.FINDINGS_FILE: found}
    for path, over, scale, file, text in spans:
        value = rn.num_value(files[file], path, over)
        assert value is not None, path
        assert text == rn.fmt_num(value, float(scale) if scale else 1.0), (path, over, scale, file, text)
    paths = {p for p, *_ in spans}
    # Rates are shown in M rays/s, ratios of rates as they are.
    rates = [(p, o, s) for p, o, s, f, _ in spans if ".rays_per_s." in p]
    assert rates and all(s == ("1e-6" if o is None else None) for _, o, s in rates)
    for m in METHODS:
        assert f"scenes.0.builders.1.methods.{m}.direction.spread" in paths
        assert f"scenes.0.builders.0.methods.{m}.inside.shares.behind" in paths


def test_every_comparison_is_paired_and_shown_with_its_interval(page, results, found):
    assert found["comparisons"]
    for k, c in enumerate(found["comparisons"]):
        again = paired_ratio(rn.resolve(results, c["a_seconds"]), rn.resolve(results, c["b_seconds"]))
        assert again.as_dict() == {key: c[key] for key in ("ratio", "lo", "hi", "verdict", "pairs")}, c
        assert c["pairs"] >= 5 and c["lo"] <= c["ratio"] <= c["hi"] and c["verdict"] in VERDICTS
    shown = set(page.evaluate("[...document.querySelectorAll('span.num[data-file]')].map(s => s.dataset.json)"))
    for k in range(len(found["comparisons"])):
        assert {f"comparisons.{k}.{key}" for key in ("ratio", "lo", "hi", "pairs")} <= shown, k
    speed = page.inner_text("#speed")
    assert any(v in speed for v in VERDICTS) and "pairs:" in speed


def test_page_has_the_embree_row_or_says_why_not(page, results):
    rows = page.evaluate("[...document.querySelectorAll('#speed tr.embree')].map(r => r.textContent)")
    cases = sum(len(s["builders"]) for s in results["scenes"])
    if results["embree"] is not None:
        assert len(rows) == cases and all(r.startswith("Embree") for r in rows)
    else:
        assert not rows
        assert f"Embree was not built in, so there is no Embree row: {results['embree_unavailable']}" in page.inner_text(
            "#speed")


def test_page_has_every_section_with_a_reading(page):
    assert page.evaluate("[...document.querySelectorAll('h2')].map(h => h.textContent)") == HEADINGS
    counts = page.evaluate(
        "[...document.querySelectorAll('section')].map(s => "
        "[s.id, s.querySelectorAll('p.reading').length, s.querySelectorAll('p.reading span.num').length])")
    assert [c[0] for c in counts] == ["findings", "direction", "builders", "outside-inside", "naive", "speed",
                                      "pictures"]
    for sid, readings, numbers in counts[1:]:
        assert readings >= 1 and numbers >= 2, sid


def test_page_findings_are_those_of_findings_json(page, results, found):
    shown = page.evaluate(
        "[...document.querySelectorAll('li.finding')].map(li => [li.dataset.id, "
        "li.querySelector('.question').textContent, li.querySelector('.answer').textContent])")
    assert found["format"] == "raycode-findings-1"
    assert [f["id"] for f in found["findings"]] == FINDING_IDS
    assert shown == [[f["id"], f["question"], f["answer"]] for f in found["findings"]]
    for f in found["findings"]:
        assert all(rn.is_num(v) for v in f["numbers"].values()), f
    # They are what the package derives from the measurements now.
    assert found["findings"] == report.findings_of(results)


def test_rerun_leaves_results_json_as_it_was(report_dir, found, tmp_path):
    again = tmp_path / "again"
    shutil.copytree(report_dir, again)
    (again / "findings.json").unlink()
    before = sha(again / "results.json")
    r = run_page(again, "--jobs", "2")
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""  # no progress bar when stderr is not a terminal
    assert sha(again / "results.json") == before
    assert json.loads((again / "findings.json").read_text()) == found
    assert not [p.name for p in again.rglob("*") if ".tmp" in p.name]


# --- the package on its own: the command and bad input --------------------------------------


def test_help():
    r = run_page("--help")
    assert r.returncode == 0 and "--jobs" in r.stdout and "findings.json" in r.stdout, r.stdout + r.stderr


def assert_fails(out_dir, message):
    before = sha(out_dir / "results.json") if (out_dir / "results.json").is_file() else None
    r = run_page(out_dir)
    assert r.returncode == 1, r.stdout + r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("raycode.report: error: ") and message in lines[0], r.stderr
    for name in ("index.html", "findings.json", "plots"):
        assert not (out_dir / name).exists(), name
    if before is not None:
        assert sha(out_dir / "results.json") == before


def test_missing_folder_or_file(tmp_path):
    assert_fails(tmp_path / "nowhere", "not a directory")
    assert_fails(tmp_path, "results.json: no such file")


@pytest.mark.parametrize("text, message", [
    ("", "not valid JSON: line 1 column 1"),
    ('{"format": "raycode-report-1", "scenes": [', "not valid JSON: line 1"),
    ("[1, 2]", "expected an object at the top, got a list"),
    ('{"format": "raycode-stats-1"}', "format: is 'raycode-stats-1', expected 'raycode-report-1'"),
    ('{"format": "raycode-report-1", "methods": ["a"], "method_info": {}, "embree": null}', "scenes: missing"),
    ('{"format": "raycode-report-1", "x": NaN}', "NaN is not JSON"),
])
def test_garbled_results_json(tmp_path, text, message):
    (tmp_path / "results.json").write_text(text)
    assert_fails(tmp_path, message)


def test_results_json_breaking_the_schema(tmp_path):
    data = fake_results(tmp_path)
    b0 = "scenes.0.builders.0"
    cases = [
        (lambda d: d["scenes"][0]["builders"][0]["methods"]["skip-fixed"]["direction"].update(spread="wide"),
         f"{b0}.methods.skip-fixed.direction.spread: expected a number, got a string"),
        (lambda d: d["scenes"][0]["builders"][1]["methods"]["stack-dist"]["outside"].update(shares=[1]),
         "scenes.0.builders.1.methods.stack-dist.outside.shares: expected an object, got a list"),
        (lambda d: d["scenes"][0]["builders"][0]["methods"].update({"warp-drive": {}}),
         f"{b0}.methods.warp-drive: 'warp-drive' is not in methods"),
        (lambda d: d["scenes"][0]["builders"][0].update(shaded_image="/etc/passwd"),
         f"{b0}.shaded_image: '/etc/passwd' is not a relative path inside the report folder"),
        (lambda d: d["scenes"][0]["builders"][0]["heat"]["images"].update({"stack-dist": "img/gone.png"}),
         f"{b0}.heat.images.stack-dist: img/gone.png does not exist"),
        (lambda d: d["scenes"][0]["builders"][0]["methods"]["raycode-geo"]["direction"]["box_tests_per_oracle"].pop(),
         f"{b0}.methods.raycode-geo.direction.box_tests_per_oracle: 71 values for 72 dirs"),
        (lambda d: d["method_info"]["raycode-geo"].pop("stackless"), "method_info.raycode-geo.stackless: missing"),
        (lambda d: d["method_info"]["raycode-geo"].update(order="sideways"),
         "method_info.raycode-geo.order: 'sideways' is not one of"),
        (lambda d: d["scenes"][0]["speed"]["sets"]["primary"]["seconds"]["sah"]["stack-dist"]["all"].pop(),
         "scenes.0.speed.sets.primary.seconds.sah.stack-dist.all: 6 samples for 7 rounds"),
        (lambda d: d["scenes"][0]["speed"].update(rounds=3), "scenes.0.speed.rounds: 3 is less than the minimum of 5"),
        (lambda d: d.pop("embree"), "embree: missing"),
        (lambda d: d["scenes"][0].pop("speed"), "scenes.0.speed: missing"),
    ]
    for change, message in cases:
        d = copy.deepcopy(data)
        change(d)
        (tmp_path / "results.json").write_text(json.dumps(d))
        assert_fails(tmp_path, message)


def test_page_of_a_fake_run_with_and_without_embree(tmp_path):
    for embree in (True, False):
        out = tmp_path / f"embree-{embree}"
        fake_results(out, embree=embree)
        before = sha(out / "results.json")
        r = run_page(out, "--jobs", "2")
        assert r.returncode == 0, r.stderr
        assert sha(out / "results.json") == before
        html = (out / "index.html").read_text()
        doc = json.loads((out / "findings.json").read_text())
        embree_finding = next(f for f in doc["findings"] if f["id"] == "embree")
        if embree:
            assert html.count('<tr class="embree">') == 2
            assert embree_finding["comparisons"] and embree_finding["answer"].startswith("raycode ")
            # 1 and all threads, primary and diffuse rays: four cases of one scene.
            assert embree_finding["numbers"]["comparisons"] == 4
        else:
            assert '<tr class="embree">' not in html and "Embree was not built in" in html
            assert embree_finding["answer"] == ("Not measured: raycode was built without Embree "
                                                "(raycode was configured with RAYCODE_EMBREE=OFF).")


def test_the_page_escapes_what_it_shows(tmp_path):
    data = fake_results(tmp_path)
    data["scenes"][0]["name"] = '<img src=x onerror="alert(1)">&'
    data["command"] = "raycode report --out '<b>'"
    (tmp_path / "results.json").write_text(json.dumps(data))
    r = run_page(tmp_path, "--jobs", "1")
    assert r.returncode == 0, r.stderr
    html = (tmp_path / "index.html").read_text()
    assert "<img src=x" not in html and "&lt;img src=x onerror=&#34;alert(1)&#34;&gt;&amp;" in html
    assert "&#39;&lt;b&gt;&#39;" in html


# --- the package's own rules ---------------------------------------------------------------


def test_the_package_keeps_its_files_small_and_its_data_inside():
    for p in PACKAGE.rglob("*"):
        if p.is_file() and p.suffix in (".py", ".j2", ".css", ".json"):
            assert len(p.read_text().splitlines()) <= 500, p
    assert report.results_schema()["properties"]["format"]["const"] == report.FORMAT
    assert not (ROOT / "python" / "report").exists()
