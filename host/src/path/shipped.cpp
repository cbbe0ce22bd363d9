// Finding path files: shipped paths by name (PFR_PATHS_DIR), files by path; load = parse +
// generate. SPDX-License-Identifier: MIT
#include "pfr/path/path.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#ifndef PFR_PATHS_DIR
#define PFR_PATHS_DIR "paths"
#endif

namespace pfr::path {
namespace fs = std::filesystem;

namespace {
// Table 7.1 order (PATH2 .. PATH7).
const char *const kThesisPaths[] = {"linear-1", "linear-2", "circle",  "helix-1",
                                    "helix-2",  "linear-3", "sinusoid"};

std::string read_text(const std::string &file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) {
        throw PathError(file, 0, "", "cannot open the path file");
    }
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) {
        throw PathError(file, 0, "", "cannot read the path file");
    }
    return ss.str();
}

std::vector<std::string> shipped_names() {
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto &entry : fs::directory_iterator(paths_dir(), ec)) {
        if (entry.is_regular_file() && entry.path().extension() == ".toml") {
            names.push_back(entry.path().stem().string());
        }
    }
    auto rank = [](const std::string &n) {
        const auto *b = std::begin(kThesisPaths);
        const auto *e = std::end(kThesisPaths);
        return static_cast<std::size_t>(std::find(b, e, n) - b);
    };
    std::sort(names.begin(), names.end(), [&](const std::string &a, const std::string &b) {
        return rank(a) != rank(b) ? rank(a) < rank(b) : a < b;
    });
    return names;
}
} // namespace

std::string paths_dir() {
    const char *env = std::getenv("PFR_PATHS_DIR");
    if (env != nullptr && *env != '\0') {
        return env;
    }
    return PFR_PATHS_DIR;
}

std::string resolve(const std::string &name_or_file) {
    if (name_or_file.empty()) {
        throw PathError("", 0, "", "no path given: name a shipped path or a path file");
    }
    std::error_code ec;
    const fs::path p(name_or_file);
    if (fs::is_regular_file(p, ec)) {
        return name_or_file;
    }
    const bool looks_like_file = name_or_file.find('/') != std::string::npos ||
                                 p.extension() == ".toml" || fs::exists(p, ec);
    if (looks_like_file) {
        throw PathError(name_or_file, 0, "",
                        fs::exists(p, ec) ? "not a regular file" : "no such path file");
    }
    const fs::path shipped = fs::path(paths_dir()) / (name_or_file + ".toml");
    if (fs::is_regular_file(shipped, ec)) {
        return shipped.string();
    }
    std::string known;
    for (const auto &n : shipped_names()) {
        known += (known.empty() ? "" : ", ") + n;
    }
    throw PathError("", 0, "",
                    "unknown path '" + name_or_file + "': not a file and not a shipped path (" +
                        (known.empty() ? "none found in " + paths_dir() : known) + ")");
}

PathSpec load_spec(const std::string &name_or_file) {
    const std::string file = resolve(name_or_file);
    return parse_spec(read_text(file), file);
}

Path load(const std::string &name_or_file) {
    return generate(load_spec(name_or_file));
}

std::vector<ShippedPath> list_shipped() {
    std::vector<ShippedPath> out;
    for (const auto &name : shipped_names()) {
        const std::string file = (fs::path(paths_dir()) / (name + ".toml")).string();
        ShippedPath sp{name, "", file};
        try {
            const toml::table t = toml::parse(read_text(file), file);
            sp.description = t["description"].value_or(std::string{});
        } catch (const std::exception &) {
            sp.description = "(unreadable path file)";
        }
        out.push_back(std::move(sp));
    }
    return out;
}

} // namespace pfr::path
