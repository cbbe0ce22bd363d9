// Output files written whole or not at all, the one implementation every writer of pfr uses (the
// run's files, the report's, `pfr path --csv`, a sweep's, pfr-pil's --stats): library pfr_io.
// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace pfr::io {

// An output that could not be written. what() is "PATH: REASON"; REASON names the system's error
// ("cannot write: No space left on device"), and for a symbolic link the file it points to.
class WriteError : public std::runtime_error {
  public:
    WriteError(std::string path, std::string reason, int error);
    const std::string &path() const { return path_; }
    const std::string &reason() const { return reason_; }
    int error() const { return error_; } // the errno, 0 if none
  private:
    std::string path_;
    std::string reason_;
    int error_;
};

// One output file, by what its name is when it is opened:
// - absent or a regular file: written to PATH + tmp_suffix beside it and renamed over PATH at
//   commit(), so another process sees the old file or the whole new one, never part of it (not
//   durable across a power cut: nothing is fsync'ed). Without commit(), the temporary is removed.
// - a character device or a FIFO (/dev/full, /dev/stdout, a named pipe): written through, never
//   replaced; an error (ENOSPC on /dev/full, EPIPE) is thrown with its errno.
// - a symbolic link: followed (up to 40 links) to the file it names, which is then treated as
//   above: a regular target is replaced atomically in its own directory, the link stays a link.
// - a directory, a block device or a socket: refused (WriteError, nothing written).
class AtomicWriter {
  public:
    explicit AtomicWriter(std::string path, std::string tmp_suffix = ".tmp");
    ~AtomicWriter();
    AtomicWriter(const AtomicWriter &) = delete;
    AtomicWriter &operator=(const AtomicWriter &) = delete;

    void write(const void *data, std::size_t size);
    void write(std::string_view text) { write(text.data(), text.size()); }
    // Flushes and closes, then renames the temporary into place (if there is one). Throws
    // WriteError; after a failure nothing of the temporary is left.
    void commit();

    const std::string &path() const { return path_; }

  private:
    void flush();
    void write_all(const char *p, std::size_t size);
    [[noreturn]] void fail(const std::string &what, int err);
    void discard() noexcept;

    std::string path_;   // as given, for messages
    std::string target_; // the file written in the end (the link's target for a link)
    std::string tmp_;    // the temporary, empty when writing through
    std::string buf_;
    int fd_ = -1;
    bool done_ = false;
};

// The whole of `data` into `path` as AtomicWriter does.
void write_file_atomic(const std::string &path, const void *data, std::size_t size,
                       const std::string &tmp_suffix = ".tmp");
void write_file_atomic(const std::string &path, std::string_view text,
                       const std::string &tmp_suffix = ".tmp");

} // namespace pfr::io
