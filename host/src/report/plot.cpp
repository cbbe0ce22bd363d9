// The plotting layer: layout, ticks, clipping, anti-aliased lines, markers, legends, CSV export.
// SPDX-License-Identifier: MIT
#include "pfr/report/plot.hpp"

#include "pfr/report/decimate.hpp"

#include <opencv2/imgproc.hpp>
#if PFR_REPORT_FREETYPE
#include <opencv2/freetype.hpp>
#endif

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <mutex>

namespace pfr::report {

cv::Scalar to_bgr(Color c) {
    return cv::Scalar(c.b, c.g, c.r);
}

Color palette(size_t i) {
    using namespace okabe_ito;
    static constexpr std::array<Color, 8> kOrder{blue,           vermillion, bluish_green, orange,
                                                 reddish_purple, sky_blue,   black,        yellow};
    return kOrder[i % kOrder.size()];
}

Color axis_color(size_t axis) {
    return palette(axis % 3);
}

double Mapping::px(double xv) const {
    const double w = std::max(area.width - 1, 1);
    return area.x + (xv - x.lo) / (x.hi - x.lo) * w;
}

double Mapping::py(double yv) const {
    const double h = std::max(area.height - 1, 1);
    return area.y + h - (yv - y.lo) / (y.hi - y.lo) * h;
}

cv::Point Mapping::pixel(double xv, double yv) const {
    return {static_cast<int>(std::lround(px(xv))), static_cast<int>(std::lround(py(yv)))};
}

// ---------------------------------------------------------------------------------------------
// Axes

Series &Axes::plot(std::vector<double> x, std::vector<double> y, const Style &style,
                   std::string label) {
    Series s;
    s.label = std::move(label);
    s.x = std::move(x);
    s.y = std::move(y);
    s.style = style;
    series_.push_back(std::move(s));
    return series_.back();
}

Series &Axes::hline(double y, const Style &style, std::string label) {
    Series &s = plot({0.0, 1.0}, {y, y}, style, std::move(label));
    s.span_x = true;
    return s;
}

void Axes::text(Label label) {
    labels_.push_back(std::move(label));
}

void Axes::set_xlim(double lo, double hi) {
    if (std::isfinite(lo) && std::isfinite(hi)) {
        xlim_ = hi > lo ? Range{lo, hi} : padded_range(lo, hi, 0.0);
        has_xlim_ = true;
    }
}

void Axes::set_ylim(double lo, double hi) {
    if (std::isfinite(lo) && std::isfinite(hi)) {
        ylim_ = hi > lo ? Range{lo, hi} : padded_range(lo, hi, 0.0);
        has_ylim_ = true;
    }
}

// ---------------------------------------------------------------------------------------------
// Fonts

std::string report_font_file(bool bold) {
    static const std::array<std::string, 2> files = [] {
        auto readable = [](const std::string &f) { return !f.empty() && std::ifstream(f).good(); };
        std::array<std::string, 2> out;
        const char *env = std::getenv("PFR_REPORT_FONT");
        if (env != nullptr && *env != '\0') {
            out[0] = readable(env) ? env : std::string(); // as told, or none: no silent fallback
            out[1] = out[0];
            return out;
        }
        for (const char *dir : {"/usr/share/fonts/truetype/dejavu/", "/usr/share/fonts/dejavu/",
                                "/usr/share/fonts/TTF/", "/usr/share/fonts/dejavu-sans-fonts/",
                                "/usr/local/share/fonts/"}) {
            const std::string d(dir);
            if (readable(d + "DejaVuSans.ttf")) {
                out[0] = d + "DejaVuSans.ttf";
                out[1] = readable(d + "DejaVuSans-Bold.ttf") ? d + "DejaVuSans-Bold.ttf" : out[0];
                break;
            }
        }
        return out;
    }();
    return files[bold ? 1 : 0];
}

// ---------------------------------------------------------------------------------------------
// Drawing helpers

namespace {

constexpr int kShift = 4; // sub-pixel bits for OpenCV drawing
constexpr double kOne = 1 << kShift;

// Text is set in DejaVu Sans through OpenCV's freetype module (so +-, mu, subscripts and the
// minus sign render), else in OpenCV's Hershey font. `scale` is Hershey's (cv::putText's
// fontScale); a TrueType face gets the pixel height that gives about the same cap height.
struct Font {
    int face = cv::FONT_HERSHEY_SIMPLEX;
    double scale = 1.0;
    int thick = 2;
    bool bold = false; // titles (Hershey: the heavier DUPLEX face)
};

// Em height in pixels of a TrueType face set at Hershey scale 1: DejaVu's cap height is 0.73 em,
// Hershey simplex's about 22 px at scale 1.
constexpr double kTrueTypePxPerScale = 30.0;

// Sizes for a figure at ui scale s. At 1600 x 1000 the smallest text (the note) is 15 px high and
// every stroke is 2 px: still legible when the PNG is shown at half size.
struct Fonts {
    Font tick, label, title, suptitle, legend, note;
};

Fonts fonts_for(double s) {
    const int t = std::max(1, static_cast<int>(std::lround(2.0 * s)));
    const int simplex = cv::FONT_HERSHEY_SIMPLEX;
    const int duplex = cv::FONT_HERSHEY_DUPLEX;
    return {{simplex, 0.85 * s, t},      {simplex, 0.9 * s, t}, {duplex, 0.95 * s, t, true},
            {duplex, 1.25 * s, t, true}, {simplex, 0.8 * s, t}, {simplex, 0.72 * s, t}};
}

// The TrueType faces of this thread (FreeType's library object must not be shared between the
// threads render_all draws figures on), or null when there is no font file or no freetype.
#if PFR_REPORT_FREETYPE
struct TrueType {
    cv::Ptr<cv::freetype::FreeType2> regular;
    cv::Ptr<cv::freetype::FreeType2> bold;
};

cv::Ptr<cv::freetype::FreeType2> load_face(const std::string &file) {
    if (file.empty()) {
        return {};
    }
    try {
        cv::Ptr<cv::freetype::FreeType2> ft = cv::freetype::createFreeType2();
        ft->loadFontData(file, 0);
        return ft;
    } catch (const cv::Exception &) {
        return {};
    }
}

const TrueType *truetype() {
    thread_local const TrueType faces = [] {
        TrueType t;
        t.regular = load_face(report_font_file(false));
        t.bold = t.regular ? load_face(report_font_file(true)) : nullptr;
        if (!t.bold) {
            t.bold = t.regular;
        }
        return t;
    }();
    if (!faces.regular) {
        static std::once_flag warned;
        std::call_once(warned, [] {
            std::fprintf(stderr,
                         "pfr report: warning: no usable TrueType font (DejaVuSans.ttf; package "
                         "fonts-dejavu-core), figures use OpenCV's Hershey font\n");
        });
        return nullptr;
    }
    return &faces;
}
#endif

int truetype_px(const Font &f) {
    return std::max(6, static_cast<int>(std::lround(f.scale * kTrueTypePxPerScale)));
}

// What the Hershey font can show of s: its ASCII, with the few symbols the figures use spelt out.
std::string hershey_text(const std::string &s) {
    static const std::pair<const char *, const char *> kSubst[] = {
        {"\u00b1", "+/-"}, {"\u00b5", "u"},    {"\u03bc", "u"},  {"\u2212", "-"},
        {"\u00b7", "*"},   {"\u221a", "sqrt"}, {"\u2080", "0"},  {"\u2081", "1"},
        {"\u2082", "2"},   {"\u2083", "3"},    {"\u00b2", "^2"}, {"\u2032", "'"},
        {"\u00bd", "1/2"}, {"\u2013", "-"},    {"\u2014", "-"},  {"\u00b0", " deg"}};
    std::string out;
    for (size_t i = 0; i < s.size();) {
        bool done = false;
        for (const auto &[from, to] : kSubst) {
            const size_t n = std::strlen(from);
            if (s.compare(i, n, from) == 0) {
                out += to;
                i += n;
                done = true;
                break;
            }
        }
        if (done) {
            continue;
        }
        const auto c = static_cast<unsigned char>(s[i]);
        if (c < 0x80) {
            out += s[i];
            ++i;
        } else { // another non-ASCII character: skip its bytes, show '?'
            ++i;
            while (i < s.size() && (static_cast<unsigned char>(s[i]) & 0xC0) == 0x80) {
                ++i;
            }
            out += '?';
        }
    }
    return out;
}

struct TextBox {
    int w = 0;
    int h = 0;    // above the baseline
    int base = 0; // below the baseline
    int total() const { return h + base; }
};

TextBox measure(const Font &f, const std::string &s) {
    if (s.empty()) {
        return {};
    }
    int base = 0;
#if PFR_REPORT_FREETYPE
    if (const TrueType *tt = truetype()) {
        const cv::Size sz =
            (f.bold ? tt->bold : tt->regular)->getTextSize(s, truetype_px(f), -1, &base);
        return {sz.width, sz.height, base};
    }
#endif
    const cv::Size sz = cv::getTextSize(hershey_text(s), f.face, f.scale, f.thick, &base);
    return {sz.width, sz.height, base};
}

// s drawn with its baseline starting at `org`, in colour c (3-channel 8-bit image).
void put_text(cv::Mat &img, const std::string &s, cv::Point org, const Font &f, cv::Scalar c) {
#if PFR_REPORT_FREETYPE
    if (const TrueType *tt = truetype()) {
        (f.bold ? tt->bold : tt->regular)
            ->putText(img, s, org, truetype_px(f), c, -1, cv::LINE_AA, true);
        return;
    }
#endif
    cv::putText(img, hershey_text(s), org, f.face, f.scale, c, f.thick, cv::LINE_AA);
}

// Text with its anchor at p; VAlign::bottom puts the lowest descender on p.y.
void draw_text(cv::Mat &img, const std::string &s, cv::Point2d p, const Font &f, Color c, HAlign h,
               VAlign v) {
    if (s.empty()) {
        return;
    }
    const TextBox b = measure(f, s);
    double x = p.x;
    if (h == HAlign::center) {
        x -= b.w / 2.0;
    } else if (h == HAlign::right) {
        x -= b.w;
    }
    double y = p.y; // baseline
    if (v == VAlign::top) {
        y += b.h;
    } else if (v == VAlign::middle) {
        y += b.h / 2.0;
    } else {
        y -= b.base;
    }
    put_text(img, s, cv::Point(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y))),
             f, to_bgr(c));
}

