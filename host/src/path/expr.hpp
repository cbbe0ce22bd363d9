// muparser expressions compiled once, with messages naming the file, line, key and character.
// SPDX-License-Identifier: MIT
#pragma once

#include "pfr/path/path.hpp"

#include <muParser.h>

#include <string>
#include <utility>
#include <vector>

namespace pfr::path::detail {

// Where an expression came from, for messages.
struct Origin {
    std::string file;
    int line = 0;
    std::string key;
};

using Constants = std::vector<std::pair<std::string, double>>;
using Variables = std::vector<std::pair<std::string, double *>>;

// One expression, parsed and turned into muparser bytecode at construction. Variables are bound by
// address (they must outlive the Expr); evaluating is then a bytecode run, ~20 ns for a term like
// 0.5*cos(t)+0.5 on this machine.
class Expr {
  public:
    // Throws PathError for a syntax error, an unknown variable or function (naming the 1-based
    // character), an assignment, or more than one result.
    Expr(std::string text, const Variables &vars, const Constants &constants, Origin origin);
    Expr(const Expr &) = delete;
    Expr &operator=(const Expr &) = delete;

    double eval() const { return parser_.Eval(); }
    const std::string &text() const { return text_; }
    const Origin &origin() const { return origin_; }

  private:
    std::string text_;
    Origin origin_;
    mu::Parser parser_;
};

// Names a user constant may not take: variables, built-in constants, functions.
bool is_reserved_name(const std::string &name);

// Evaluates a variable-free expression (constants only); throws PathError as Expr does, and for a
// non-finite result.
double eval_constant(const std::string &text, const Constants &constants, const Origin &origin);

// The names of constants `text` uses, as muparser reads them (pi and e aside), sorted; empty for
// an expression muparser cannot read (evaluating it then gives the message).
std::vector<std::string> used_names(const std::string &text);

// "nan", "inf" or "-inf".
std::string nonfinite_name(double v);

} // namespace pfr::path::detail
