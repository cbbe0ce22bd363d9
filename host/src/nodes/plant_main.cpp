// pfr-plant: the plant simulator node, master of simulated time, in lock-step with pfr-mcu over
// LCM. SPDX-License-Identifier: MIT
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sys/stat.h>

#include "pfr/run/args.hpp"
#include "pfr/run/process.hpp"
#include "pfr/run/eventlog.hpp"
#include "pfr/run/outputs.hpp"
#include "pfr/common/text.hpp"

int main(int argc, char **argv) {
    pfr::run::RunArgs a;
    bool progress = false;
    CLI::App app{"pfr-plant: the cartesian plant node. Streams the path's waypoints to pfr-mcu, "
                 "publishes the sensor state for each tick and waits for its drive command "
                 "(lock-step), logs every message to OUT/run.lcmlog and its result to "
                 "OUT/plant.json."};
    app.footer("Exit status: 0 the run completed; 1 it did not (OUT/plant.json says why) or an "
               "error; 2 bad input; 130 interrupted (SIGINT, SIGTERM: log closed, plant.json "
               "written).");
    pfr::run::add_run_options(&app, a);
    pfr::run::add_hil_options(&app, a);
    app.add_flag("--progress", progress, "a progress line on stderr every second");
    bool no_publish = false;
    app.add_flag("--no-publish-truth", no_publish,
                 "do not publish PFR_RUN_INFO and PFR_TRUTH on the bus (they are always in "
                 "OUT/run.lcmlog); by default they are, so an lcm-logger recording is a whole "
                 "pfr log");
    app.set_version_flag("--version", "pfr-plant " PFR_VERSION_STRING);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError &e) {
        return app.exit(e) == 0 ? 0 : 2;
    }
    pfr::run::RunSpec spec;
    pfr::run::HilOptions hil;
    try {
        spec = pfr::run::make_spec(a);
        spec.options.keep_trace = false; // pfr run makes the outputs from the log
        hil = pfr::run::make_hil_options(a);
        pfr::run::prepare_output_dir(a.out);
    } catch (const std::exception &e) {
        std::cerr << "pfr-plant: " << pfr::printable(e.what()) << "\n";
        return 2;
    }
    hil.progress = progress;
    pfr::run::install_stop_handlers(false); // Ctrl-C: stop between ticks, log closed, plant.json
    try {
        pfr::run::EventLogWriter log(a.out + "/run.lcmlog");
        pfr::run::Session session(spec, hil.retransmit_s);
        pfr::run_info_t ri = pfr::run::log_run(session, log, a, a.log_mode);
        if (!no_publish) {
            // The bus carries every truth: a recording of it is a full log, whatever this
            // plant's own file keeps (without them, a recording replays like a commands log).
            ri = pfr::run::as_full_log(ri);
        }
        hil.run_info.resize(static_cast<size_t>(ri.getEncodedSize()));
        ri.encode(hil.run_info.data(), 0, static_cast<int>(hil.run_info.size()));
        hil.publish_truth = !no_publish;
        pfr::run::HilStats stats;
        const auto r = pfr::run::run_hil_plant(session, hil, &stats);
        log.close();
        nlohmann::json j = {{"outcome", pfr::run::to_string(r.outcome)},
                            {"message", r.message},
                            {"ticks", r.ticks},
                            {"completion_time_s", r.completion_time_s},
                            {"command_hash", pfr::run::hash_hex(r.command_hash)},
                            {"wall_time_s", r.wall_time_s},
                            {"rerequests", stats.rerequests},
                            {"missed_deadlines", stats.missed_deadlines},
                            {"dropped", stats.dropped},
                            {"duplicated", stats.duplicated},
                            {"rejected", stats.rejected},
                            {"stale_commands", session.stale_commands()},
                            {"chunk_retransmits", session.streamer().retransmits()}};
        pfr::run::write_file_atomic(a.out + "/plant.json", j.dump(2) + "\n");
        if (r.outcome == pfr::run::Outcome::kInterrupted) {
            std::cerr << "pfr-plant: " << r.message << ": log closed, " << r.ticks << " ticks\n";
            return 130;
        }
        if (r.outcome != pfr::run::Outcome::kDone) {
            std::cerr << "pfr-plant: run failed (" << pfr::run::to_string(r.outcome)
                      << "): " << r.message << "\n";
            return 1;
        }
    } catch (const std::exception &e) {
        std::cerr << "pfr-plant: " << pfr::printable(e.what()) << "\n";
        return 1;
    }
    return 0;
}
