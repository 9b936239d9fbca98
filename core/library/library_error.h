// The error of the library's units (docs/library.md).
#pragma once

#include <stdexcept>

namespace keypose::library {

// The library cannot be used (damaged library.db, no writable place for the databases, …).
// what() is "path: error: message".
class LibraryError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

} // namespace keypose::library
