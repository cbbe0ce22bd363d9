// index.html opens with the verdict, then the headline figures, the summary, the raw files and the
// figures; the distance to the desired path starts at the start; the report's file names.
// SPDX-License-Identifier: MIT
#include "pfr/report/figures.hpp"
#include "pfr/report/render.hpp"
#include "pfr/report/synthetic.hpp"
#include "report_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

using namespace pfr::report;
namespace fs = std::filesystem;
using pfr::run::Trace;

namespace {

Options page(const std::string &verdict) {
    Options o;
    o.verdict = verdict;
    o.verdict_reasons = {"path error on Y reaches 0.712 mil > 0.5 <mil> & more"};
    o.verdict_warnings = {"between advances 4.36 mil"};
    o.headline = {{"peak path error at advances (X, Y, Z)", "0.516, 0.712, 0.393 mil"}};
    o.summary = {{"mode", "sil"}};
    o.files = {{"run.lcmlog: the LCM event log", "../run.lcmlog"}};
    o.links = {{"another run", "other/index.html"}};
    return o;
}

size_t at(const std::string &html, const std::string &what) {
    const size_t p = html.find(what);
    EXPECT_NE(p, std::string::npos) << what;
    return p;
}

TEST(ReportIndex, OpensWithTheVerdictThenHeadlineSummaryFilesAndFigures) {
    const Trace t = synthetic_circle_trace(200, 20);
    const std::string html = index_html(t, page("fail"));
    const size_t verdict = at(html, "<div class=\"result\">FAIL</div>");
    const size_t reason = at(html, "<li>path error on Y reaches 0.712 mil &gt; 0.5 &lt;mil&gt; "
                                   "&amp; more</li>");
    const size_t warning = at(html, "<li>note: between advances 4.36 mil</li>");
    const size_t headline =
        at(html, "<th>peak path error at advances (X, Y, Z)</th><td>0.516, 0.712, 0.393 mil</td>");
    const size_t summary = at(html, "<th>mode</th><td>sil</td>");
    const size_t files = at(html, "<a href=\"../run.lcmlog\">run.lcmlog: the LCM event log</a>");
    const size_t see_also = at(html, "<a href=\"other/index.html\">another run</a>");
    const size_t figures = at(html, "<h2>Figures</h2>");
    EXPECT_LT(at(html, "<h1>"), verdict);
    EXPECT_LT(verdict, reason);
    EXPECT_LT(reason, warning);
    EXPECT_LT(warning, headline);
    EXPECT_LT(headline, summary);
    EXPECT_LT(summary, files);
    EXPECT_LT(files, see_also);
    EXPECT_LT(see_also, figures);
    EXPECT_EQ(html.find("PASS"), std::string::npos);

    const std::string pass = index_html(t, page("pass"));
    at(pass, "<div class=\"verdict pass\"");
    at(pass, "<div class=\"result\">PASS</div>");
    EXPECT_EQ(pass.find("FAIL"), std::string::npos);
    // No verdict given (a caller without one): no verdict block at all.
    EXPECT_EQ(index_html(t, page("")).find("class=\"verdict"), std::string::npos);
}

TEST(ReportIndex, TheDistanceToThePathStartsAtTheStart) {
    // GIVEN waypoints (1,0,0), (1,1,0) after the start (0,0,0), and tips on the first move
    Trace t;
    t.waypoints_in = {{1, 0, 0}, {1, 1, 0}};
    for (double x : {0.0, 0.5}) {
        pfr::run::TraceSample s;
        s.tip_in = {x, 0.002, 0};
        t.samples.push_back(s);
    }
    // WHEN the start is unknown THEN the move to the first waypoint seems to stray from the path:
    // (0, 0.002, 0) is 1 in from the segment x = 1, and (0.5, 0.002, 0) 0.5 in
    std::vector<double> d = tip_path_distances(t);
    ASSERT_EQ(d.size(), 2u);
    EXPECT_NEAR(d[0], 1.0, 1e-12);
    EXPECT_NEAR(d[1], 0.5, 1e-12);
    // and with the start known it is 2 mil off it, as drawn
    t.start_in = {0, 0, 0};
    d = tip_path_distances(t);
    ASSERT_EQ(d.size(), 2u);
    EXPECT_NEAR(d[0], 0.002, 1e-12);
    EXPECT_NEAR(d[1], 0.002, 1e-12);
}

TEST(ReportIndex, ReportFileNamesCoverEverythingRenderAllWrites) {
    const std::vector<std::string> names = report_file_names();
    Trace t = synthetic_circle_trace(400, 30);
    t.joint_space_figures = true; // the articulated arm's extra figures too
    test::TempDir dir;
    Options o;
    o.width = 320;
    o.height = 200;
    for (const std::string &f : render_all(t, dir.path().string(), o)) {
        const std::string name = fs::path(f).filename().string();
        EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
    }
    EXPECT_NE(std::find(names.begin(), names.end(), "index.html"), names.end());
}

} // namespace
