// muparser wrapper: compile once, translate muparser's errors into PathError with positions.
// SPDX-License-Identifier: MIT
#include "expr.hpp"

#include <cctype>
#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_set>
#include "pfr/common/text.hpp"

namespace pfr::path::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kE = 2.71828182845904523536;

bool is_ident_start(char c) {
    return std::isalpha(static_cast<unsigned char>(c)) || c == '_';
}

// Index of a lone '=' (muparser's assignment operator), or npos.
std::size_t find_assignment(const std::string &s) {
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] != '=') {
            continue;
        }
        const char prev = i > 0 ? s[i - 1] : ' ';
        const char next = i + 1 < s.size() ? s[i + 1] : ' ';
        if (prev == '=' || prev == '<' || prev == '>' || prev == '!' || next == '=') {
            continue;
        }
        return i;
    }
    return std::string::npos;
}

std::string var_list(const Variables &vars) {
    if (vars.empty()) {
        return "none: only constants";
    }
    std::string s;
    for (const auto &v : vars) {
        s += (s.empty() ? "" : ", ") + v.first;
    }
    return s;
}

// The identifiers `text` uses that are not variables or built-ins, as muparser reads them (its
// used-variables query, undefined names allowed); throws mu::ParserError for a syntax error.
std::unordered_set<std::string> undefined_names(const std::string &text, const Variables &vars) {
    mu::Parser p;
    p.DefineConst("pi", kPi);
    p.DefineConst("e", kE);
    for (const auto &[name, addr] : vars) {
        p.DefineVar(name, addr);
    }
    p.SetExpr(text);
    std::unordered_set<std::string> names;
    for (const auto &used : p.GetUsedVar()) {
        // Not a structured binding: C++17 lambdas cannot capture one (clang refuses it).
        const std::string &name = used.first;
        if (std::none_of(vars.begin(), vars.end(),
                         [&](const auto &v) { return v.first == name; })) {
            names.insert(name);
        }
    }
    return names;
}

// Defines pi, e, the variables and the constants. With many constants only those the text uses
// are defined: defining one costs a map insert, so all of them in every expression of a file of
// thousands would cost their product.
void configure(mu::Parser &p, const std::string &text, const Variables &vars,
               const Constants &constants) {
    p.DefineConst("pi", kPi);
    p.DefineConst("e", kE);
    constexpr std::size_t kDefineAll = 16;
    bool all = constants.size() <= kDefineAll;
    std::unordered_set<std::string> used;
    if (!all) {
        try {
            used = undefined_names(text, vars);
        } catch (const mu::ParserError &) {
            all = true; // a syntax error: defined as before, so the message is the same
        }
    }
    for (const auto &[name, value] : constants) {
        if (all || used.count(name) != 0) {
            p.DefineConst(name, value);
        }
    }
    for (const auto &[name, addr] : vars) {
        p.DefineVar(name, addr);
    }
}

// muparser's message without its 0-based "[found] at [expression] position N[.]" (we give a
// 1-based character). A plain scan, no std::regex: the message holds the user's token.
std::string strip_position(const std::string &msg) {
    auto space = [&msg](std::size_t i) {
        return std::isspace(static_cast<unsigned char>(msg[i])) != 0;
    };
    auto back_spaces = [&](std::size_t i) {
        while (i > 0 && space(i - 1)) {
            --i;
        }
        return i;
    };
    auto ends_with = [&msg](std::size_t end, const std::string &word) {
        return end >= word.size() && msg.compare(end - word.size(), word.size(), word) == 0;
    };
    const std::string kPosition = "position";
    std::string out;
    std::size_t copied = 0; // msg[0, copied) is in out (or dropped)
    for (std::size_t p = msg.find(kPosition); p != std::string::npos;
         p = msg.find(kPosition, p + 1)) {
        // After "position": \s+ \d+ \.?
        std::size_t e = p + kPosition.size();
        const std::size_t s0 = e;
        while (e < msg.size() && space(e)) {
            ++e;
        }
        const std::size_t d0 = e;
        while (e < msg.size() && std::isdigit(static_cast<unsigned char>(msg[e]))) {
            ++e;
        }
        if (d0 == s0 || e == d0) {
            continue;
        }
        if (e < msg.size() && msg[e] == '.') {
            ++e;
        }
        // Before it: \s* (found\s+)? at \s+ (expression\s+)?
        std::size_t i = back_spaces(p);
        if (i == p) {
            continue;
        }
        if (ends_with(i, "expression")) {
            const std::size_t j = back_spaces(i - 10);
            if (j == i - 10) {
                continue;
            }
            i = j;
        }
        if (!ends_with(i, "at")) {
            continue;
        }
        i -= 2;
        const std::size_t f = back_spaces(i);
        if (f < i && ends_with(f, "found")) {
            i = f - 5;
        }
        i = back_spaces(i);
        if (i < copied) {
            continue; // overlaps the previous match
        }
        out.append(msg, copied, i - copied);
        copied = e;
        p = e - 1;
    }
    out.append(msg, copied, std::string::npos);
    return out;
}

