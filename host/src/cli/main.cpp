// pfr: the command-line front end; each subcommand lives in its own cmd_*.cpp.
// SPDX-License-Identifier: MIT
#include "command.hpp"

#include <iostream>
#include <map>
#include <memory>
#include "pfr/common/text.hpp"

namespace pfr::cli {
namespace {
std::map<std::string, Setup> &registry() {
    static std::map<std::string, Setup> r;
    return r;
}
} // namespace

bool add_command(const std::string &name, Setup setup) {
    registry().emplace(name, std::move(setup));
    return true;
}
} // namespace pfr::cli

int main(int argc, char **argv) {
    using namespace pfr::cli;
    CLI::App app{"pfr: path-following robot servo toolkit (Goodway 1987, rebuilt)"};
    app.require_subcommand(1);
    std::map<std::string, Action> actions;
    for (auto &[name, setup] : registry()) {
        actions.emplace(name, setup(app));
    }
    app.set_version_flag("--version", "pfr " PFR_VERSION_STRING);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError &e) {
        const int rc = app.exit(e);
        return rc == 0 ? kOk : kBadInput;
    }
    try {
        for (auto *sub : app.get_subcommands()) {
            return actions.at(sub->get_name())();
        }
    } catch (const BadInput &e) {
        std::cerr << "pfr: " << pfr::printable(e.what()) << "\n";
        return kBadInput;
    } catch (const std::exception &e) {
        std::cerr << "pfr: error: " << pfr::printable(e.what()) << "\n";
        return kFailed;
    }
    return kFailed;
}