// dst = dst + (c - dst) * mask / 255, mask placed with its top-left at tl (clipped to dst).
void blend_mask(cv::Mat &dst, const cv::Mat &mask, cv::Point tl, Color c) {
    const cv::Rect r = cv::Rect(tl, mask.size()) & cv::Rect(0, 0, dst.cols, dst.rows);
    const int cc[3] = {c.b, c.g, c.r};
    for (int y = r.y; y < r.y + r.height; ++y) {
        const uint8_t *m = mask.ptr<uint8_t>(y - tl.y);
        cv::Vec3b *d = dst.ptr<cv::Vec3b>(y);
        for (int x = r.x; x < r.x + r.width; ++x) {
            const int a = m[x - tl.x];
            if (a == 0) {
                continue;
            }
            for (int k = 0; k < 3; ++k) {
                d[x][k] = static_cast<uint8_t>((d[x][k] * (255 - a) + cc[k] * a + 127) / 255);
            }
        }
    }
}

// Text rotated 90 degrees counter-clockwise (reads bottom to top), centred on p.
void draw_text_vertical(cv::Mat &img, const std::string &s, cv::Point2d p, const Font &f, Color c) {
    if (s.empty()) {
        return;
    }
    const TextBox b = measure(f, s);
    const int pad = 2;
    // White on black in three channels (what the freetype module draws into), then one of them.
    cv::Mat text(b.total() + 2 * pad, b.w + 2 * pad, CV_8UC3, cv::Scalar(0, 0, 0));
    put_text(text, s, cv::Point(pad, pad + b.h), f, cv::Scalar(255, 255, 255));
    cv::Mat mask;
    cv::extractChannel(text, mask, 0);
    cv::Mat rot;
    cv::rotate(mask, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
    const cv::Point tl(static_cast<int>(std::lround(p.x - rot.cols / 2.0)),
                       static_cast<int>(std::lround(p.y - rot.rows / 2.0)));
    blend_mask(img, rot, tl, c);
}

cv::Point fixed(cv::Point2d p) {
    return {static_cast<int>(std::lround(p.x * kOne)), static_cast<int>(std::lround(p.y * kOne))};
}

int line_px(double width, double s) {
    return std::max(1, static_cast<int>(std::lround(width * s)));
}

// Liang-Barsky: clip segment a-b to r; false when nothing is left. Unclipped ends stay bit-exact.
bool clip_segment(cv::Point2d &a, cv::Point2d &b, const cv::Rect2d &r) {
    const double dx = b.x - a.x;
    const double dy = b.y - a.y;
    double t0 = 0.0;
    double t1 = 1.0;
    auto edge = [&](double p, double q) {
        if (p == 0.0) {
            return q >= 0.0;
        }
        const double t = q / p;
        if (p < 0.0) {
            if (t > t1) {
                return false;
            }
            t0 = std::max(t0, t);
        } else {
            if (t < t0) {
                return false;
            }
            t1 = std::min(t1, t);
        }
        return true;
    };
    if (!edge(-dx, a.x - r.x) || !edge(dx, r.x + r.width - a.x) || !edge(-dy, a.y - r.y) ||
        !edge(dy, r.y + r.height - a.y)) {
        return false;
    }
    const cv::Point2d a0 = a;
    if (t1 < 1.0) {
        b = {a0.x + t1 * dx, a0.y + t1 * dy};
    }
    if (t0 > 0.0) {
        a = {a0.x + t0 * dx, a0.y + t0 * dy};
    }
    return true;
}

using Piece = std::vector<cv::Point2d>;

// The visible pieces of a polyline inside r (a single point stays a single-point piece).
std::vector<Piece> clip_polyline(const Piece &pts, const cv::Rect2d &r) {
    std::vector<Piece> out;
    if (pts.size() == 1) {
        if (pts[0].x >= r.x && pts[0].x <= r.x + r.width && pts[0].y >= r.y &&
            pts[0].y <= r.y + r.height) {
            out.push_back(pts);
        }
        return out;
    }
    bool open = false;
    for (size_t i = 1; i < pts.size(); ++i) {
        cv::Point2d a = pts[i - 1];
        cv::Point2d b = pts[i];
        if (!clip_segment(a, b, r)) {
            open = false;
            continue;
        }
        if (!open || out.back().back() != a) {
            out.push_back({a});
        }
        out.back().push_back(b);
        open = b == pts[i];
    }
    return out;
}

// Splits pieces into dashes of `on` pixels separated by `off` pixels (pattern runs on across
// pieces of one polyline).
std::vector<Piece> dash_pieces(const std::vector<Piece> &pieces, double on, double off) {
    std::vector<Piece> out;
    bool pen = true;
    double left = on;
    for (const Piece &pc : pieces) {
        Piece cur;
        if (pen) {
            cur.push_back(pc[0]);
        }
        for (size_t i = 1; i < pc.size(); ++i) {
            const cv::Point2d p = pc[i - 1];
            const cv::Point2d d = pc[i] - p;
            const double len = std::hypot(d.x, d.y);
            double t = 0.0;
            while (len - t > left) {
                t += left;
                const cv::Point2d q = p + d * (t / len);
                if (pen) {
                    cur.push_back(q);
                    out.push_back(std::move(cur));
                    cur.clear();
                } else {
                    cur = {q};
                }
                pen = !pen;
                left = pen ? on : off;
            }
            left -= len - t;
            if (pen) {
                cur.push_back(pc[i]);
            }
        }
        if (pen && cur.size() >= 2) {
            out.push_back(std::move(cur));
        }
    }
    return out;
}

void draw_pieces(cv::Mat &roi, const std::vector<Piece> &pieces, const Style &st, double s) {
    const int th = line_px(st.width, s);
    std::vector<Piece> dashes;
    if (st.dash == Dash::dashed) {
        dashes = dash_pieces(pieces, std::max(10.0, 4.0 * th), std::max(6.0, 2.5 * th));
    } else if (st.dash == Dash::dotted) {
        dashes = dash_pieces(pieces, 0.01, std::max(5.0, 2.2 * th));
    }
    const std::vector<Piece> &use = st.dash == Dash::solid ? pieces : dashes;
    std::vector<std::vector<cv::Point>> lines;
    for (const Piece &p : use) {
        if (p.size() == 1 || (p.size() == 2 && cv::norm(p[1] - p[0]) < 0.05)) {
            cv::circle(roi, fixed(p[0]), static_cast<int>(std::lround(th * kOne / 2.0)),
                       to_bgr(st.color), cv::FILLED, cv::LINE_AA, kShift);
            continue;
        }
        std::vector<cv::Point> q;
        q.reserve(p.size());
        for (const cv::Point2d &v : p) {
            q.push_back(fixed(v));
        }
        lines.push_back(std::move(q));
    }
    if (!lines.empty()) {
        cv::polylines(roi, lines, false, to_bgr(st.color), th, cv::LINE_AA, kShift);
    }
}

void draw_marker(cv::Mat &img, cv::Point2d c, const Style &st, double s) {
    const double r = 0.5 * st.marker_size * s;
    const int th = std::max(1, static_cast<int>(std::lround(2.0 * s)));
    const cv::Scalar col = to_bgr(st.color);
    auto poly = [&](std::initializer_list<cv::Point2d> offs) {
        std::vector<cv::Point> pts;
        for (const cv::Point2d &o : offs) {
            pts.push_back(fixed(c + o * r));
        }
        if (st.marker_filled) {
            cv::fillConvexPoly(img, pts, col, cv::LINE_AA, kShift);
        } else {
            cv::polylines(img, pts, true, col, th, cv::LINE_AA, kShift);
        }
    };
    switch (st.marker) {
    case Marker::none:
        break;
    case Marker::circle:
        cv::circle(img, fixed(c), static_cast<int>(std::lround(r * kOne)), col,
                   st.marker_filled ? cv::FILLED : th, cv::LINE_AA, kShift);
        break;
    case Marker::square:
        poly({{-0.85, -0.85}, {0.85, -0.85}, {0.85, 0.85}, {-0.85, 0.85}});
        break;
    case Marker::diamond:
        poly({{0.0, -1.15}, {1.0, 0.0}, {0.0, 1.15}, {-1.0, 0.0}});
        break;
    case Marker::triangle:
        poly({{0.0, -1.1}, {1.0, 0.7}, {-1.0, 0.7}});
        break;
    case Marker::cross:
        cv::line(img, fixed(c + cv::Point2d(-r, -r)), fixed(c + cv::Point2d(r, r)), col, th,
                 cv::LINE_AA, kShift);
        cv::line(img, fixed(c + cv::Point2d(-r, r)), fixed(c + cv::Point2d(r, -r)), col, th,
                 cv::LINE_AA, kShift);
        break;
    }
}

// Draws a series into the plot area `roi` (whose top-left is m.area.tl()); records the drawn
// indices.
void draw_series(cv::Mat &roi, const Mapping &m, Series &sr, double s) {
    const size_t n = std::min(sr.x.size(), sr.y.size());
    // Reused between calls (per thread): fresh megabyte buffers per series cost page faults.
    thread_local std::vector<double> px;
    thread_local std::vector<double> py;
    px.resize(n);
    py.resize(n);
    for (size_t i = 0; i < n; ++i) {
        px[i] = std::isfinite(sr.x[i]) ? m.px(sr.x[i]) - m.area.x : NAN;
        py[i] = std::isfinite(sr.y[i]) ? m.py(sr.y[i]) - m.area.y : NAN;
    }
    const Style &st = sr.style;
    if (!st.line) {
        sr.drawn = decimate_for_drawing(px, py, Thinning::point_spacing,
                                        std::max(1.0, 0.25 * st.marker_size * s));
    } else if (is_monotone(sr.x)) {
        sr.drawn = decimate_for_drawing(px, py, Thinning::min_max_per_column);
    } else {
        sr.drawn = decimate_for_drawing(px, py, Thinning::line_tolerance, 0.25);
    }
    if (st.line) {
        const double margin = line_px(st.width, s) + 2.0;
        const cv::Rect2d clip(-margin, -margin, roi.cols - 1 + 2 * margin,
                              roi.rows - 1 + 2 * margin);
        for (const auto &run : sr.drawn) {
            Piece pts;
            pts.reserve(run.size());
            for (size_t i : run) {
                pts.emplace_back(px[i], py[i]);
            }
            draw_pieces(roi, clip_polyline(pts, clip), st, s);
        }
    }
    if (st.marker != Marker::none) {
        const double r = st.marker_size * s;
        for (const auto &run : sr.drawn) {
            for (size_t i : run) {
                if (px[i] >= -r && px[i] <= roi.cols + r && py[i] >= -r && py[i] <= roi.rows + r) {
                    draw_marker(roi, {px[i], py[i]}, st, s);
                }
            }
        }
    }
}

// Pixels in r that are neither background nor grid: how much data a legend there would hide.
int busy_pixels(const cv::Mat &img, cv::Rect r) {
    r &= cv::Rect(0, 0, img.cols, img.rows);
    const cv::Vec3b bg(kBackground.b, kBackground.g, kBackground.r);
    const cv::Vec3b grid(kGrid.b, kGrid.g, kGrid.r);
    int n = 0;
    for (int y = r.y; y < r.y + r.height; ++y) {
        const cv::Vec3b *p = img.ptr<cv::Vec3b>(y);
        for (int x = r.x; x < r.x + r.width; ++x) {
            n += (p[x] != bg && p[x] != grid) ? 1 : 0;
        }
    }
    return n;
}

struct LegendBox {
    int w = 0;
    int h = 0;
    int row_h = 0;
    int sample_w = 0;
    std::vector<const Series *> entries;
};

LegendBox measure_legend(const Axes &ax, const Fonts &f, double s) {
    LegendBox b;
    int text_w = 0;
    int text_h = 0;
    double marker = 0.0;
    for (const Series &sr : ax.series()) {
        if (sr.label.empty() || !sr.in_legend) {
            continue;
        }
        b.entries.push_back(&sr);
        const TextBox t = measure(f.legend, sr.label);
        text_w = std::max(text_w, t.w);
        text_h = std::max(text_h, t.total());
        if (sr.style.marker != Marker::none) {
            marker = std::max(marker, sr.style.marker_size * s);
        }
    }
    if (b.entries.empty()) {
        return b;
    }
    const auto S = [s](double v) { return static_cast<int>(std::lround(v * s)); };
    b.sample_w = S(48);
    b.row_h = std::max(text_h, static_cast<int>(std::ceil(marker))) + S(10);
    b.w = S(12) + b.sample_w + S(10) + text_w + S(14);
    b.h = S(8) + static_cast<int>(b.entries.size()) * b.row_h + S(4);
    return b;
}

// One legend entry: a line sample and/or marker from x0, then the label; centred on row yc.
// Returns the x just after the label.
double draw_legend_entry(cv::Mat &img, double x0, double yc, const Style &st,
                         const std::string &label, int sample_w, const Fonts &f, double s) {
    const auto S = [s](double v) { return static_cast<int>(std::lround(v * s)); };
    if (st.line) {
        const std::vector<Piece> sample{Piece{{x0, yc}, {x0 + sample_w, yc}}};
        draw_pieces(img, sample, st, s);
    }
    if (st.marker != Marker::none) {
        draw_marker(img, {x0 + sample_w / 2.0, yc}, st, s);
    }
    const double tx = x0 + sample_w + S(10);
    draw_text(img, label, {tx, yc}, f.legend, kText, HAlign::left, VAlign::middle);
    return tx + measure(f.legend, label).w;
}

void draw_legend(cv::Mat &img, const LegendBox &b, cv::Point tl, const Fonts &f, double s) {
    const auto S = [s](double v) { return static_cast<int>(std::lround(v * s)); };
    const cv::Rect box(tl, cv::Size(b.w, b.h));
    cv::rectangle(img, box, to_bgr(kBackground), cv::FILLED);
    cv::rectangle(img, box, to_bgr(Color{190, 190, 190}), std::max(1, S(1.5)));
    for (size_t i = 0; i < b.entries.size(); ++i) {
        const Series &sr = *b.entries[i];
        const double yc = tl.y + S(8) + (static_cast<double>(i) + 0.5) * b.row_h;
        draw_legend_entry(img, tl.x + S(12), yc, sr.style, sr.label, b.sample_w, f, s);
    }
}

// The data pixels (lines at their width, markers at their size; 8-connected, no anti-aliasing)
// of the panel's series under the mapping m, as a mask of the plot area.
cv::Mat data_mask(const Axes &ax, const Mapping &m, double s) {
    cv::Mat mask(m.area.size(), CV_8UC1, cv::Scalar(0));
    for (const Series &sr : ax.series()) {
        std::vector<double> xs = sr.x;
        if (sr.span_x) {
            xs = {m.x.lo, m.x.hi};
        }
        const size_t n = std::min(xs.size(), sr.y.size());
        std::vector<std::vector<cv::Point>> runs(1);
        for (size_t i = 0; i < n; ++i) {
            const double px = m.px(xs[i]) - m.area.x;
            const double py = m.py(sr.y[i]) - m.area.y;
            // Far outside: not drawn (and no integer overflow).
            if (!std::isfinite(px) || !std::isfinite(py) || std::fabs(px) > 1e6 ||
                std::fabs(py) > 1e6) {
                if (!runs.back().empty()) {
                    runs.emplace_back();
                }
                continue;
            }
            const cv::Point q(static_cast<int>(std::lround(px)), static_cast<int>(std::lround(py)));
            if (runs.back().empty() || runs.back().back() != q) {
                runs.back().push_back(q);
            }
        }
        for (const auto &r : runs) {
            if (r.empty()) {
                continue;
            }
            if (sr.style.line) {
                if (r.size() == 1) {
                    cv::circle(mask, r[0], line_px(sr.style.width, s) / 2, cv::Scalar(255),
                               cv::FILLED, cv::LINE_8);
                } else {
                    cv::polylines(mask, r, false, cv::Scalar(255), line_px(sr.style.width, s),
                                  cv::LINE_8);
                }
            }
            if (sr.style.marker != Marker::none) {
                const int rad =
                    std::max(1, static_cast<int>(std::lround(0.5 * sr.style.marker_size * s)));
                for (const cv::Point &q : r) {
                    cv::circle(mask, q, rad, cv::Scalar(255), cv::FILLED, cv::LINE_8);
                }
            }
        }
    }
    return mask;
}

// The fewest data pixels a legend of box b would cover in any of the four inside corners (margin
// mg from the frame).
int least_corner_coverage(const Axes &ax, const Mapping &m, const LegendBox &b, int mg, double s) {
    const cv::Mat mask = data_mask(ax, m, s);
    const cv::Rect whole(0, 0, mask.cols, mask.rows);
    int best = std::numeric_limits<int>::max();
    for (const cv::Point &c : {cv::Point(mask.cols - mg - b.w, mg), cv::Point(mg, mg),
                               cv::Point(mask.cols - mg - b.w, mask.rows - mg - b.h),
                               cv::Point(mg, mask.rows - mg - b.h)}) {
        const cv::Rect r = cv::Rect(c, cv::Size(b.w, b.h)) & whole;
        best = std::min(best, r.area() > 0 ? cv::countNonZero(mask(r)) : 0);
    }
    return best;
}

struct Finite {
    double lo = INFINITY;
    double hi = -INFINITY;
    bool any() const { return lo <= hi; }
    void add(double v) {
        if (std::isfinite(v)) {
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
    }
};

std::string csv_field(const std::string &s) {
    if (s.find_first_of(",\"\n\r") == std::string::npos) {
        return s;
    }
    std::string q = "\"";
    for (char c : s) {
        q += c;
        if (c == '"') {
            q += '"';
        }
    }
    return q + "\"";
}

void append_number(std::string &out, double v) {
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, res.ptr);
}

} // namespace

