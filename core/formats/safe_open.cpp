#include "core/formats/safe_open.h"

#include "core/model/error.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>

namespace keypose {
namespace {

int openChecked(const std::string& path, std::int64_t* size, OpenFlags flags, bool missingOk)
{
    int oflags = O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY;
    if (flags.noFollow)
        oflags |= O_NOFOLLOW;
    int fd;
    do
        fd = ::open(path.c_str(), oflags);
    while (fd < 0 && errno == EINTR);
    if (fd < 0) {
        const int err = errno;
        if (missingOk && (err == ENOENT || err == ENAMETOOLONG || err == ENOTDIR))
            return -1;
        if (err == ELOOP && flags.noFollow)
            throw ParseError(path, 0, 0, "expected a regular file, found a symlink");
        throw ParseError(path, 0, 0,
            std::string("expected a readable file, could not open it (") + std::strerror(err)
                + ")");
    }
    struct stat st { };
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        const unsigned mode = st.st_mode;
        ::close(fd);
        throw ParseError(path, 0, 0, "expected a regular file, found " + fileKindText(mode));
    }
    // A regular file never blocks; clear O_NONBLOCK so reads behave normally (NFS, FUSE).
    const int fl = ::fcntl(fd, F_GETFL);
    if (fl >= 0)
        ::fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
    if (size)
        *size = static_cast<std::int64_t>(st.st_size);
    return fd;
}

FilePtr wrap(int fd, const std::string& path)
{
    std::FILE* f = ::fdopen(fd, "rb");
    if (!f) {
        ::close(fd);
        throw ParseError(path, 0, 0, "expected a readable file, could not open it (out of memory)");
    }
    return FilePtr(f, &std::fclose);
}

} // namespace

std::string fileKindText(unsigned mode)
{
    if (S_ISFIFO(mode))
        return "a FIFO";
    if (S_ISCHR(mode) || S_ISBLK(mode))
        return "a device";
    if (S_ISSOCK(mode))
        return "a socket";
    if (S_ISDIR(mode))
        return "a folder";
    if (S_ISLNK(mode))
        return "a symlink";
    return "something that is not a regular file";
}

FilePtr openRegularFile(const std::string& path, std::int64_t* size, OpenFlags flags)
{
    return wrap(openChecked(path, size, flags, false), path);
}

FilePtr openRegularFileIfExists(const std::string& path, std::int64_t* size)
{
    const int fd = openChecked(path, size, {}, true);
    if (fd < 0)
        return FilePtr(nullptr, &std::fclose);
    return wrap(fd, path);
}

std::string readAll(std::FILE* file, const std::string& path, std::int64_t sizeHint)
{
    std::string text;
    if (sizeHint > 0)
        text.resize(static_cast<std::size_t>(sizeHint));
    std::size_t filled = std::fread(text.data(), 1, text.size(), file);
    text.resize(filled);
    // The size may be stale (the file grew): read on until the end.
    char more[1 << 16];
    for (std::size_t got; (got = std::fread(more, 1, sizeof more, file)) > 0;)
        text.append(more, got);
    if (std::ferror(file))
        throw ParseError(path, 0, 0, "expected a readable file, a read error stopped it");
    return text;
}

std::string readRegularFile(const std::string& path, OpenFlags flags)
{
    std::int64_t size = 0;
    const FilePtr f = openRegularFile(path, &size, flags);
    return readAll(f.get(), path, size);
}

void writeFileAtomically(const std::string& path, const std::string& text, const std::string& what)
{
    std::string tmp = path + ".tmp-XXXXXX";
    const int fd = ::mkstemp(tmp.data());
    auto fail = [&](int err, bool made) {
        if (made)
            ::unlink(tmp.c_str());
        throw std::runtime_error(path + ": cannot write " + what + ": " + std::strerror(err));
    };
    if (fd < 0)
        fail(errno, false);
    ::fchmod(fd, 0644); // mkstemp makes 0600; a sidecar is as readable as the clip beside it
    const char* p = text.data();
    std::size_t left = text.size();
    while (left > 0) {
        const ssize_t n = ::write(fd, p, left);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            const int err = n < 0 ? errno : EIO;
            ::close(fd);
            fail(err, true);
        }
        p += n;
        left -= static_cast<std::size_t>(n);
    }
    if (::fsync(fd) != 0 || ::close(fd) != 0)
        fail(errno, true);
    if (::rename(tmp.c_str(), path.c_str()) != 0)
        fail(errno, true);
}

} // namespace keypose
