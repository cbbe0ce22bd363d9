// Output files written whole or not at all, or written through to a device or FIFO; see the header.
// SPDX-License-Identifier: MIT
#include "pfr/common/atomic_write.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <sys/stat.h>
#include <unistd.h>
#include <utility>
#include <vector>

namespace pfr::io {
namespace {

constexpr int kMaxLinks = 40; // Linux's own limit on links followed in one path (ELOOP)
constexpr std::size_t kBufferBytes = 1 << 16;

std::string errstr(int err) {
    return std::strerror(err);
}

// The target of the symbolic link `p`, relative to the link's directory when it is relative.
std::string read_link(const std::string &p, int *err) {
    std::vector<char> buf(256);
    for (;;) {
        const ssize_t n = ::readlink(p.c_str(), buf.data(), buf.size());
        if (n < 0) {
            *err = errno;
            return {};
        }
        if (static_cast<std::size_t>(n) < buf.size()) {
            const std::filesystem::path t(std::string(buf.data(), static_cast<std::size_t>(n)));
            return t.is_absolute() ? t.string()
                                   : (std::filesystem::path(p).parent_path() / t).string();
        }
        buf.resize(buf.size() * 2);
    }
}

} // namespace

WriteError::WriteError(std::string path, std::string reason, int error)
    : std::runtime_error(path + ": " + reason), path_(std::move(path)), reason_(std::move(reason)),
      error_(error) {}

AtomicWriter::AtomicWriter(std::string path, std::string tmp_suffix)
    : path_(std::move(path)), target_(path_) {
    if (path_.empty()) {
        throw WriteError(path_, "cannot write: the file name is empty", ENOENT);
    }
    // The kernel resolves the name (magic links such as /dev/stdout -> /proc/self/fd/1 included);
    // for a symbolic link, the chain of links is also followed by name, to know where the file
    // it ends at lives (the temporary goes beside that file, the link stays a link).
    struct stat st {};
    const bool exists = ::stat(path_.c_str(), &st) == 0;
    if (!exists && errno != ENOENT) {
        fail("cannot write", errno); // ELOOP, EACCES, ENOTDIR, ...
    }
    struct stat lst {};
    if (::lstat(path_.c_str(), &lst) == 0 && S_ISLNK(lst.st_mode)) {
        for (int links = 0;; ++links) {
            int err = 0;
            std::string next = read_link(target_, &err);
            if (next.empty()) {
                fail("cannot read the symbolic link", err == 0 ? ENOENT : err);
            }
            target_ = std::move(next);
            if (::lstat(target_.c_str(), &lst) != 0 || !S_ISLNK(lst.st_mode)) {
                break;
            }
            if (links == kMaxLinks) {
                fail("cannot write", ELOOP);
            }
        }
    }
    if (exists && (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode))) {
        // Written through: a device or a pipe is never replaced (as root, --csv /dev/null must
        // not become a plain file). A FIFO's open waits for its reader, as any writer's does.
        fd_ = ::open(path_.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
        if (fd_ < 0) {
            fail("cannot write", errno);
        }
        return;
    }
    if (exists && S_ISDIR(st.st_mode)) {
        fail("cannot write", EISDIR);
    }
    if (exists && !S_ISREG(st.st_mode)) {
        done_ = true;
        throw WriteError(path_,
                         std::string("refusing to write: ") +
                             (target_ == path_ ? "" : "the link's target " + target_ + " ") +
                             "is not a regular file, a character device or a FIFO",
                         EINVAL);
    }
    if (exists && target_ != path_) {
        // A regular file through links: it must be the file the links name, to be replaced in
        // its directory. Not so through a magic link (/dev/stdout redirected to a file: its
        // "target" is a description, not a name) or when the links changed meanwhile.
        struct stat fst {};
        if (::lstat(target_.c_str(), &fst) != 0 || !S_ISREG(fst.st_mode) ||
            fst.st_dev != st.st_dev || fst.st_ino != st.st_ino) {
            done_ = true;
            throw WriteError(path_,
                             "refusing to write: a symbolic link to a regular file that cannot "
                             "be replaced by name (" +
                                 target_ + "); give the file itself",
                             EINVAL);
        }
    }
    tmp_ = target_ + tmp_suffix;
    ::unlink(tmp_.c_str()); // a temporary a crash left behind (it is ours by its name)
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd_ < 0) {
        const int e = errno;
        tmp_.clear(); // not ours to remove
        fail("cannot write", e);
    }
}

AtomicWriter::~AtomicWriter() {
    if (!done_) {
        discard();
    }
}

void AtomicWriter::discard() noexcept {
    done_ = true;
    if (fd_ >= 0) {
        ::close(fd_);
        fd_ = -1;
    }
    if (!tmp_.empty()) {
        ::unlink(tmp_.c_str());
    }
}

void AtomicWriter::fail(const std::string &what, int err) {
    discard();
    std::string reason = what;
    if (target_ != path_) {
        reason += " (a symbolic link to " + target_ + ")";
    }
    throw WriteError(path_, reason + ": " + errstr(err), err);
}

void AtomicWriter::write_all(const char *p, std::size_t left) {
    while (left > 0) {
        const ssize_t n = ::write(fd_, p, left);
        if (n < 0) {
            if (errno == EINTR) {
                continue;
            }
            fail("cannot write", errno);
        }
        p += n;
        left -= static_cast<std::size_t>(n);
    }
}

void AtomicWriter::flush() {
    write_all(buf_.data(), buf_.size());
    buf_.clear();
}

void AtomicWriter::write(const void *data, std::size_t size) {
    if (done_) {
        throw WriteError(path_, "cannot write: the file is already closed", EBADF);
    }
    if (buf_.size() + size < kBufferBytes) {
        buf_.append(static_cast<const char *>(data), size);
        return;
    }
    flush();
    write_all(static_cast<const char *>(data), size);
}

void AtomicWriter::commit() {
    if (done_) {
        throw WriteError(path_, "cannot write: the file is already closed", EBADF);
    }
    flush();
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0 && errno != EINTR) {
        fail("cannot write", errno);
    }
    if (!tmp_.empty() && std::rename(tmp_.c_str(), target_.c_str()) != 0) {
        fail("cannot rename " + tmp_ + " into place", errno);
    }
    done_ = true;
}

void write_file_atomic(const std::string &path, const void *data, std::size_t size,
                       const std::string &tmp_suffix) {
    AtomicWriter w(path, tmp_suffix);
    w.write(data, size);
    w.commit();
}

void write_file_atomic(const std::string &path, std::string_view text,
                       const std::string &tmp_suffix) {
    write_file_atomic(path, text.data(), text.size(), tmp_suffix);
}

} // namespace pfr::io
