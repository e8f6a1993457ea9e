"""The report page (the package raycode.report, docs/report.md).

`raycode report --quick` on a small scene: its results.json against the one schema (the C++
writer's test), its page opened from disk in headless Chromium (Playwright driving Debian's
/usr/bin/chromium): every image loads, nothing is fetched from the network, every number on the
page is the formatting of the value its data-json path names in results.json or findings.json,
every section is there, the findings on the page are those of findings.json, every speed
comparison is shown with its interval, and a rerun leaves results.json byte for byte as it was.
Then the package alone: bad input ends with a clear error and exit 1, the rules take every method
that its properties qualify, and the readings follow the numbers (synthetic results of
report_fake.py, changed so that another method wins).

RAYCODE_BIN names the raycode binary. The page test is skipped when Playwright or Chromium is
missing (`make test` installs both).
"""

import copy
import hashlib
import io
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

import raycode.report as report
from raycode._ratio import paired_ratio
from raycode.report import findings as rf
from raycode.report import numbers as rn
from raycode.report import readings as rr
from raycode.report.model import Case, Derived
from report_fake import METHOD_INFO, fake_results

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


# --- the rules take methods by their properties ---------------------------------------------

# What each rule of the findings takes, said once more from the method table's vocabulary
# (docs/methods.md): a method that qualifies must be in the finding's list for that rule.
QUALIFIES = {
    ("direction", "ray_code"): lambda i: i["family"] in ("raycode", "automaton"),
    ("direction", "skip"): lambda i: i["family"] == "skip",
    ("bvh_vs_sbvh", "compared"): lambda i: i["family"] != "reference",
    ("outside_inside", "stackless"): lambda i: i["stackless"],
    ("outside_inside", "stack"): lambda i: i["family"] == "stack",
    ("naive", "naive"): lambda i: i["family"] == "naive",
    ("naive", "ordered"): lambda i: i["family"] not in ("naive", "reference"),
    ("embree", "candidates"): lambda i: i["runs"] == "both" and i["family"] != "reference",
}


def test_every_method_is_in_every_finding_its_properties_qualify_it_for():
    methods = list(METHOD_INFO)
    data = fake_results(methods=methods)
    by_id = {f["id"]: f for f in report.findings_of(data)}
    for (fid, role), qualifies in QUALIFIES.items():
        want = [m for m in methods if qualifies(data["method_info"][m])]
        assert by_id[fid]["methods"].get(role) == want, (fid, role)
    # The wide ray-code methods: ray codes for the direction rule, stackless inside.
    for m in ("wide4-raycode", "wide8-raycode"):
        assert m in by_id["direction"]["methods"]["ray_code"] and m in by_id["outside_inside"]["methods"]["stackless"]
    assert "wide8-stack" in by_id["outside_inside"]["methods"]["stack"]


def test_a_new_method_lands_by_its_properties_alone():
    data = fake_results(methods=METHODS + ["wide8-raycode"])
    data["methods"].append("wide16-raycode")
    data["method_info"]["wide16-raycode"] = dict(METHOD_INFO["wide8-raycode"], width=8)
    for b in data["scenes"][0]["builders"]:
        b["methods"]["wide16-raycode"] = copy.deepcopy(b["methods"]["wide8-raycode"])
    by_id = {f["id"]: f for f in report.findings_of(data)}
    assert "wide16-raycode" in by_id["direction"]["methods"]["ray_code"]
    assert "wide16-raycode" in by_id["outside_inside"]["methods"]["stackless"]


# --- the readings follow the numbers --------------------------------------------------------


def finding(data, fid):
    return next(f for f in report.findings_of(data) if f["id"] == fid)


def set_all(data, method, keys, value):
    for b in data["scenes"][0]["builders"]:
        node = b["methods"][method]
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value


def sentences(readings):
    return rn.plain(sum(readings, []))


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
    ra, rb = sentences(rr.reading_direction(Case(a, 0, 0))), sentences(rr.reading_direction(Case(b, 0, 0)))
    assert "raycode-geo depends least on the direction, skip-fixed most" in ra and "Ray codes cut the spread" in ra
    assert "skip-fixed depends least on the direction, raycode-geo most" in rb and "Ray codes do not cut" in rb


def scale_speed(data, builder, factor):
    """The builder's samples made `factor` times as fast as sah's, round by round."""
    sets = data["scenes"][0]["speed"]["sets"]
    for s in sets.values():
        for m, per in s["seconds"][builder].items():
            for t in per:
                per[t] = [x / factor for x in s["seconds"]["sah"][m][t]]


def test_builder_verdict_follows_the_paired_samples():
    base = fake_results()
    for factor, verdict in ((1.25, "sbvh wins on speed"), (0.8, "sbvh loses on speed"),
                            (1.0, "sbvh is within noise on speed")):
        d = copy.deepcopy(base)
        scale_speed(d, "sbvh", factor)
        f = finding(d, "bvh_vs_sbvh")
        assert f["answer"].startswith(verdict), f["answer"]
        assert f["numbers"]["median_rays_per_s_ratio"] == pytest.approx(factor)
        assert f["numbers"]["comparisons_wins"] == (len(METHODS) if factor > 1 else 0)
        assert f["numbers"]["comparisons_loses"] == (len(METHODS) if factor < 1 else 0)
        text = sentences(rr.reading_builders(d, 0, Derived(d)))
        want = {1.25: "Verdict: sbvh wins", 0.8: "Verdict: sbvh loses", 1.0: "same speed within noise"}[factor]
        assert want in text and "pairs:" in text, text


