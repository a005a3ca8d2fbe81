#pragma once
// The tubebed command line: `run`, `check`, `--help`. Turns InputError into exit status 2 with a
// one-line message and Fault into exit status 3, so that no user error ends in a stack trace.

namespace tubebed::app {

int tubebedMain(int argc, char** argv);

} // namespace tubebed::app
