"""The numbers of the page: one text format (fmt_num), dotted paths into the report's JSON files,
and Num, a number that knows where it comes from.

Every number on the page is a <span class="num" data-json="PATH"> whose text is
fmt_num(value at PATH, data-scale); PATH points into results.json, or into findings.json when
the span has data-file="findings.json" (numbers the page derives: findings, paired ratios). A
ratio of two values of results.json also names its divisor in data-json-over."""
from __future__ import annotations

import math
from dataclasses import dataclass

from markupsafe import Markup

FINDINGS_FILE = "findings.json"


def is_num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def fmt_num(value, scale=1.0) -> str:
    """The one text of a number: an int (unscaled) as it is, thousands grouped with ','; any other
    number times `scale` to 3 significant digits, trailing zeros kept, values from 1000 on
    rounded to an integer and grouped, below 0.001 in exponent form; 'n/a' for null."""
    if value is None:
        return "n/a"
    if not is_num(value):
        raise TypeError(f"not a number: {value!r}")
    if isinstance(value, int) and scale == 1:
        return f"{value:,}"
    x = float(value) * float(scale)
    if not math.isfinite(x):
        return "n/a"
    if x == 0:
        return "0"
    mag = math.floor(math.log10(abs(x)))
    if mag >= 3:
        return f"{round(x):,}"
    if mag < -3:
        return f"{x:.2e}"
    digits = 2 - mag
    text = f"{x:.{digits}f}"
    if abs(float(text)) >= 10 ** (mag + 1):  # rounding carried into the next decade (9.996)
        if mag + 1 >= 3:
            return f"{round(x):,}"
        text = f"{x:.{digits - 1}f}"
    return text


def json_path(*segments) -> str:
    """The dotted path of data-json: keys and list indices joined by '.'."""
    return ".".join(str(s) for s in segments)


def resolve(data, dotted):
    """The value at a dotted path (a list index is a number); KeyError if none."""
    node = data
    for seg in dotted.split("."):
        if isinstance(node, list):
            if not seg.isdigit() or int(seg) >= len(node):
                raise KeyError(dotted)
            node = node[int(seg)]
        elif isinstance(node, dict) and seg in node:
            node = node[seg]
        else:
            raise KeyError(dotted)
    return node


def num_value(data, dotted, over=None):
    """What a span.num shows before scaling: the value at `dotted`, divided by the one at `over`
    when it is a ratio (None when either is null or the divisor is 0)."""
    a = resolve(data, dotted)
    if over is None:
        return a
    b = resolve(data, over)
    if a is None or b is None or b == 0:
        return None
    return a / b


def dig(obj, *keys):
    """obj[k0][k1]... or None where a key is absent or a value null."""
    for k in keys:
        if isinstance(obj, dict):
            obj = obj.get(k)
        elif isinstance(obj, list) and isinstance(k, int) and 0 <= k < len(obj):
            obj = obj[k]
        else:
            return None
        if obj is None:
            return None
    return obj


@dataclass(frozen=True)
class Num:
    """A number on the page: its path, value and display scale; `over` is the path of the divisor
    of a ratio, `file` the file the path points into (None: results.json)."""

    path: str
    value: object
    scale: str = "1"
    over: str | None = None
    file: str | None = None

    def text(self) -> str:
        return fmt_num(self.value, float(self.scale))

    def __html__(self) -> str:
        # Jinja2 (autoescape) renders a Num through this; every attribute value is escaped.
        if self.value is None:
            return "n/a"
        attrs = Markup(' data-json="{}"').format(self.path)
        if self.over is not None:
            attrs += Markup(' data-json-over="{}"').format(self.over)
        if self.scale != "1":
            attrs += Markup(' data-scale="{}"').format(self.scale)
        if self.file is not None:
            attrs += Markup(' data-file="{}"').format(self.file)
        return Markup('<span class="num"{}>{}</span>').format(attrs, self.text())

    def __str__(self) -> str:
        return self.text()


def plain(parts) -> str:
    """A sentence (strings and Nums) as plain text."""
    return "".join(p.text() if isinstance(p, Num) else str(p) for p in parts)


def names(items) -> str:
    """'a', 'a and b', 'a, b and c'."""
    items = list(items)
    if len(items) <= 1:
        return "".join(items)
    return ", ".join(items[:-1]) + " and " + items[-1]
