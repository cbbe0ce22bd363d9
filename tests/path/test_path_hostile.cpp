// Hostile path files (issue 16, findings 3 and 4): a constant name of 50,000 characters overflowed
// the stack (a recursive std::regex_match); 800 chained constants took 47 s (resolution in passes,
// cubic). Names are now checked by a loop and bounded, constants resolved in linear time, a cycle
// named, and their number bounded.
// SPDX-License-Identifier: MIT
#include "pfr/path/path.hpp"

#include <gtest/gtest.h>

#include <string>

namespace pp = pfr::path;

namespace {

const char *const kLineHome = "[[segment]]\nkind = \"line\"\nto = \"home\"\n";

// The PathError of parsing `text` as file "hostile.toml"; fails the test if there is none.
pp::PathError parse_error(const std::string &text) {
    try {
        (void)pp::parse_spec(text, "hostile.toml");
    } catch (const pp::PathError &e) {
        return e;
    }
    ADD_FAILURE() << "no error";
    return pp::PathError("", 0, "", "");
}

// The PathError of generating the path of `text` (expressions are compiled there).
pp::PathError generate_error(const std::string &text) {
    try {
        (void)pp::generate(pp::parse_spec(text, "hostile.toml"));
    } catch (const pp::PathError &e) {
        return e;
    }
    ADD_FAILURE() << "no error";
    return pp::PathError("", 0, "", "");
}

double constant(const pp::PathSpec &s, const std::string &name) {
    for (const auto &[n, v] : s.constants) {
        if (n == name) {
            return v;
        }
    }
    ADD_FAILURE() << "no constant " << name;
    return 0.0;
}

// c0 = "c1+1" ... c{n-1} = "c{n}+1", c{n} = 0.5, in file order c0 first (the order the old
// resolution in passes needed n passes over n constants for).
std::string chain(std::size_t n) {
    std::string t = "[constants]\n";
    for (std::size_t i = 0; i < n; ++i) {
        t += "c" + std::to_string(i) + " = \"c" + std::to_string(i + 1) + "+1\"\n";
    }
    t += "c" + std::to_string(n) + " = 0.5\n";
    return t + "[[segment]]\nkind = \"line\"\nto = [\"c0/10000\", 0, 0]\n";
}

} // namespace

TEST(PathHostile, LongConstantNameIsAnErrorNotACrash) {
    const std::string name(50000, 'a');
    const pp::PathError e = parse_error("[constants]\n" + name + " = 1\n" + kLineHome);
    EXPECT_EQ(e.file(), "hostile.toml");
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.key().rfind("constants.aaaa", 0), 0u) << e.key();
    EXPECT_LT(e.key().size(), 40u) << "the key quotes the name in full";
    EXPECT_NE(e.message().find("at most 64 characters, not 50000"), std::string::npos)
        << e.message();
}

TEST(PathHostile, ConstantNameLengthLimitIsExact) {
    const std::string ok(pp::kMaxConstantNameLength, 'b');
    const pp::PathSpec s = pp::parse_spec("[constants]\n" + ok + " = 2\n" + kLineHome, "ok.toml");
    EXPECT_EQ(constant(s, ok), 2.0);
    const pp::PathError e =
        parse_error("[constants]\n" + ok + "b = 2\n" + kLineHome); // one character more
    EXPECT_NE(e.message().find("not 65"), std::string::npos) << e.message();
}

TEST(PathHostile, ConstantNameMustBeAnIdentifier) {
    for (const char *bad : {"1abc", "a-b", "\"a b\"", "\"\"", "\"é\""}) {
        SCOPED_TRACE(bad);
        const pp::PathError e =
            parse_error(std::string("[constants]\n") + bad + " = 1\n" + kLineHome);
        EXPECT_EQ(e.line(), 2);
        EXPECT_NE(e.message().find("must be an identifier"), std::string::npos) << e.message();
    }
    const pp::PathSpec s =
        pp::parse_spec(std::string("[constants]\n_a9 = 1\nZ_ = \"_a9*3\"\n") + kLineHome, "ok");
    EXPECT_EQ(constant(s, "Z_"), 3.0);
}

// 5000 chained constants: before, the passes were cubic (800 took 47 s, 5000 would take hours);
// now each is evaluated once, and the value checks the order.
TEST(PathHostile, FiveThousandChainedConstantsResolve) {
    const pp::PathSpec s = pp::parse_spec(chain(5000), "chain.toml");
    EXPECT_EQ(s.constants.size(), 5001u);
    EXPECT_EQ(constant(s, "c5000"), 0.5);
    EXPECT_EQ(constant(s, "c4999"), 1.5);
    EXPECT_EQ(constant(s, "c0"), 5000.5);
    ASSERT_EQ(s.segments.size(), 1u);
    EXPECT_DOUBLE_EQ(s.segments[0].to.x(), 0.50005);
}

TEST(PathHostile, ConstantsInAnyOrder) {
    const pp::PathSpec s = pp::parse_spec(std::string("[constants]\n"
                                                      "d = \"b + c + a\"\n"
                                                      "b = \"a*2\"\n"
                                                      "c = \"b+1\"\n"
                                                      "a = 3\n"
                                                      "f = \"pi*0 + e*0 + sin(a)*0 + d\"\n") +
                                              kLineHome,
                                          "order.toml");
    EXPECT_EQ(constant(s, "b"), 6.0);
    EXPECT_EQ(constant(s, "c"), 7.0);
    EXPECT_EQ(constant(s, "d"), 16.0);
    EXPECT_EQ(constant(s, "f"), 16.0);
}

