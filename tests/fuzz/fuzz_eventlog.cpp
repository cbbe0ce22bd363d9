// libFuzzer target: a run log's bytes, as `pfr report LOG` reads them (run::read_log: the LCM
// event framing, the run-info record and its options JSON, commands, truths and statuses). The
// bytes are written to a file (read_log takes a path) named run.lcmlog; when that is refused as
// truncated, the same bytes are read again as run.lcmlog.part, the name of a killed run's log,
// which is read up to its last whole event. Bad input must end in LogError; anything else
// escaping, a crash, a sanitizer report, a leak, an allocation past libFuzzer's -malloc_limit_mb
// or contents that contradict themselves (eventlog.hpp) is a finding.
// SPDX-License-Identifier: MIT
#include "pfr/run/eventlog.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

namespace {

[[noreturn]] void finding(const char *what) {
    std::fprintf(stderr, "fuzz_eventlog: %s\n", what);
    std::abort();
}

// A directory of this process's own for the log files, removed at exit.
struct Scratch {
    std::string dir, log, part;
    Scratch() {
        const char *tmp = std::getenv("TMPDIR");
        std::string tmpl = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") +
                           "/pfr-fuzz-eventlog.XXXXXX";
        if (mkdtemp(tmpl.data()) == nullptr) {
            std::perror("fuzz_eventlog: mkdtemp");
            std::abort();
        }
        dir = tmpl;
        log = dir + "/run.lcmlog";
        part = log + ".part";
    }
    ~Scratch() {
        std::remove(log.c_str());
        std::remove(part.c_str());
        rmdir(dir.c_str());
    }
    Scratch(const Scratch &) = delete;
    Scratch &operator=(const Scratch &) = delete;
};

const Scratch &scratch() {
    static const Scratch s;
    return s;
}

void spit(const std::string &path, const uint8_t *data, size_t size) {
    std::FILE *f = std::fopen(path.c_str(), "wb");
    if (f == nullptr || (size > 0 && std::fwrite(data, 1, size, f) != size) ||
        std::fclose(f) != 0) {
        std::perror("fuzz_eventlog: writing the log");
        std::abort();
    }
}

// What read_log promises of what it returns (eventlog.hpp).
void check(const pfr::run::LogContents &c) {
    const auto nw = static_cast<size_t>(c.info.num_waypoints);
    const pfr::run::Trace &t = c.trace;
    if (c.info.num_waypoints < 0 || t.waypoints_in.size() != nw || t.waypoints_q.size() != nw ||
        t.path_in.size() != nw) {
        finding("waypoint tables do not match num_waypoints");
    }
    if (t.samples.size() + c.gap_ticks != c.ticks + c.tail_ticks) {
        finding("ticks + tail ticks != samples + gap ticks");
    }
    if (c.done_order.size() != t.advances.size() || c.done_order.size() > nw) {
        finding("more completions than waypoints");
    }
    for (const pfr::run::Advance &a : t.advances) {
        if (a.index >= nw) {
            finding("an advance past the waypoints");
        }
    }
    uint64_t prev = 0;
    for (size_t i = 0; i < t.samples.size(); ++i) {
        if (i > 0 && t.samples[i].tick <= prev) {
            finding("samples out of tick order");
        }
        prev = t.samples[i].tick;
    }
    if (c.events == 0 || (c.skipped_events > 0) == c.first_skipped.empty()) {
        finding("event counts");
    }
}

bool read(const std::string &path, bool *truncated) {
    try {
        check(pfr::run::read_log(path));
        return true;
    } catch (const pfr::run::LogError &e) {
        *truncated = std::string(e.what()).find(": truncated at event ") != std::string::npos;
        return false;
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const Scratch &s = scratch();
    spit(s.log, data, size);
    bool truncated = false;
    if (!read(s.log, &truncated) && truncated) {
        if (std::rename(s.log.c_str(), s.part.c_str()) != 0) {
            std::perror("fuzz_eventlog: rename");
            std::abort();
        }
        (void)read(s.part, &truncated);
        std::remove(s.part.c_str());
    }
    return 0;
}
