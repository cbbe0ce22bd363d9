// libFuzzer target: one path expression (the text of a constant or of a segment's x, y, z), as
// host/src/path/expr.cpp compiles it: Expr with the curve variables and 23 constants (past the
// count at which it defines only the constants the text uses), used_names, and its error
// messages (eval_constant is Expr without variables: fuzz_path reaches it through [constants]).
// Differential check: Expr must accept exactly what a plain muparser with every constant defined
// accepts (its own '=' rule and one-result rule aside) and evaluate to the same bits; a PathError's
// character position must lie in the text (1..size+1, 0: none). SPDX-License-Identifier: MIT
#include "expr.hpp"

#include <muParser.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

using pfr::path::PathError;
using pfr::path::detail::Constants;
using pfr::path::detail::Expr;
using pfr::path::detail::Origin;
using pfr::path::detail::Variables;

[[noreturn]] void finding(const char *what, const std::string &text) {
    std::fprintf(stderr, "fuzz_expr: %s (expression of %zu bytes)\n", what, text.size());
    std::abort();
}

const Constants &constants() {
    static const Constants c = [] {
        Constants v = {{"a", 1.5}, {"b", -2.0}, {"r", 0.25}};
        for (int i = 0; i < 20; ++i) {
            v.emplace_back("k" + std::to_string(i), 0.125 * i);
        }
        return v;
    }();
    return c;
}

void check_position(const PathError &e, const std::string &text) {
    if (e.position() < 0 || static_cast<std::size_t>(e.position()) > text.size() + 1) {
        finding("error position outside the text", text);
    }
}

bool same(double u, double v) {
    return (std::isnan(u) && std::isnan(v)) || std::memcmp(&u, &v, sizeof u) == 0;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const std::string text(reinterpret_cast<const char *>(data), size);
    double x = 0.25, y = 0.5, z = 0.75, t = 1.0;
    const Variables vars = {{"x", &x}, {"y", &y}, {"z", &z}, {"t", &t}};
    const Origin origin{"fuzz.toml", 1, "segment[1].x"};

    (void)pfr::path::detail::used_names(text);
    bool ok = false;
    double got[2] = {0.0, 0.0};
    bool assignment = false, results = false;
    try {
        const Expr e(text, vars, constants(), origin);
        got[0] = e.eval();
        x = -3.0;
        t = 1e6;
        got[1] = e.eval();
        ok = true;
    } catch (const PathError &e) {
        check_position(e, text);
        assignment = e.message().rfind("assignment '='", 0) == 0;
        results = e.message().rfind("expected one value", 0) == 0;
    }

    // The reference: muparser as documented, every constant defined (one parser for all inputs:
    // constructing one costs more than most expressions do).
    static double rx = 0.0, ry = 0.0, rz = 0.0, rt = 0.0;
    static mu::Parser *ref = [] {
        auto *p = new mu::Parser;
        p->DefineConst("pi", 3.14159265358979323846);
        p->DefineConst("e", 2.71828182845904523536);
        for (const auto &[name, value] : constants()) {
            p->DefineConst(name, value);
        }
        p->DefineVar("x", &rx);
        p->DefineVar("y", &ry);
        p->DefineVar("z", &rz);
        p->DefineVar("t", &rt);
        return p;
    }();
    bool ref_ok = false;
    double want[2] = {0.0, 0.0};
    try {
        rx = 0.25;
        ry = 0.5;
        rz = 0.75;
        rt = 1.0;
        ref->SetExpr(text);
        want[0] = ref->Eval();
        if (ref->GetNumResults() != 1) {
            return 0; // Expr refuses several results; muparser gives them
        }
        rx = -3.0;
        rt = 1e6;
        want[1] = ref->Eval();
        ref_ok = true;
    } catch (const mu::ParserError &) {
    }
    if (assignment || results) {
        return 0;
    }
    if (ok != ref_ok) {
        finding(ok ? "Expr accepts what muparser refuses" : "Expr refuses what muparser accepts",
                text);
    }
    if (ok && (!same(got[0], want[0]) || !same(got[1], want[1]))) {
        finding("Expr and muparser evaluate differently", text);
    }
    return 0;
}
