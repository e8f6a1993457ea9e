"""Reading DIR/results.json and checking it against the one schema, results.schema.json (package
data; the C++ writer's test validates against the same file). What a JSON Schema cannot state is
checked here after it: images are files of the folder, per-direction lists are as long as
`dirs`, a builder's methods are among `methods`."""
from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources
from pathlib import Path

FORMAT = "raycode-report-1"


class ReportError(Exception):
    """Bad input: the message names the file and the field."""


@lru_cache(maxsize=None)
def results_schema() -> dict:
    """The JSON Schema of results.json."""
    return json.loads(resources.files(__package__).joinpath("results.schema.json").read_text("utf-8"))


def _validator():
    import jsonschema

    cls = jsonschema.validators.validator_for(results_schema())
    return cls(results_schema())


_JSON_TYPES = {"object": "an object", "array": "a list", "string": "a string", "boolean": "true or false",
               "number": "a number", "integer": "an integer", "null": "null"}


def _json_type(value) -> str:
    for kind, name in ((type(None), "null"), (bool, "true or false"), ((int, float), "a number"),
                       (dict, "an object"), (list, "a list"), (str, "a string")):
        if isinstance(value, kind):
            return name
    return type(value).__name__


def _message(error) -> str:
    """One readable line for a jsonschema error: `path: what is wrong`."""
    where = ".".join(str(p) for p in error.absolute_path)
    v = error.validator
    if v == "required":
        missing = error.message.split("'")[1]
        return f"{where + '.' if where else ''}{missing}: missing"
    if v == "type":
        want = error.validator_value if isinstance(error.validator_value, list) else [error.validator_value]
        names = " or ".join(_JSON_TYPES[t] for t in want if t != "null")
        if where == "":
            return f"expected {names} at the top, got {_json_type(error.instance)}"
        return f"{where}: expected {names}, got {_json_type(error.instance)}"
    if v == "const":
        return f"{where}: is {error.instance!r}, expected {error.validator_value!r}"
    if v == "enum":
        return f"{where}: {error.instance!r} is not one of {', '.join(map(repr, error.validator_value))}"
    return f"{where or 'results.json'}: {error.message}"


def _rank(error):
    # The deepest error first: it names the field, not the object that holds it.
    return (-len(error.absolute_path), error.validator != "type")


def check(data: dict, out_dir: Path | None = None) -> None:
    """Raises ReportError naming the first field that breaks the schema (and, with out_dir, an
    image path that is no file of the folder)."""
    if isinstance(data, dict) and data.get("format") != FORMAT:
        # Another kind of file: its other fields are not worth a word.
        raise ReportError("format: missing" if "format" not in data else
                          f"format: is {data['format']!r}, expected {FORMAT!r}")
    errors = sorted(_validator().iter_errors(data), key=_rank)
    if errors:
        err = errors[0]
        while err.context:  # oneOf/anyOf wrap their causes: name the most specific one
            err = sorted(err.context, key=_rank)[0]
        raise ReportError(_message(err))
    methods = set(data["methods"])
    for m in data["methods"]:
        if m not in data["method_info"]:
            raise ReportError(f"method_info.{m}: missing")
    for si, scene in enumerate(data["scenes"]):
        for bi, b in enumerate(scene["builders"]):
            bw = f"scenes.{si}.builders.{bi}"
            for m, r in b["methods"].items():
                mw = f"{bw}.methods.{m}"
                if m not in methods:
                    raise ReportError(f"{mw}: {m!r} is not in methods")
                d = r.get("direction") or {}
                n = len(d.get("dirs") or [])
                for k in ("box_tests_per_oracle", "box_tests", "behind_share"):
                    if d.get(k) is not None and len(d[k]) != n:
                        raise ReportError(f"{mw}.direction.{k}: {len(d[k])} values for {n} dirs")
            if out_dir is not None:
                _check_image(b.get("shaded_image"), f"{bw}.shaded_image", out_dir)
                for m, rel in ((b.get("heat") or {}).get("images") or {}).items():
                    _check_image(rel, f"{bw}.heat.images.{m}", out_dir)
        _check_speed(scene["speed"], f"scenes.{si}.speed", data)


def _check_speed(speed, where, data):
    rounds, threads = speed["rounds"], set(speed["threads"])
    for kind, s in speed["sets"].items():
        for source, per in s["seconds"].items():
            series = {"": per} if source == "embree" else per
            for m, by_threads in series.items():
                sw = ".".join(x for x in (where, "sets", kind, "seconds", source, m) if x)
                for t, samples in by_threads.items():
                    if t not in threads:
                        raise ReportError(f"{sw}.{t}: {t!r} is not a key of {where}.threads")
                    if len(samples) != rounds:
                        raise ReportError(f"{sw}.{t}: {len(samples)} samples for {rounds} rounds")
        if "embree" in s["seconds"] and data.get("embree") is None:
            raise ReportError(f"{where}.sets.{kind}.seconds.embree: Embree timings but embree is null")


def _check_image(rel, where, out_dir: Path):
    if rel is None:
        return
    p = Path(rel)
    if p.is_absolute() or ".." in p.parts or "\\" in rel or ":" in rel:
        raise ReportError(f"{where}: {rel!r} is not a relative path inside the report folder")
    if not (out_dir / p).is_file():
        raise ReportError(f"{where}: {rel} does not exist in {out_dir}")


def _no_constant(name):
    raise ValueError(f"{name} is not JSON")


def load_results(out_dir) -> dict:
    """DIR/results.json, checked; ReportError on bad input."""
    out_dir = Path(out_dir)
    path = out_dir / "results.json"
    if not out_dir.is_dir():
        raise ReportError(f"{out_dir}: not a directory")
    if not path.exists():
        raise ReportError(f"{path}: no such file (run `raycode report --out {out_dir}` first)")
    if not path.is_file():
        raise ReportError(f"{path}: not a regular file")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ReportError(f"{path}: cannot read: {e}") from None
    try:
        data = json.loads(text, parse_constant=_no_constant)
    except json.JSONDecodeError as e:
        raise ReportError(f"{path}: not valid JSON: line {e.lineno} column {e.colno}: {e.msg}") from None
    except ValueError as e:
        raise ReportError(f"{path}: not valid JSON: {e}") from None
    try:
        check(data, out_dir)
    except ReportError as e:
        raise ReportError(f"{path}: {e}") from None
    return data
