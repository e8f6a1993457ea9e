"""The rules and readings of the report page (raycode.report, docs/report.md) on synthetic
results (report_fake.py: never a result): the rules take every method that its properties in
method_info qualify, the readings and verdicts follow the numbers and the paired speed samples,
and the helpers format and point at the numbers as the page needs."""

import copy
import re

import pytest

import raycode.report as report
from raycode.report import findings as rf
from raycode.report import numbers as rn
from raycode.report import readings as rr
from raycode.report.model import Case, Derived
from report_fake import METHOD_INFO, fake_results

METHODS = ["stack-dist", "skip-fixed", "raycode-geo", "stack-naive"]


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


# --- the package's helpers ------------------------------------------------------------------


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
