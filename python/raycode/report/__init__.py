"""The page of `raycode report`: `python -m raycode.report DIR` reads DIR/results.json (written by
`raycode report`, checked against results.schema.json), draws DIR/plots/, and writes the findings
to DIR/findings.json and the page to DIR/index.html; it never rewrites results.json.

One module per job: schema (the schema file and the checks it cannot state), numbers (the number
format and the paths of span.num), model (cases, the rules that pick methods by their properties,
paired speed comparisons), readings and findings, plots (in parallel processes), page (the Jinja2
template and CSS of templates/). docs/report.md is the manual."""
from .findings import QUESTIONS, findings_of
from .page import build
from .schema import FORMAT, ReportError, check, load_results, results_schema

__all__ = ["FORMAT", "QUESTIONS", "ReportError", "build", "check", "findings_of", "load_results", "results_schema"]
