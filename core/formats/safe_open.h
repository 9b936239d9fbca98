// Opening an input file without trusting what the path names: a FIFO, device or socket put where
// a clip (or sidecar) was expected must give an error, never block the process (issue 14).
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

namespace keypose {

using FilePtr = std::unique_ptr<std::FILE, int (*)(std::FILE*)>;

struct OpenFlags {
    bool noFollow = false; // refuse a symlink as the last path component (O_NOFOLLOW)
};

// Opens `path` for reading only if it is a regular file: open(O_RDONLY | O_NONBLOCK | O_CLOEXEC)
// so that a FIFO without a writer or a device cannot block, fstat, refuse anything but a regular
// file, then clear O_NONBLOCK and read normally. Throws ParseError(path, 0, 0, …):
// "expected a regular file, found a FIFO" (or a device, socket, folder, symlink), or "expected a
// readable file, could not open it (reason)". `size` receives the file's size at open.
FilePtr openRegularFile(
    const std::string& path, std::int64_t* size = nullptr, OpenFlags flags = {});

// The same, or a null FilePtr when the file does not exist (ENOENT) or its name is too long to
// exist (ENAMETOOLONG): optional inputs such as a sidecar "<clip>.keypose.json".
FilePtr openRegularFileIfExists(const std::string& path, std::int64_t* size = nullptr);

// The whole file as text (openRegularFile, then read to the end; a read error throws).
std::string readRegularFile(const std::string& path, OpenFlags flags = {});
// Reads the rest of an open file (a read error throws ParseError naming `path`).
std::string readAll(std::FILE* file, const std::string& path, std::int64_t sizeHint = 0);

// Replaces `path` with `text` atomically: a new temp file beside it made with mkstemp (O_EXCL:
// a planted link or FIFO under a predictable temp name is never followed or opened), written,
// fsync'ed, renamed over `path`. On failure the temp file is removed and std::runtime_error
// says "PATH: cannot write WHAT: REASON" (a full disk names the file).
void writeFileAtomically(const std::string& path, const std::string& text, const std::string& what);

// "a FIFO", "a device", "a socket", "a folder", "a symlink", "not a regular file" for st_mode.
std::string fileKindText(unsigned mode);

} // namespace keypose
