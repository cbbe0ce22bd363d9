// The pfr CLI's command registry: each cmd_*.cpp registers one subcommand at static-init time.
// SPDX-License-Identifier: MIT
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <stdexcept>
#include <string>

namespace pfr::cli {

// Exit codes shared by every command: 1 an error or a run that did not complete, 2 bad input
// (file, option, data), 3 `pfr run --check` of a completed run whose verdict is fail.
enum Exit : int { kOk = 0, kFailed = 1, kBadInput = 2, kCheckFailed = 3, kInterrupted = 130 };

// Thrown by a command for bad input (file, option, data): message on stderr, exit status 2.
struct BadInput : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// A setup function adds one subcommand to `app` and returns the action to run when it is chosen.
using Action = std::function<int()>;
using Setup = std::function<Action(CLI::App &app)>;

// Registers a subcommand; returns true so it can initialise a static.
bool add_command(const std::string &name, Setup setup);

} // namespace pfr::cli
