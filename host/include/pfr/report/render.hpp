// Writes a run's report: every figure as PNG (+ CSV of the drawn points) and an index.html.
// SPDX-License-Identifier: MIT
#pragma once

#include "pfr/report/figures.hpp"
#include "pfr/run/trace.hpp"

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace pfr::report {

// A report file that could not be made; what() names the path and the reason.
class ReportError : public std::runtime_error {
  public:
    ReportError(std::string path, const std::string &reason);
    const std::string &path() const noexcept { return path_; }

  private:
    std::string path_;
};

// Writes data to `path` via `path + ".tmp"` and a rename, so `path` is either the old file or the
// complete new one, never half-written; a device or FIFO is written through, a symbolic link's
// target replaced (pfr::io::write_file_atomic). Throws ReportError (the temporary is removed).
void write_file_atomic(const std::string &path, const void *data, size_t size);
void write_file_atomic(const std::string &path, const std::string &text);

// PNG bytes of a figure image (8-bit BGR) through libpng with fixed settings (no row filter, zlib
// `level`, default strategy): the same pixels always give the same bytes. Throws
// std::runtime_error.
std::vector<unsigned char> encode_png(const cv::Mat &img, int level);

// s with & < > " as HTML entities (text and attribute values).
std::string html_escape(const std::string &s);

// The index page: title, the verdict with its reasons and warnings (o.verdict, when set), the
// headline figures (o.headline), the summary table (o.summary), the raw files (o.files), See also
// (o.links), then every figure of figure_specs(t) with its caption and CSV link; every text
// HTML-escaped, in that order. No timestamps: same input, same bytes.
std::string index_html(const run::Trace &t, const Options &o);

// Every file name render_all can write, whatever the trace (the optional figures included):
// <stem>.png and <stem>.csv of each figure, and index.html. Its temporaries are these + ".tmp".
std::vector<std::string> report_file_names();

// Renders every figure of figure_specs(trace) from `trace` into out_dir (created if missing):
// <stem>.png, <stem>.csv (if o.write_csv) and index.html. Returns the paths written, in that order
// (figure by figure, index.html last). Identical input gives byte-identical files. Throws
// ReportError naming the path when a file or the directory cannot be written.
std::vector<std::string> render_all(const run::Trace &trace, const std::string &out_dir,
                                    const Options &o = {});

} // namespace pfr::report
