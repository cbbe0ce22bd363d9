// `--version` for the programs without a CLI11 parser (the benchmarks): one line, the project
// version and the git commit it was configured from, as pfr --version prints it.
// SPDX-License-Identifier: MIT
#pragma once

#include <cstdio>
#include <cstring>

namespace pfr {

// True (after printing "NAME VERSION") when the only argument is --version: main returns 0.
inline bool print_version_if_asked(int argc, char **argv, const char *name) {
    if (argc == 2 && std::strcmp(argv[1], "--version") == 0) {
        std::printf("%s %s\n", name, PFR_VERSION_STRING);
        return true;
    }
    return false;
}

} // namespace pfr