def test_a_noisy_pair_is_within_noise():
    d = fake_results()
    sets = d["scenes"][0]["speed"]["sets"]["primary"]["seconds"]
    sah = sets["sah"]["stack-dist"]["all"]
    # Faster in four rounds, slower in three: the interval straddles 1.
    sets["sbvh"]["stack-dist"]["all"] = [x / f for x, f in zip(sah, (1.3, 0.7, 1.3, 0.7, 1.3, 0.7, 1.3))]
    derived = Derived(d)
    c = rr.compare_methods(derived, Case(d, 0, 1), "stack-dist", Case(d, 0, 0), "stack-dist")
    assert c.verdict == "within noise" and c.entry["lo"] < 1 < c.entry["hi"]
    assert re.search(r"\(0\.\d+–1\.\d+, 7 pairs: within noise\)", rn.plain(c.parts()))


def test_outside_inside_reading_follows_the_shares():
    base = fake_results()
    holds, fails = copy.deepcopy(base), copy.deepcopy(base)
    for m in METHODS:
        for d, behind_in, change in ((holds, 0.3, 0.7 if m in ("skip-fixed", "raycode-geo") else 1.0),
                                     (fails, 0.05, 1.0 if m in ("skip-fixed", "raycode-geo") else 0.7)):
            for b in d["scenes"][0]["builders"]:
                r = b["methods"][m]
                r["outside"]["shares"]["behind"] = 0.05
                r["inside"]["shares"]["behind"] = behind_in
                r["inside"]["box_tests_per_oracle"] = r["outside"]["box_tests_per_oracle"] * change
    fh, ff = finding(holds, "outside_inside"), finding(fails, "outside_inside")
    assert fh["answer"].startswith("The thesis holds: it holds in 2 of 2") and "the stackless methods profit" in fh["answer"]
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


def test_embree_finding_follows_the_samples():
    for factor, verdict in ((2.0, "raycode wins against Embree"), (0.5, "raycode loses against Embree")):
        d = fake_results()
        for kind, s in d["scenes"][0]["speed"]["sets"].items():
            for t in s["seconds"]["embree"]:
                case, m = rf.fastest(d, Derived(d), 0, kind, t)
                s["seconds"]["embree"][t] = [x * factor for x in s["seconds"][case.name][m][t]]
        f = finding(d, "embree")
        assert f["answer"].startswith(verdict), f["answer"]
        assert f["numbers"]["median_rays_per_s_ratio"] == pytest.approx(factor)
        assert f["numbers"]["comparisons_wins" if factor > 1 else "comparisons_loses"] == 4


def test_findings_without_the_measurements_say_so():
    d = fake_results(methods=["stack-dist", "raycode-geo"], builders=("sah",), embree=False)
    by_id = {f["id"]: f for f in report.findings_of(d)}
    assert by_id["bvh_vs_sbvh"]["answer"] == "Not measured: the run built only sah, not an SBVH beside another builder."
    assert by_id["naive"]["answer"].startswith("Not measured: ")
    assert by_id["embree"]["answer"].startswith("Not measured: raycode was built without Embree (")
    assert by_id["direction"]["answer"].startswith(("Yes: ", "No: ", "Partly: "))
    assert "other methods" in by_id["direction"]["answer"]


# --- the package's helpers and its own rules ------------------------------------------------


@pytest.mark.parametrize("value, scale, text", [
    (12345, 1, "12,345"), (0, 1, "0"), (1.234, 1, "1.23"), (1.2, 1, "1.20"), (0.05, 1, "0.0500"),
    (123.4, 1, "123"), (999.7, 1, "1,000"), (9.996, 1, "10.0"), (0.09996, 1, "0.100"), (1234.6, 1, "1,235"),
    (2.5e-5, 1, "2.50e-05"), (-1.5, 1, "-1.50"), (0.0, 1, "0"), (1.2e6, 1e-6, "1.20"), (2.345e9, 1e-6, "2,345"),
    (0.4567, 100, "45.7"), (3, 100, "300"), (None, 1, "n/a"),
])
def test_fmt_num(value, scale, text):
    assert rn.fmt_num(value, scale) == text


def test_num_spans_and_paths():
    d = {"a": [{"b": {"1": 5, "c-d": None}}]}
    assert rn.resolve(d, "a.0.b.1") == 5 and rn.resolve(d, "a.0.b.c-d") is None
    with pytest.raises(KeyError):
        rn.resolve(d, "a.1")
    assert rn.num_value({"x": 3, "y": 4}, "x", "y") == 0.75
    n = rn.Num("a.0.b.1", 5, "1e-6", "x")
    assert n.__html__() == '<span class="num" data-json="a.0.b.1" data-json-over="x" data-scale="1e-6">5.00e-06</span>'
    assert rn.Num('p"<q', 1.5, file="findings.json").__html__() == (
        '<span class="num" data-json="p&#34;&lt;q" data-file="findings.json">1.50</span>')


def test_the_package_keeps_its_files_small_and_its_data_inside():
    for p in PACKAGE.rglob("*"):
        if p.is_file() and p.suffix in (".py", ".j2", ".css", ".json"):
            assert len(p.read_text().splitlines()) <= 500, p
    assert report.results_schema()["properties"]["format"]["const"] == report.FORMAT
    assert not (ROOT / "python" / "report").exists()
