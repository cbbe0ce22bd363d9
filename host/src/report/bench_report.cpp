// pfr-bench-report: time render_all on a synthetic 505-point circle run (80 000 samples).
// SPDX-License-Identifier: MIT
#include "pfr/common/version.hpp"
#include "pfr/report/render.hpp"
#include "pfr/report/synthetic.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>

// Usage: pfr-bench-report [OUT_DIR]   (default: a temporary directory, removed afterwards)
// Prints {"report_s": <seconds>} on stdout: wall time of render_all (figures, PNG, CSV, HTML).
int main(int argc, char **argv) {
    if (pfr::print_version_if_asked(argc, argv, "pfr-bench-report")) {
        return 0;
    }
    namespace fs = std::filesystem;
    if (argc > 2 || (argc == 2 && argv[1][0] == '-')) {
        const bool help =
            argc == 2 && (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help");
        std::fprintf(help ? stdout : stderr,
                     "Usage: pfr-bench-report [OUT_DIR]\n"
                     "Times render_all (every figure, PNG, CSV, index.html) on a synthetic "
                     "505-point circle run of 80 000 samples; prints {\"report_s\": seconds}. "
                     "OUT_DIR keeps the files (default: a temporary directory, removed).\n");
        return help ? 0 : 2;
    }
    try {
        const pfr::run::Trace trace = pfr::report::synthetic_circle_trace(80000, 505);
        pfr::report::Options opt;
        opt.tolerance_in = 0.001;
        opt.summary = {{"path", "synthetic circle (505 points)"},
                       {"samples", std::to_string(trace.samples.size())}};
        bool keep = argc > 1;
        fs::path dir;
        if (keep) {
            dir = argv[1];
        } else {
            std::string tmpl = (fs::temp_directory_path() / "pfr-bench-report-XXXXXX").string();
            if (mkdtemp(tmpl.data()) == nullptr) {
                std::fprintf(stderr, "pfr-bench-report: cannot make a temporary directory\n");
                return 1;
            }
            dir = tmpl;
        }
        const auto t0 = std::chrono::steady_clock::now();
        const auto files = pfr::report::render_all(trace, dir.string(), opt);
        const auto t1 = std::chrono::steady_clock::now();
        const double s = std::chrono::duration<double>(t1 - t0).count();
        if (!keep) {
            fs::remove_all(dir);
        }
        std::printf("{\"report_s\": %.4f}\n", s);
        std::fprintf(stderr, "pfr-bench-report: %zu files in %s%s\n", files.size(),
                     dir.string().c_str(), keep ? "" : " (removed)");
        return 0;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "pfr-bench-report: %s\n", e.what());
        return 1;
    }
}