[[noreturn]] void rethrow(const mu::ParserError &err, const std::string &text,
                          const Variables &vars, const Origin &o) {
    const std::string tok = err.GetToken();
    const int pos0 = err.GetPos();
    // muparser's position is 0-based and may point just past the end (a missing parenthesis).
    const int len = static_cast<int>(text.size());
    const int pos = pos0 < 0 ? 0 : std::min(pos0, len) + 1;
    std::string what;
    switch (err.GetCode()) {
    case mu::ecUNASSIGNABLE_TOKEN: {
        if (!tok.empty() && is_ident_start(tok[0])) {
            std::size_t after = static_cast<std::size_t>(pos0 < 0 ? 0 : pos0) + tok.size();
            while (after < text.size() && text[after] == ' ') {
                ++after;
            }
            if (after < text.size() && text[after] == '(') {
                what = "unknown function '" + tok + "'";
            } else {
                what = "unknown variable '" + tok + "' (variables here: " + var_list(vars) + ")";
            }
        } else {
            what = "unexpected '" + tok + "'";
        }
        break;
    }
    case mu::ecEMPTY_EXPRESSION:
        what = "expression is empty";
        break;
    case mu::ecMISSING_PARENS:
        what = "missing parenthesis";
        break;
    case mu::ecUNEXPECTED_EOF:
        what = "unexpected end of expression";
        break;
    case mu::ecUNEXPECTED_PARENS:
        what = "unexpected parenthesis";
        break;
    case mu::ecUNEXPECTED_ARG_SEP:
        what = "unexpected ','";
        break;
    case mu::ecTOO_MANY_PARAMS:
        what = "too many arguments for '" + tok + "'";
        break;
    case mu::ecTOO_FEW_PARAMS:
        what = "too few arguments for '" + tok + "'";
        break;
    default: {
        // muparser's own text, minus its 0-based "at position N" (we give a 1-based character).
        what = strip_position(err.GetMsg());
        while (!what.empty() && (what.back() == '.' || what.back() == ' ')) {
            what.pop_back();
        }
        break;
    }
    }
    std::string msg = what;
    if (pos > 0) {
        msg += " at character " + std::to_string(pos);
    }
    msg += " of " + quoted_excerpt(text, pos > 0 ? static_cast<std::size_t>(pos) : 0);
    throw PathError(o.file, o.line, o.key, msg, pos);
}

} // namespace

std::string nonfinite_name(double v) {
    if (std::isnan(v)) {
        return "nan";
    }
    return v > 0 ? "inf" : "-inf";
}

bool is_reserved_name(const std::string &name) {
    static const char *const reserved[] = {"x", "y", "z", "t", "pi", "e", "_pi", "_e"};
    for (const char *r : reserved) {
        if (name == r) {
            return true;
        }
    }
    static const mu::Parser p; // its built-in functions
    return p.GetFunDef().count(name) != 0;
}

Expr::Expr(std::string text, const Variables &vars, const Constants &constants, Origin origin)
    : text_(std::move(text)), origin_(std::move(origin)) {
    const std::size_t eq = find_assignment(text_);
    if (eq != std::string::npos) {
        throw PathError(origin_.file, origin_.line, origin_.key,
                        "assignment '=' is not allowed at character " + std::to_string(eq + 1) +
                            " of " + quoted_excerpt(text_, eq + 1) + " (use == to compare)",
                        static_cast<int>(eq + 1));
    }
    try {
        configure(parser_, text_, vars, constants);
        parser_.SetExpr(text_);
        (void)parser_.Eval(); // parses and builds the bytecode; the value is irrelevant here
    } catch (const mu::ParserError &err) {
        rethrow(err, text_, vars, origin_);
    }
    if (parser_.GetNumResults() != 1) {
        throw PathError(origin_.file, origin_.line, origin_.key,
                        "expected one value, got " + std::to_string(parser_.GetNumResults()) +
                            " (comma-separated) in " + quoted_excerpt(text_));
    }
}

double eval_constant(const std::string &text, const Constants &constants, const Origin &origin) {
    const Expr e(text, {}, constants, origin);
    const double v = e.eval();
    if (!std::isfinite(v)) {
        throw PathError(origin.file, origin.line, origin.key,
                        "\"" + text + "\" is not finite (" + nonfinite_name(v) + ")");
    }
    return v;
}

std::vector<std::string> used_names(const std::string &text) {
    try {
        const auto names = undefined_names(text, {});
        std::vector<std::string> v(names.begin(), names.end());
        std::sort(v.begin(), v.end());
        return v;
    } catch (const mu::ParserError &) {
        return {}; // evaluating it gives the message
    }
}

} // namespace pfr::path::detail
