#include "runtime/atomic_output.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>

#include "runtime/errors.h"

namespace strata {

AtomicOutput::AtomicOutput(std::string path) : path_(std::move(path)) {
    tmp_ = path_ + ".tmp-XXXXXX";
    std::vector<char> name(tmp_.begin(), tmp_.end());
    name.push_back('\0');
    fd_ = ::mkstemp(name.data());
    if (fd_ < 0)
        throw RuntimeError(ErrorKind::CannotCreate, "cannot create '" + path_ + "': " + std::strerror(errno));
    tmp_.assign(name.data());
    mode_t mask = ::umask(0);
    ::umask(mask);
    ::fchmod(fd_, 0666 & ~mask);
    buf_.reserve(1 << 20);
}

AtomicOutput::~AtomicOutput() {
    if (fd_ >= 0) ::close(fd_);
    if (!published_) ::unlink(tmp_.c_str());
}

void AtomicOutput::fail(const char* what) {
    int e = errno;
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    throw RuntimeError(ErrorKind::Io, std::string("cannot ") + what + " '" + path_ + "': " + std::strerror(e));
}

void AtomicOutput::flush() {
    const char* p = buf_.data();
    std::size_t n = buf_.size();
    while (n > 0) {
        ssize_t w = ::write(fd_, p, n);
        if (w < 0) {
            if (errno == EINTR) continue;
            fail("write");
        }
        p += w;
        n -= static_cast<std::size_t>(w);
    }
    buf_.clear();
}

void AtomicOutput::write(const void* data, std::size_t n) {
    if (fd_ < 0) throw RuntimeError(ErrorKind::Internal, "write to a closed output '" + path_ + "'");
    const char* p = static_cast<const char*>(data);
    if (buf_.size() + n > buf_.capacity()) flush();
    if (n >= buf_.capacity()) {
        buf_.assign(p, p + n);
        flush();
        return;
    }
    buf_.insert(buf_.end(), p, p + n);
}

AtomicOutput& AtomicOutput::num(long long v) {
    char s[32];
    auto r = std::to_chars(s, s + sizeof s, v);
    write(s, static_cast<std::size_t>(r.ptr - s));
    return *this;
}

AtomicOutput& AtomicOutput::operator<<(double v) {
    char s[64];
    auto r = std::to_chars(s, s + sizeof s, v);
    write(s, static_cast<std::size_t>(r.ptr - s));
    return *this;
}

AtomicOutput& AtomicOutput::operator<<(float v) {
    char s[64];
    auto r = std::to_chars(s, s + sizeof s, v);
    write(s, static_cast<std::size_t>(r.ptr - s));
    return *this;
}

void AtomicOutput::sync() {
    if (fd_ < 0) return;
    flush();
    if (::fsync(fd_) != 0) fail("write");
    if (::close(fd_) != 0) {
        fd_ = -1;
        fail("write");
    }
    fd_ = -1;
}

void AtomicOutput::publish() {
    if (published_) return;
    if (fd_ >= 0) sync();
    if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
        int e = errno;
        ::unlink(tmp_.c_str());
        published_ = true;  // nothing left to clean up
        throw RuntimeError(ErrorKind::Io, "cannot move the finished file to '" + path_ + "': " + std::strerror(e));
    }
    published_ = true;
}

}  // namespace strata