TEST(PathHostile, CycleIsNamed) {
    const pp::PathError e = parse_error(std::string("[constants]\n"
                                                    "k = 1\n"
                                                    "a = \"b + k\"\n"
                                                    "b = \"2*c\"\n"
                                                    "c = \"a - 1\"\n") +
                                        kLineHome);
    EXPECT_EQ(e.file(), "hostile.toml");
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.key(), "constants.a");
    EXPECT_NE(e.message().find("refer to one another in a cycle: a -> b -> c -> a"),
              std::string::npos)
        << e.message();

    const pp::PathError self =
        parse_error(std::string("[constants]\nx0 = \"x0 + 1\"\n") + kLineHome);
    EXPECT_NE(self.message().find("cycle: x0 -> x0"), std::string::npos) << self.message();

    // A cycle reached from a constant outside it names the cycle only.
    const pp::PathError tail = parse_error(std::string("[constants]\n"
                                                       "top = \"p\"\n"
                                                       "p = \"q\"\n"
                                                       "q = \"p\"\n") +
                                           kLineHome);
    EXPECT_NE(tail.message().find("cycle: p -> q -> p"), std::string::npos) << tail.message();
    EXPECT_EQ(tail.key(), "constants.p");
}

TEST(PathHostile, UnknownNameInAConstantStillNamed) {
    const pp::PathError e = parse_error(std::string("[constants]\n"
                                                    "a = 1\n"
                                                    "b = \"a + nope\"\n") +
                                        kLineHome);
    EXPECT_EQ(e.key(), "constants.b");
    EXPECT_NE(e.message().find("unknown variable 'nope'"), std::string::npos) << e.message();
}

TEST(PathHostile, NumberOfConstantsIsBounded) {
    std::string t = "[constants]\n";
    for (std::size_t i = 0; i <= pp::kMaxConstants; ++i) {
        t += "n" + std::to_string(i) + " = 1\n";
    }
    const pp::PathError e = parse_error(t + kLineHome);
    EXPECT_EQ(e.file(), "hostile.toml");
    EXPECT_EQ(e.key(), "constants");
    EXPECT_NE(e.message().find("at most 10000 constants, not 10001"), std::string::npos)
        << e.message();
}

// muparser's "found at position N" is replaced by our 1-based character (a loop, no regex).
TEST(PathHostile, MuparserPositionReplaced) {
    const pp::PathError e = parse_error(std::string("[constants]\na = \"1 2\"\n") + kLineHome);
    EXPECT_EQ(e.message(), "Unexpected value \"2\" at character 3 of \"1 2\"");
}

// Many constants and many expressions: each expression defines only the constants it uses.
TEST(PathHostile, ManyConstantsManySegments) {
    std::string t = "[constants]\n";
    for (int i = 0; i < 2000; ++i) {
        t += "v" + std::to_string(i) + " = " + std::to_string(i) + "\n";
    }
    for (int i = 0; i < 200; ++i) {
        t += "[[segment]]\nkind = \"line\"\nto = [\"v" + std::to_string(i) +
             "/1000\", \"v1999/10000\", 0]\n";
    }
    const pp::PathSpec s = pp::parse_spec(t, "many.toml");
    ASSERT_EQ(s.segments.size(), 200u);
    EXPECT_DOUBLE_EQ(s.segments[150].to.x(), 0.15);
    EXPECT_DOUBLE_EQ(s.segments[150].to.y(), 0.1999);
    const pp::Path p = pp::generate(s);
    EXPECT_GT(p.points(), 200u);
}

// Issue 16 finding 9: "Expression too long" quoted the whole expression, up to 1.2 MB in one
// message. A long expression is quoted by an excerpt around the error and its length.
TEST(PathHostile, LongExpressionIsQuotedByAnExcerpt) {
    std::string y;
    for (int i = 0; i < 600000; i++) {
        y += "x+";
    }
    y += "1";
    const pp::PathError e = generate_error("[[segment]]\nkind = \"explicit\"\nx = [0, 1]\ny = \"" +
                                           y + "\"\nz = \"0\"\n");
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(e.key(), "segment[1].y");
    EXPECT_LT(e.message().size(), 200u) << e.message().substr(0, 300);
    EXPECT_NE(e.message().find("(1200001 characters)"), std::string::npos) << e.message();
    // An error far into a long expression: the excerpt is where the error is.
    const std::string deep = y.substr(0, 2000) + "x=1";
    const pp::PathError d = generate_error("[[segment]]\nkind = \"explicit\"\nx = [0, 1]\ny = \"" +
                                           deep + "\"\nz = \"0\"\n");
    EXPECT_NE(d.message().find("at character 2002"), std::string::npos) << d.message();
    EXPECT_NE(d.message().find("of \"...+x+x"), std::string::npos) << d.message();
    EXPECT_NE(d.message().find("+x+x=1\" (2003 characters) (use == to compare)"), std::string::npos)
        << d.message();
}
