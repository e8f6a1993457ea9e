"""The cases of a report (one scene built by one builder), the rules that pick methods by their
properties in results.json's method_info, and the paired speed comparisons.

A rule never names methods: it reads family, width, order, state, stackless and runs (the method
table's columns, docs/methods.md), so a method added to the table lands in every rule its
properties qualify it for."""
from __future__ import annotations

import re
from dataclasses import dataclass, field

from .._ratio import paired_ratio
from .numbers import FINDINGS_FILE, Num, dig, is_num, json_path

MAIN_RATE = ("rays_per_s", "primary", "all")  # the rate the readings compare
MAIN_SPEED = ("primary", "all")  # the speed samples of that rate: set, thread count


# --- the rules: which methods a comparison takes -------------------------------------------


def is_reference(info: dict) -> bool:
    """brute: no boxes, left out of every comparison."""
    return info["family"] == "reference"


def is_ray_code(info: dict) -> bool:
    """Child order from the ray code: the ray-code family and Hapala's automaton on it."""
    return info["family"] in ("raycode", "automaton")


def is_skip(info: dict) -> bool:
    return info["family"] == "skip"


def is_stackless(info: dict) -> bool:
    """Keeps no stack: tests each node's own box when it reaches it."""
    return bool(info["stackless"])


def is_stack(info: dict) -> bool:
    """An ordered method with a stack (the naive orders are their own group)."""
    return info["family"] == "stack"


def is_naive(info: dict) -> bool:
    """Ignores the ray when ordering children."""
    return info["family"] == "naive"


def is_timed_on_cpu(info: dict) -> bool:
    return info["runs"] == "both"


# --- the paired speed comparisons ----------------------------------------------------------


@dataclass(frozen=True)
class Comparison:
    """Speed of a over b from their paired samples, stored at `index` of findings.json's
    comparisons: the Nums point there."""

    index: int
    entry: dict

    def _num(self, key):
        return Num(json_path("comparisons", self.index, key), self.entry[key], file=FINDINGS_FILE)

    @property
    def ratio(self) -> float:
        return self.entry["ratio"]

    @property
    def verdict(self) -> str:
        return self.entry["verdict"]

    def parts(self, unit="×") -> list:
        """'1.12× (0.98–1.25, 7 pairs: within noise)' as a sentence's parts."""
        return [self._num("ratio"), f"{unit} (", self._num("lo"), "–", self._num("hi"), ", ",
                self._num("pairs"), f" pairs: {self.verdict})"]


@dataclass
class Derived:
    """What the page derives from results.json and writes to findings.json: the findings and
    every paired comparison the page or the findings show."""

    data: dict
    comparisons: list = field(default_factory=list)
    _index: dict = field(default_factory=dict)

    def compare(self, a, b, label_a, label_b):
        """a, b: (path, samples) of two series timed in the same rounds; None if either is None."""
        if a is None or b is None:
            return None
        key = (a[0], b[0])
        if key not in self._index:
            r = paired_ratio(a[1], b[1])
            self._index[key] = len(self.comparisons)
            self.comparisons.append({"a": label_a, "b": label_b, "a_seconds": a[0], "b_seconds": b[0],
                                     **r.as_dict()})
        i = self._index[key]
        return Comparison(i, self.comparisons[i])

    def speed(self, si, source, kind, threads):
        """(path, samples) of one series of scene si's speed (source: a builder's method as
        (builder, method), or "embree"), or None when it was not timed."""
        seconds = dig(self.data["scenes"][si], "speed", "sets", kind, "seconds")
        keys = ("embree", threads) if source == "embree" else (*source, threads)
        samples = dig(seconds, *keys)
        if not samples:
            return None
        return json_path("scenes", si, "speed", "sets", kind, "seconds", *keys), samples


@dataclass
class Case:
    """One scene built by one builder, with the methods run on it (in the table order)."""

    data: dict
    si: int
    bi: int

    @property
    def scene(self):
        return self.data["scenes"][self.si]

    @property
    def builder(self):
        return self.scene["builders"][self.bi]

    @property
    def name(self):
        return self.builder["builder"]

    @property
    def methods(self):
        return [m for m in self.data["methods"] if m in self.builder["methods"]]

    @property
    def traversals(self):
        """The methods the readings compare: all but the reference (brute)."""
        return [m for m in self.methods if not is_reference(self.info(m))]

    @property
    def title(self):
        return f"{self.scene['name']} · {self.name}"

    @property
    def slug(self):
        return slug(self.si, self.scene["name"], self.name)

    def info(self, m) -> dict:
        return self.data["method_info"][m]

    def family(self, m) -> str:
        return self.info(m)["family"]

    def path(self, *rest):
        return json_path("scenes", self.si, "builders", self.bi, *rest)

    def get(self, m, *rest):
        return dig(self.builder["methods"], m, *rest)

    def num(self, m, *rest, scale="1"):
        return Num(self.path("methods", m, *rest), self.get(m, *rest), scale)

    def bnum(self, *rest, scale="1"):
        return Num(self.path(*rest), dig(self.builder, *rest), scale)

    def ratio(self, ma, rest_a, mb, rest_b, other=None):
        """get(ma, rest_a) / (other or self).get(mb, rest_b) as a Num."""
        other = other or self
        a, b = self.get(ma, *rest_a), other.get(mb, *rest_b)
        value = a / b if is_num(a) and is_num(b) and b != 0 else None
        return Num(self.path("methods", ma, *rest_a), value, "1", other.path("methods", mb, *rest_b))

    def of(self, rule, key=None):
        """The traversal methods a rule takes (with a value at `key` when given)."""
        return [m for m in self.traversals if rule(self.info(m)) and (key is None or is_num(self.get(m, *key)))]

    def seconds(self, derived: Derived, m, kind="primary", threads="all"):
        return derived.speed(self.si, (self.name, m), kind, threads)


def slug(*parts) -> str:
    """A file name's part from a scene index, name and builder: letters, digits and '_'."""
    return re.sub(r"[^A-Za-z0-9]+", "_", "-".join(str(p) for p in (f"s{parts[0]}",) + parts[1:])).strip("_")


def cases(data):
    return [Case(data, si, bi) for si, s in enumerate(data["scenes"]) for bi in range(len(s["builders"]))]


def pick_baseline(scene):
    """(baseline builder index, [other builder indices]): sah when run, else the first builder."""
    ids = [b["builder"] for b in scene["builders"]]
    base = ids.index("sah") if "sah" in ids else 0
    return base, [i for i in range(len(ids)) if i != base]


def best(items, key):
    """The item of smallest key (the first of equals), or None."""
    items = list(items)
    return min(items, key=key) if items else None


def worst(items, key):
    items = list(items)
    return max(items, key=key) if items else None