bool truetype_text() {
#if PFR_REPORT_FREETYPE
    return truetype() != nullptr;
#else
    return false;
#endif
}

// ---------------------------------------------------------------------------------------------
// Figure

Figure::Figure(int width, int height)
    : width_(std::clamp(width, 200, 10000)), height_(std::clamp(height, 200, 10000)) {}

double Figure::ui_scale() const {
    return std::min(width_ / static_cast<double>(kDefaultWidth),
                    height_ / static_cast<double>(kDefaultHeight));
}

void Figure::set_grid(int rows, int cols) {
    rows_ = std::max(rows, 1);
    cols_ = std::max(cols, 1);
}

void Figure::add_legend_entry(std::string label, const Style &style) {
    legend_.emplace_back(std::move(label), style);
}

Axes &Figure::add_axes(int row, int col) {
    axes_.push_back(std::make_unique<Axes>());
    Axes &a = *axes_.back();
    a.row_ = std::clamp(row, 0, rows_ - 1);
    a.col_ = std::clamp(col, 0, cols_ - 1);
    return a;
}

cv::Mat Figure::render() {
    cv::Mat img;
    render(img);
    return img;
}

void Figure::render(cv::Mat &img) {
    const double s = ui_scale();
    const Fonts f = fonts_for(s);
    const auto S = [s](double v) { return static_cast<int>(std::lround(v * s)); };
    img.create(height_, width_, CV_8UC3); // reuses the buffer when the size matches
    img.setTo(to_bgr(kBackground));

    int top = S(16);
    if (!title_.empty()) {
        draw_text(img, title_, {width_ / 2.0, static_cast<double>(top)}, f.suptitle, kText,
                  HAlign::center, VAlign::top);
        top += measure(f.suptitle, title_).total() + S(18);
    }
    if (!legend_.empty()) {
        // One centred row: sample, label, gap, sample, label, ...
        const int sample_w = S(48);
        const int gap = S(34);
        double total = 0.0;
        int row_h = 0;
        for (const auto &[label, st] : legend_) {
            total += sample_w + S(10) + measure(f.legend, label).w + gap;
            row_h = std::max({row_h, measure(f.legend, label).total(),
                              static_cast<int>(std::ceil(st.marker_size * s))});
        }
        double x = (width_ - (total - gap)) / 2.0;
        const double yc = top + row_h / 2.0;
        for (const auto &[label, st] : legend_) {
            x = draw_legend_entry(img, x, yc, st, label, sample_w, f, s) + gap;
        }
        top += row_h + S(12);
    }
    int bottom = height_ - S(12);
    if (!note_.empty()) {
        draw_text(img, note_, {static_cast<double>(S(20)), static_cast<double>(bottom)}, f.note,
                  kText, HAlign::left, VAlign::bottom);
        bottom -= measure(f.note, note_).total() + S(8);
    }
    const int left = S(14);
    const int right = width_ - S(18);
    const int hgap = S(36);
    const int vgap = S(22);
    const int cell_w = std::max(40, (right - left - (cols_ - 1) * hgap) / cols_);
    const int cell_h = std::max(40, (bottom - top - (rows_ - 1) * vgap) / rows_);

    const int pad = S(8);
    const int tick_len = S(9);
    const int frame_w = std::max(1, S(2));
    const int tick_h = measure(f.tick, "0.9").total();
    const int digit_h = measure(f.tick, "0.9").h; // digits have no descenders

    struct Panel {
        Axes *ax = nullptr;
        cv::Rect cell;
        Range xr, yr;
        bool empty = true;
        int ytick_w = 0;
        int ml = 0, mr = 0, mt = 0, mb = 0;
        LegendBox legend;
        bool legend_outside = false;
    };
    std::vector<Panel> panels;
    for (auto &up : axes_) {
        Panel p;
        p.ax = up.get();
        Axes &ax = *p.ax;
        p.cell = cv::Rect(left + ax.col_ * (cell_w + hgap), top + ax.row_ * (cell_h + vgap), cell_w,
                          cell_h);
        Finite fx;
        Finite fy;
        for (const Series &sr : ax.series_) {
            const size_t n = std::min(sr.x.size(), sr.y.size());
            for (size_t i = 0; i < n; ++i) {
                if (std::isfinite(sr.x[i]) && std::isfinite(sr.y[i])) {
                    if (!sr.span_x) {
                        fx.add(sr.x[i]);
                        p.empty = false;
                    }
                    fy.add(sr.y[i]);
                }
            }
        }
        p.xr = ax.has_xlim_ ? ax.xlim_
                            : (fx.any() ? padded_range(fx.lo, fx.hi, ax.xpad_, ax.x_min_span_)
                                        : padded_range(0.0, 1.0, 0.0, ax.x_min_span_));
        p.yr = ax.has_ylim_ ? ax.ylim_
                            : (fy.any() ? padded_range(fy.lo, fy.hi, ax.ypad_, ax.y_min_span_)
                                        : padded_range(0.0, 1.0, 0.0, ax.y_min_span_));
        // Generous targets; the thinning below drops to coarser steps until labels have room.
        ax.xticks_ = nice_ticks(p.xr, std::clamp(cell_w / S(100), 3, 12));
        ax.yticks_ = nice_ticks(p.yr, std::clamp(cell_h / S(55), 3, 12));
        if (ax.equal_) {
            const double step = std::max(ax.xticks_.step, ax.yticks_.step);
            ax.xticks_ = ticks_with_step(p.xr, step);
            ax.yticks_ = ticks_with_step(p.yr, step);
        }
        for (double v : ax.yticks_.values) {
            p.ytick_w = std::max(p.ytick_w, measure(f.tick, format_tick(v, ax.yticks_)).w);
        }
        int xtick_half = 0;
        if (!ax.xticks_.values.empty()) {
            xtick_half = measure(f.tick, format_tick(ax.xticks_.values.back(), ax.xticks_)).w / 2;
        }
        p.ml = pad;
        if (!ax.ylabel_.empty()) {
            p.ml += measure(f.label, ax.ylabel_).total() + pad;
        }
        if (ax.frame_) {
            p.ml += p.ytick_w + tick_len + pad + frame_w;
        }
        p.mb = pad;
        if (ax.frame_) {
            p.mb += frame_w + tick_len + pad;
            if (ax.x_tick_labels_) {
                p.mb += tick_h;
            }
        }
        if (!ax.xlabel_.empty() && ax.x_tick_labels_) {
            p.mb += pad + measure(f.label, ax.xlabel_).total();
        }
        p.mt = pad + frame_w;
        if (!ax.title_.empty()) {
            p.mt += measure(f.title, ax.title_).total() + pad;
        }
        p.mr = std::max(pad, xtick_half) + frame_w;
        if (ax.legend_ != LegendLoc::none) {
            p.legend = measure_legend(ax, f, s);
            if (ax.legend_ == LegendLoc::outside_right && !p.legend.entries.empty()) {
                p.mr = std::max(p.mr, p.legend.w + S(16) + frame_w);
            }
        }
        panels.push_back(std::move(p));
    }
    // Panels in one column share left/right margins and in one row top/bottom margins, so that
    // stacked panels line up.
    auto share_margins = [&panels] {
        for (Panel &p : panels) {
            for (const Panel &q : panels) {
                if (q.ax->col_ == p.ax->col_) {
                    p.ml = std::max(p.ml, q.ml);
                    p.mr = std::max(p.mr, q.mr);
                }
                if (q.ax->row_ == p.ax->row_) {
                    p.mt = std::max(p.mt, q.mt);
                    p.mb = std::max(p.mb, q.mb);
                }
            }
        }
    };
    share_margins();
    // LegendLoc::best on a panel whose every inside corner would cover data: the legend goes
    // outside on the right (the column's panels shrink alike, so they stay aligned).
    bool moved = false;
    for (Panel &p : panels) {
        const Axes &ax = *p.ax;
        if (ax.legend_ != LegendLoc::best || ax.equal_ || p.legend.entries.empty()) {
            continue;
        }
        const cv::Rect area(p.cell.x + p.ml, p.cell.y + p.mt,
                            std::max(10, p.cell.width - p.ml - p.mr),
                            std::max(10, p.cell.height - p.mt - p.mb));
        const Mapping m{area, p.xr, p.yr};
        if (least_corner_coverage(ax, m, p.legend, S(12), s) > 0) {
            p.legend_outside = true;
            p.mr = std::max(p.mr, p.legend.w + S(16) + frame_w);
            moved = true;
        }
    }
    if (moved) {
        share_margins();
    }

    for (Panel &p : panels) {
        Axes &ax = *p.ax;
        cv::Rect area(p.cell.x + p.ml, p.cell.y + p.mt, std::max(10, p.cell.width - p.ml - p.mr),
                      std::max(10, p.cell.height - p.mt - p.mb));
        if (ax.equal_) {
            const double u =
                std::max(p.xr.span() / (area.width - 1), p.yr.span() / (area.height - 1));
            const int w = std::max(10, static_cast<int>(std::lround(p.xr.span() / u)) + 1);
            const int h = std::max(10, static_cast<int>(std::lround(p.yr.span() / u)) + 1);
            // The frame shrinks; if that leaves room, the legend goes beside it and the pair is
            // centred in the cell.
            const int need = p.legend.w + S(16) + frame_w;
            int x = area.x + (area.width - w) / 2;
            if (ax.legend_ == LegendLoc::best && !p.legend.entries.empty() &&
                area.width - w >= need) {
                x = area.x + (area.width - w - need) / 2;
                p.legend_outside = true;
            }
            area = cv::Rect(x, area.y + (area.height - h) / 2, w, h);
        }
        // A figure too small for its grid: keep what fits, skip a panel that does not.
        area &= cv::Rect(0, 0, width_, height_);
        ax.mapping_ = Mapping{area, p.xr, p.yr};
        ax.legend_rect_ = cv::Rect();
        const Mapping &m = ax.mapping_;
        if (area.width < 2 || area.height < 2) {
            continue;
        }

        // Thin the ticks out until labels have room (x: widest label plus a gap; y: three digit
        // heights).
        for (int i = 0; i < 8 && ax.xticks_.values.size() > 2; ++i) {
            int w = 0;
            for (double v : ax.xticks_.values) {
                w = std::max(w, measure(f.tick, format_tick(v, ax.xticks_)).w);
            }
            const double spacing = ax.xticks_.step / p.xr.span() * (area.width - 1);
            Ticks coarser = ticks_with_step(p.xr, next_nice_step(ax.xticks_.step));
            if (spacing >= w + S(28) || coarser.values.size() < 2) {
                break;
            }
            ax.xticks_ = std::move(coarser);
        }
        for (int i = 0; i < 8 && ax.yticks_.values.size() > 2; ++i) {
            const double spacing = ax.yticks_.step / p.yr.span() * (area.height - 1);
            Ticks coarser = ticks_with_step(p.yr, next_nice_step(ax.yticks_.step));
            if (spacing >= 3.0 * digit_h || coarser.values.size() < 2) {
                break;
            }
            ax.yticks_ = std::move(coarser);
        }
        if (ax.equal_ && ax.xticks_.step != ax.yticks_.step) {
            const double step = std::max(ax.xticks_.step, ax.yticks_.step);
            ax.xticks_ = ticks_with_step(p.xr, step);
            ax.yticks_ = ticks_with_step(p.yr, step);
        }

        const int bottom_px = area.y + area.height; // first row below the plot area
        const int right_px = area.x + area.width;
        if (ax.frame_ && ax.grid_) {
            for (double v : ax.xticks_.values) {
                const int c = m.pixel(v, p.yr.lo).x;
                cv::line(img, {c, area.y}, {c, bottom_px - 1}, to_bgr(kGrid), 1, cv::LINE_8);
            }
            for (double v : ax.yticks_.values) {
                const int r = m.pixel(p.xr.lo, v).y;
                cv::line(img, {area.x, r}, {right_px - 1, r}, to_bgr(kGrid), 1, cv::LINE_8);
            }
        }
        cv::Mat roi = img(area);
        std::vector<Series *> order;
        for (Series &sr : ax.series_) {
            order.push_back(&sr);
        }
        std::stable_sort(order.begin(), order.end(),
                         [](const Series *a, const Series *b) { return a->z_order < b->z_order; });
        for (Series *sr : order) {
            if (sr->span_x) {
                sr->x = {p.xr.lo, p.xr.hi};
            }
            draw_series(roi, m, *sr, s);
        }
        if (ax.frame_) {
            const cv::Scalar fc = to_bgr(kFrame);
            cv::rectangle(
                img,
                cv::Rect(area.x - frame_w, area.y - frame_w, area.width + 2 * frame_w, frame_w), fc,
                cv::FILLED);
            cv::rectangle(img,
                          cv::Rect(area.x - frame_w, bottom_px, area.width + 2 * frame_w, frame_w),
                          fc, cv::FILLED);
            cv::rectangle(img, cv::Rect(area.x - frame_w, area.y, frame_w, area.height), fc,
                          cv::FILLED);
            cv::rectangle(img, cv::Rect(right_px, area.y, frame_w, area.height), fc, cv::FILLED);
            const int tw = frame_w;
            for (double v : ax.xticks_.values) {
                const int c = m.pixel(v, p.yr.lo).x;
                cv::rectangle(img, cv::Rect(c - tw / 2, bottom_px + frame_w, tw, tick_len), fc,
                              cv::FILLED);
                if (ax.x_tick_labels_) {
                    draw_text(img, format_tick(v, ax.xticks_),
                              {static_cast<double>(c),
                               static_cast<double>(bottom_px + frame_w + tick_len + pad)},
                              f.tick, kText, HAlign::center, VAlign::top);
                }
            }
            for (double v : ax.yticks_.values) {
                const int r = m.pixel(p.xr.lo, v).y;
                cv::rectangle(img, cv::Rect(area.x - frame_w - tick_len, r - tw / 2, tick_len, tw),
                              fc, cv::FILLED);
                draw_text(img, format_tick(v, ax.yticks_),
                          {static_cast<double>(area.x - frame_w - tick_len - pad),
                           static_cast<double>(r)},
                          f.tick, kText, HAlign::right, VAlign::middle);
            }
        }
        if (!ax.xlabel_.empty() && ax.x_tick_labels_) {
            int y = bottom_px + pad;
            if (ax.frame_) {
                y += frame_w + tick_len + (ax.x_tick_labels_ ? tick_h + pad : 0);
            }
            draw_text(img, ax.xlabel_, {area.x + area.width / 2.0, static_cast<double>(y)}, f.label,
                      kText, HAlign::center, VAlign::top);
        }
        if (!ax.ylabel_.empty()) {
            double x = area.x - pad - measure(f.label, ax.ylabel_).total() / 2.0;
            if (ax.frame_) {
                x -= frame_w + tick_len + pad + p.ytick_w;
            }
            draw_text_vertical(img, ax.ylabel_, {x, area.y + area.height / 2.0}, f.label, kText);
        }
        if (!ax.title_.empty()) {
            draw_text(img, ax.title_,
                      {area.x + area.width / 2.0, static_cast<double>(area.y - frame_w - pad)},
                      f.title, kText, HAlign::center, VAlign::bottom);
        }
        if (p.empty && !ax.empty_note_.empty()) {
            draw_text(img, ax.empty_note_, {area.x + area.width / 2.0, area.y + area.height / 2.0},
                      f.label, kMuted, HAlign::center, VAlign::middle);
        }
        for (const Label &l : ax.labels_) {
            if (!std::isfinite(l.x) || !std::isfinite(l.y)) {
                continue;
            }
            Font lf = f.tick;
            lf.scale *= l.size;
            draw_text(img, l.text, m.to_px(l.x, l.y), lf, l.color, l.h, l.v);
        }
        const LegendBox &lb = p.legend;
        if (ax.legend_ != LegendLoc::none && !lb.entries.empty()) {
            const int mg = S(12);
            const cv::Point ur(right_px - mg - lb.w, area.y + mg);
            const cv::Point ul(area.x + mg, area.y + mg);
            const cv::Point lr(right_px - mg - lb.w, bottom_px - mg - lb.h);
            const cv::Point ll(area.x + mg, bottom_px - mg - lb.h);
            const cv::Point out(right_px + frame_w + S(16), area.y);
            cv::Point at = ur;
            switch (ax.legend_) {
            case LegendLoc::upper_right:
                break;
            case LegendLoc::upper_left:
                at = ul;
                break;
            case LegendLoc::lower_right:
                at = lr;
                break;
            case LegendLoc::lower_left:
                at = ll;
                break;
            case LegendLoc::outside_right:
                at = out;
                break;
            case LegendLoc::best:
            case LegendLoc::none:
                if (p.legend_outside) {
                    at = out;
                } else {
                    int best = std::numeric_limits<int>::max();
                    for (const cv::Point &c : {ur, ul, lr, ll}) {
                        const int busy = busy_pixels(img, cv::Rect(c, cv::Size(lb.w, lb.h)));
                        if (busy < best) {
                            best = busy;
                            at = c;
                        }
                    }
                }
                break;
            }
            draw_legend(img, lb, at, f, s);
            ax.legend_rect_ = cv::Rect(at, cv::Size(lb.w, lb.h));
        }
    }
}

