// A small off-screen plotting layer on cv::Mat: figures, axes panels, series, ticks, legends.
// SPDX-License-Identifier: MIT
#pragma once

#include "pfr/report/ticks.hpp"

#include <opencv2/core.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace pfr::report {

// 8-bit sRGB colour (converted to OpenCV's BGR only when drawing).
struct Color {
    uint8_t r = 0;
    uint8_t g = 0;
    uint8_t b = 0;
};
constexpr bool operator==(Color a, Color c) {
    return a.r == c.r && a.g == c.g && a.b == c.b;
}
constexpr bool operator!=(Color a, Color c) {
    return !(a == c);
}
cv::Scalar to_bgr(Color c);

// Okabe & Ito (2008), "Color Universal Design": distinguishable with every common colour-vision
// deficiency. https://jfly.uni-koeln.de/color/
namespace okabe_ito {
inline constexpr Color black{0, 0, 0};
inline constexpr Color orange{230, 159, 0};
inline constexpr Color sky_blue{86, 180, 233};
inline constexpr Color bluish_green{0, 158, 115};
inline constexpr Color yellow{240, 228, 66};
inline constexpr Color blue{0, 114, 178};
inline constexpr Color vermillion{213, 94, 0};
inline constexpr Color reddish_purple{204, 121, 167};
} // namespace okabe_ito

// Series colours in order of use on white: blue, vermillion, bluish green, orange, reddish purple,
// sky blue, black, yellow (yellow last: little contrast on white); i wraps around.
Color palette(size_t i);
// The colour of robot axis 0, 1, 2 (X, Y, Z) in every figure: blue, vermillion, bluish green.
Color axis_color(size_t axis);

// Colours of the furniture (never used for data, so data pixels can be counted by colour).
inline constexpr Color kBackground{255, 255, 255};
inline constexpr Color kText{34, 34, 34};
inline constexpr Color kFrame{68, 68, 68};
inline constexpr Color kGrid{226, 226, 226};
inline constexpr Color kMuted{150, 150, 150};

// c moved toward white by f (0: c, 1: white): the faint colour of raw data under its mean.
constexpr Color lighten(Color c, double f) {
    auto m = [f](uint8_t v) { return static_cast<uint8_t>(v + (255 - v) * f + 0.5); };
    return {m(c.r), m(c.g), m(c.b)};
}

// The TrueType font file figure text is set in (DejaVu Sans; bold: DejaVu Sans Bold, else the
// regular face): $PFR_REPORT_FONT when set (then that file or none), else the first found of
// Debian's /usr/share/fonts/truetype/dejavu/ (package fonts-dejavu-core) and the other usual
// places. Empty when there is none: figures then use OpenCV's Hershey font, which spells the
// symbols out ("+/-" for the plus-minus sign), after one warning on stderr.
std::string report_font_file(bool bold = false);
// True when figure text is set in a TrueType face (the freetype module was built in and a font
// file loads).
bool truetype_text();

enum class Dash { solid, dashed, dotted };
enum class Marker { none, circle, square, diamond, triangle, cross };

// How a series is drawn. Sizes are pixels at the 1600 x 1000 reference size and scale with the
// figure (Figure::ui_scale()).
struct Style {
    Color color = okabe_ito::black;
    bool line = true;   // join the points (anti-aliased)
    double width = 3.0; // line width
    Dash dash = Dash::solid;
    Marker marker = Marker::none;
    double marker_size = 10.0; // marker diameter
    bool marker_filled = true;
};

enum class HAlign { left, center, right };
enum class VAlign { top, middle, bottom };

// A text placed at a data point (not clipped to the plot area).
struct Label {
    double x = 0.0;
    double y = 0.0;
    std::string text;
    Color color = kText;
    HAlign h = HAlign::left;
    VAlign v = VAlign::bottom;
    double size = 1.0; // relative to the tick-label font
};

// Where the legend goes. best: outside on the right when an equal-scale panel leaves room there,
// or when every inside corner would cover data (the frame then narrows to make room; panels of
// the same column narrow alike), otherwise the inside corner that covers the fewest drawn data
// pixels (ties: upper right, upper left, lower right, lower left).
enum class LegendLoc {
    best,
    upper_right,
    upper_left,
    lower_right,
    lower_left,
    outside_right,
    none
};

// The data -> pixel mapping of one panel (valid after Figure::render()). Pixel coordinates are
// OpenCV's: integers are pixel centres, x to the right, y down. x.lo maps to the centre of the
// first column of the plot area, x.hi to the centre of its last column; y.lo to the centre of the
// bottom row, y.hi to the centre of the top row. Linear on both axes.
struct Mapping {
    cv::Rect area; // the plot area, inside the frame
    Range x{0.0, 1.0};
    Range y{0.0, 1.0};
    double px(double xv) const;
    double py(double yv) const;
    cv::Point2d to_px(double xv, double yv) const { return {px(xv), py(yv)}; }
    // The pixel (column, row) a data point lands on.
    cv::Point pixel(double xv, double yv) const;
};

// One plotted series: the data as given, and (after rendering) which samples were drawn.
struct Series {
    std::string label; // name in the legend and the CSV; empty: not in the legend
    bool in_legend = true;
    std::vector<double> x;
    std::vector<double> y;
    Style style;
    bool in_csv = true;  // false for decoration (cube edges, guides)
    bool span_x = false; // a horizontal line across the whole panel at y[0]
    int z_order = 0;     // drawing order: lower first; ties in the order added
    // Optional 3-D source of each point (a projected 3-D curve); the CSV shows these.
    std::vector<std::array<double, 3>> source;
    // Filled by Figure::render(): the indices drawn, in runs (a gap between runs).
    std::vector<std::vector<size_t>> drawn;
};

