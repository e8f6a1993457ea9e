// The page of `raycode report`: Python's raycode.report (python/raycode/report/) reads
// results.json and writes index.html, the plots and findings.json.
#include <fmt/format.h>

#include <cstdlib>

#include "child_process.hpp"
#include "raycode/core/error.hpp"
#include "report.hpp"

namespace raycode::cli {

std::string report_python() {
  if (const char* p = std::getenv("RAYCODE_PYTHON"); p && *p) return p;
  return "python3";
}

void check_report_python(const std::string& python) {
  if (run_program({python, "-c", "import raycode.report"}, true) != 0)
    throw Error(fmt::format(
        "report: '{}' cannot import raycode.report: install raycode's Python module into it "
        "(`pip install .` in the checkout, or `make python`) or set RAYCODE_PYTHON to a Python "
        "that has it",
        python));
}

void run_report_page(const std::string& python, const std::string& dir) {
  const int rc = run_program({python, "-m", "raycode.report", dir});
  if (rc != 0)
    throw Error(fmt::format("report: the page failed (exit {} of `{} -m raycode.report {}`)", rc,
                            python, dir));
}

}  // namespace raycode::cli
