// render_all: figures -> PNG/CSV files and index.html, written atomically and reproducibly.
// SPDX-License-Identifier: MIT
#include "pfr/report/render.hpp"

#include "pfr/common/atomic_write.hpp"

#include <png.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <thread>

namespace pfr::report {

ReportError::ReportError(std::string path, const std::string &reason)
    : std::runtime_error(path + ": " + reason), path_(std::move(path)) {}

void write_file_atomic(const std::string &path, const void *data, size_t size) {
    try {
        pfr::io::write_file_atomic(path, data, size, ".tmp");
    } catch (const pfr::io::WriteError &e) {
        throw ReportError(e.path(), e.reason());
    }
}

void write_file_atomic(const std::string &path, const std::string &text) {
    write_file_atomic(path, text.data(), text.size());
}

namespace {
void png_append(png_structp png, png_bytep data, png_size_t n) {
    auto *out = static_cast<std::vector<unsigned char> *>(png_get_io_ptr(png));
    out->insert(out->end(), data, data + n);
}
void png_no_flush(png_structp) {}
void png_throw(png_structp, png_const_charp msg) {
    throw std::runtime_error(std::string("PNG encoding failed: ") + msg);
}
void png_quiet(png_structp, png_const_charp) {}
} // namespace

std::vector<unsigned char> encode_png(const cv::Mat &img, int level) {
    if (img.type() != CV_8UC3 || img.empty()) {
        throw std::runtime_error("PNG encoding failed: not an 8-bit BGR image");
    }
    std::vector<unsigned char> out;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, png_throw, png_quiet);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (info == nullptr) {
        png_destroy_write_struct(&png, nullptr);
        throw std::runtime_error("PNG encoding failed: out of memory");
    }
    try {
        png_set_write_fn(png, &out, png_append, png_no_flush);
        png_set_IHDR(png, info, static_cast<png_uint_32>(img.cols),
                     static_cast<png_uint_32>(img.rows), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                     PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
        // No row filter: a figure is mostly runs of flat colour, which zlib takes as they are.
        // libpng's default tries all five filters on every row, 3.6x the instructions of the
        // whole encoding for files 1.4 % smaller (the eight figures of a helix-2 run).
        png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
        png_set_compression_level(png, std::clamp(level, 0, 9));
        png_write_info(png, info);
        png_set_bgr(png);
        for (int y = 0; y < img.rows; y++) {
            png_write_row(png, img.ptr<png_byte>(y));
        }
        png_write_end(png, info);
    } catch (...) {
        png_destroy_write_struct(&png, &info);
        throw;
    }
    png_destroy_write_struct(&png, &info);
    return out;
}

std::string html_escape(const std::string &s) {
    std::string o;
    for (char c : s) {
        switch (c) {
        case '&':
            o += "&amp;";
            break;
        case '<':
            o += "&lt;";
            break;
        case '>':
            o += "&gt;";
            break;
        case '"':
            o += "&quot;";
            break;
        default:
            o += c;
        }
    }
    return o;
}

namespace {} // namespace

std::string index_html(const run::Trace &t, const Options &o) {
    const std::string title = o.title.empty() ? (t.name.empty() ? "run" : t.name) : o.title;
    std::string h;
    h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
    h += "<title>pfr report: " + html_escape(title) + "</title>\n";
    h += "<style>\n"
         "body{font-family:sans-serif;margin:1em auto;max-width:1640px;padding:0 1em;color:#222}\n"
         "table{border-collapse:collapse;margin-bottom:1.5em}\n"
         "th,td{border:1px solid #ccc;padding:3px 10px;text-align:left;vertical-align:top}\n"
         "th{background:#f3f3f3}\n"
         "figure{margin:0 0 2em 0}\n"
         "img{width:100%;max-width:" +
         std::to_string(o.width) +
         "px;height:auto;border:1px solid #ddd}\n"
         "figcaption{margin-top:.3em}\n"
         ".verdict{padding:.5em 1em;margin:0 0 1em 0;border:3px solid;border-radius:6px}\n"
         ".verdict.pass{border-color:#1a7f37;background:#e9f6ec}\n"
         ".verdict.fail{border-color:#b42318;background:#fdeceb}\n"
         ".verdict .result{font-size:2.8em;font-weight:bold;letter-spacing:.05em}\n"
         ".verdict.pass .result{color:#1a7f37}\n"
         ".verdict.fail .result{color:#b42318}\n"
         ".verdict ul{margin:.3em 0;font-size:1.1em}\n"
         "table.headline{font-size:1.25em}\n"
         "</style>\n</head>\n<body>\n";
    h += "<h1>pfr report: " + html_escape(title) + "</h1>\n";
    // The answer first: did the run meet its tolerance, and by how much.
    if (!o.verdict.empty()) {
        const bool pass = o.verdict == "pass";
        h += std::string("<div class=\"verdict ") + (pass ? "pass" : "fail") +
             "\" id=\"verdict\">\n<div class=\"result\">" + (pass ? "PASS" : "FAIL") + "</div>\n";
        if (!o.verdict_reasons.empty()) {
            h += "<ul class=\"reasons\">\n";
            for (const std::string &r : o.verdict_reasons) {
                h += "<li>" + html_escape(r) + "</li>\n";
            }
            h += "</ul>\n";
        }
        if (!o.verdict_warnings.empty()) {
            h += "<ul class=\"warnings\">\n";
            for (const std::string &w : o.verdict_warnings) {
                h += "<li>note: " + html_escape(w) + "</li>\n";
            }
            h += "</ul>\n";
        }
        h += "</div>\n";
    }
    if (!o.headline.empty()) {
        h += "<table class=\"headline\">\n";
        for (const auto &[k, v] : o.headline) {
            h += "<tr><th>" + html_escape(k) + "</th><td>" + html_escape(v) + "</td></tr>\n";
        }
        h += "</table>\n";
    }
    if (!o.summary.empty()) {
        h += "<h2>Run</h2>\n<table>\n";
        for (const auto &[k, v] : o.summary) {
            h += "<tr><th>" + html_escape(k) + "</th><td>" + html_escape(v) + "</td></tr>\n";
        }
        h += "</table>\n";
    }
    if (!o.files.empty()) {
        h += "<h2>Files</h2>\n<ul>\n";
        for (const auto &[text, href] : o.files) {
            h += "<li><a href=\"" + html_escape(href) + "\">" + html_escape(text) + "</a></li>\n";
        }
        h += "</ul>\n";
    }
    if (!o.links.empty()) {
        h += "<h2>See also</h2>\n<ul>\n";
        for (const auto &[text, href] : o.links) {
            h += "<li><a href=\"" + html_escape(href) + "\">" + html_escape(text) + "</a></li>\n";
        }
        h += "</ul>\n";
    }
    const std::vector<FigureSpec> specs = figure_specs(t);
    h += "<h2>Figures</h2>\n<ul>\n";
    for (const FigureSpec &f : specs) {
        h += "<li><a href=\"#" + f.stem + "\">" + html_escape(f.caption) + "</a></li>\n";
    }
    h += "</ul>\n";
    for (const FigureSpec &f : specs) {
        h += "<figure id=\"" + f.stem + "\">\n<img src=\"" + f.stem + ".png\" width=\"" +
             std::to_string(o.width) + "\" height=\"" + std::to_string(o.height) + "\" alt=\"" +
             html_escape(f.caption) + "\">\n<figcaption>" + html_escape(f.caption);
        if (o.write_csv) {
            h += " (<a href=\"" + f.stem + ".csv\">data as drawn, CSV</a>)";
        }
        h += "</figcaption>\n</figure>\n";
    }
    h += "</body>\n</html>\n";
    return h;
}

std::vector<std::string> report_file_names() {
    run::Trace every; // the optional figures too: a run of any robot writes no other name
    every.joint_space_figures = true;
    std::vector<std::string> names;
    for (const FigureSpec &f : figure_specs(every)) {
        names.push_back(f.stem + ".png");
        names.push_back(f.stem + ".csv");
    }
    names.push_back("index.html");
    return names;
}

std::vector<std::string> render_all(const run::Trace &trace, const std::string &out_dir,
                                    const Options &o) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec || !fs::is_directory(out_dir)) {
        throw ReportError(out_dir, "cannot create the output directory" +
                                       (ec ? ": " + ec.message() : std::string()));
    }
    const std::vector<FigureSpec> specs = figure_specs(trace);
    struct Rendered {
        std::vector<unsigned char> png;
        std::string csv;
        std::string error;
    };
    std::vector<Rendered> out(specs.size());
    std::atomic<size_t> next{0};
    auto worker = [&]() {
        cv::Mat img; // one canvas per worker, reused
        for (size_t i = next++; i < specs.size(); i = next++) {
            try {
                Figure fig = specs[i].build(trace, o);
                fig.render(img);
                out[i].png = encode_png(img, o.png_compression);
                if (o.write_csv) {
                    out[i].csv = fig.csv();
                }
            } catch (const std::exception &e) {
                out[i].error = e.what();
            }
        }
    };
    // Each figure is independent and written in a fixed order below: the output does not depend
    // on the number of threads.
    const size_t n_threads =
        std::clamp<size_t>(static_cast<size_t>(std::max(o.threads, 1)), 1, specs.size());
    std::vector<std::thread> pool;
    for (size_t k = 1; k < n_threads; ++k) {
        pool.emplace_back(worker);
    }
    worker();
    for (std::thread &th : pool) {
        th.join();
    }

    const fs::path dir(out_dir);
    // Every figure rendered before any file is written: a failure leaves the old report whole.
    for (size_t i = 0; i < specs.size(); ++i) {
        if (!out[i].error.empty()) {
            throw ReportError((dir / (specs[i].stem + ".png")).string(),
                              "rendering failed: " + out[i].error);
        }
    }
    std::vector<std::string> written;
    for (size_t i = 0; i < specs.size(); ++i) {
        const std::string png = (dir / (specs[i].stem + ".png")).string();
        write_file_atomic(png, out[i].png.data(), out[i].png.size());
        written.push_back(png);
        if (o.write_csv) {
            const std::string csv = (dir / (specs[i].stem + ".csv")).string();
            write_file_atomic(csv, out[i].csv);
            written.push_back(csv);
        }
    }
    const std::string index = (dir / "index.html").string();
    write_file_atomic(index, index_html(trace, o));
    written.push_back(index);
    return written;
}

} // namespace pfr::report