class Figure;

// One panel: a frame with ticks, grid, labels, series, legend.
class Axes {
  public:
    // A line and/or markers through (x[i], y[i]); non-finite points leave a gap. Lengths may differ
    // (the shorter wins). Returns the stored series (valid until the next plot call).
    Series &plot(std::vector<double> x, std::vector<double> y, const Style &style,
                 std::string label = {});
    // A horizontal line across the panel at y (a guide such as a tolerance).
    Series &hline(double y, const Style &style, std::string label = {});
    void text(Label label);

    void set_title(std::string t) { title_ = std::move(t); }
    // The panel's name in the CSV (default: its title, else its y label, else "panel N").
    void set_name(std::string n) { name_ = std::move(n); }
    void set_xlabel(std::string t) { xlabel_ = std::move(t); }
    void set_ylabel(std::string t) { ylabel_ = std::move(t); }
    // Fixed limits (otherwise: the finite data, padded).
    void set_xlim(double lo, double hi);
    void set_ylim(double lo, double hi);
    // Autoscale padding as a fraction of the data span (default 0.04) and the smallest span shown
    // (e.g. 0.01 in, so a still axis does not blow rounding noise up to full height).
    void set_xpad(double f) { xpad_ = f; }
    void set_ypad(double f) { ypad_ = f; }
    void set_x_min_span(double s) { x_min_span_ = s; }
    void set_y_min_span(double s) { y_min_span_ = s; }
    // Same data units per pixel on both axes (the frame shrinks to fit, centred in its cell).
    void set_equal_scale(bool on) { equal_ = on; }
    void set_grid(bool on) { grid_ = on; }
    // Frame, ticks, tick labels and grid (off for a 3-D view drawn in screen coordinates).
    void set_frame(bool on) { frame_ = on; }
    // Tick labels and x label under the panel (off for the upper panels of a shared time axis;
    // the x label still names the column in the CSV).
    void set_x_tick_labels(bool on) { x_tick_labels_ = on; }
    void set_legend(LegendLoc loc) { legend_ = loc; }
    // Shown in the middle of the panel when no series has a finite point.
    void set_empty_note(std::string t) { empty_note_ = std::move(t); }

    const std::string &title() const { return title_; }
    const std::vector<Series> &series() const { return series_; }
    // Valid after Figure::render().
    const Mapping &mapping() const { return mapping_; }
    const Ticks &x_ticks() const { return xticks_; }
    const Ticks &y_ticks() const { return yticks_; }
    // Where the panel's legend was drawn, image pixels (empty: none). Valid after render().
    const cv::Rect &legend_rect() const { return legend_rect_; }

  private:
    friend class Figure;
    std::vector<Series> series_;
    std::vector<Label> labels_;
    std::string title_, name_, xlabel_, ylabel_, empty_note_ = "no data";
    bool has_xlim_ = false, has_ylim_ = false;
    Range xlim_, ylim_;
    double xpad_ = 0.04, ypad_ = 0.05, x_min_span_ = 0.0, y_min_span_ = 0.0;
    bool equal_ = false, grid_ = true, frame_ = true, x_tick_labels_ = true;
    LegendLoc legend_ = LegendLoc::best;
    int row_ = 0, col_ = 0;
    Mapping mapping_;
    Ticks xticks_, yticks_;
    cv::Rect legend_rect_;
};

// A figure: a title, a grid of panels, an optional footnote; renders to a BGR image.
class Figure {
  public:
    static constexpr int kDefaultWidth = 1600;
    static constexpr int kDefaultHeight = 1000;

    // Width and height in pixels (each clamped to 200..10000).
    explicit Figure(int width = kDefaultWidth, int height = kDefaultHeight);

    void set_title(std::string t) { title_ = std::move(t); }
    void set_note(std::string t) { note_ = std::move(t); }
    // rows x cols cells, equal sizes (default 1 x 1).
    void set_grid(int rows, int cols);
    // A panel in cell (row, col); references stay valid for the figure's life.
    Axes &add_axes(int row = 0, int col = 0);
    // An entry of the figure's legend: one row under the title, for what all panels share.
    void add_legend_entry(std::string label, const Style &style);
    // Column names of the 3-D source in the CSV (default "x,y,z").
    void set_csv_3d_columns(std::string c) { csv_3d_columns_ = std::move(c); }

    int width() const { return width_; }
    int height() const { return height_; }
    // Sizes (fonts, lines, margins) are given at 1600 x 1000 and multiplied by this.
    double ui_scale() const;
    const std::string &title() const { return title_; }
    size_t axes_count() const { return axes_.size(); }
    Axes &axes(size_t i) { return *axes_.at(i); }
    const Axes &axes(size_t i) const { return *axes_.at(i); }

    // Lays out and draws everything: CV_8UC3, BGR, width x height. Deterministic: the same figure
    // gives the same pixels. Also fills each panel's mapping and each series' drawn indices.
    cv::Mat render();
    // The same into `img`, reusing its buffer when it already has the size (saves page faults
    // when many figures are drawn in turn).
    void render(cv::Mat &img);

    // The drawn points of every CSV series (after the last render()), one row per point:
    // panel,series,x_label,y_label,x,y (or panel,series,<3-D columns> for 3-D sources); see
    // Axes::set_name. Numbers in shortest round-trip form; a series with nothing finite has no
    // rows.
    std::string csv() const;

  private:
    int width_, height_;
    int rows_ = 1, cols_ = 1;
    std::string title_, note_, csv_3d_columns_ = "x,y,z";
    std::vector<std::unique_ptr<Axes>> axes_;
    std::vector<std::pair<std::string, Style>> legend_;
};

} // namespace pfr::report
