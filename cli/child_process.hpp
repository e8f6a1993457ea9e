#pragma once
// Running another program from the CLI: the report's page is drawn by Python.
#include <string>
#include <vector>

namespace raycode::cli {

// Runs argv[0] (looked up in PATH) with the arguments argv[1...] through the C++ standard
// library's std::system, each argument quoted for the shell, with this process's standard
// output and error (or neither, when quiet). Returns the program's exit status; 127 when it could
// not be run, 128 + N when signal N ended it.
int run_program(const std::vector<std::string>& argv, bool quiet = false);

// text quoted for a POSIX shell: 'text', every ' written as '\''.
std::string shell_quote(const std::string& text);

}  // namespace raycode::cli