std::string Figure::csv() const {
    bool three_d = false;
    for (const auto &ax : axes_) {
        for (const Series &sr : ax->series_) {
            three_d = three_d || (sr.in_csv && !sr.source.empty());
        }
    }
    std::string out = three_d ? "panel,series," + csv_3d_columns_ + "\n"
                              : std::string("panel,series,x_label,y_label,x,y\n");
    for (size_t a = 0; a < axes_.size(); ++a) {
        const Axes &ax = *axes_[a];
        const std::string panel =
            csv_field(!ax.name_.empty()     ? ax.name_
                      : !ax.title_.empty()  ? ax.title_
                      : !ax.ylabel_.empty() ? ax.ylabel_
                                            : "panel " + std::to_string(a + 1));
        for (size_t k = 0; k < ax.series_.size(); ++k) {
            const Series &sr = ax.series_[k];
            if (!sr.in_csv) {
                continue;
            }
            const std::string name =
                csv_field(sr.label.empty() ? "series " + std::to_string(k + 1) : sr.label);
            std::string prefix = panel + "," + name + ",";
            if (!three_d) {
                prefix += csv_field(ax.xlabel_) + "," + csv_field(ax.ylabel_) + ",";
            }
            for (const auto &run : sr.drawn) {
                for (size_t i : run) {
                    out += prefix;
                    if (three_d) {
                        if (i < sr.source.size()) {
                            append_number(out, sr.source[i][0]);
                            out += ',';
                            append_number(out, sr.source[i][1]);
                            out += ',';
                            append_number(out, sr.source[i][2]);
                        } else {
                            out += ",,";
                        }
                    } else {
                        append_number(out, sr.x[i]);
                        out += ',';
                        append_number(out, sr.y[i]);
                    }
                    out += '\n';
                }
            }
        }
    }
    return out;
}

} // namespace pfr::report
