// examples/stairs/stairs_main.hpp: the command line of the stairs examples (stairs_main.cpp has the
// options, the outputs and the exit codes).
#pragma once

#include <string>

namespace proxima {
namespace examples {

/// Parses argv, plans `default_scenario` (a file of examples/scenarios/) unless --scenario says
/// otherwise, prints the log and the summary, writes out/<name>/{solution,report}.json. Returns the
/// process's exit code: 0 converged (or acceptable), 1 another solver status, 2 bad input.
int stairs_main(int argc, char** argv, const std::string& name, const std::string& default_scenario);

}  // namespace examples
}  // namespace proxima
