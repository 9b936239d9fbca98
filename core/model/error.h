// Errors and warnings shared by every part of the core.
// Errors are exceptions that carry file:line:column; warnings are returned beside results.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace keypose {

// A file could not be read as what it claims to be. what() is "file:line:column: error: message"
// (column omitted when 0, line omitted when 0).
class ParseError : public std::runtime_error {
public:
    ParseError(std::string file, int line, int column, std::string message);

    const std::string& file() const { return m_file; }
    int line() const { return m_line; }
    int column() const { return m_column; }
    // The message without the location prefix.
    const std::string& message() const { return m_message; }

private:
    std::string m_file;
    int m_line;
    int m_column;
    std::string m_message;
};

// The clip was read but cannot be analysed as asked (missing joint roles, bad parameter, ...).
class AnalysisError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Something the user should know about a result: a repair made while loading, a step skipped.
struct Warning {
    std::string code;     // stable machine-readable key, e.g. "frames-short", "leadin-dropped"
    std::string message;  // one sentence for a person
    int line = 0;         // source line where it applies, 0 if none
};
using Warnings = std::vector<Warning>;

// "file:line:column: error: message" with empty parts left out.
std::string formatLocation(const std::string& file, int line, int column);

}  // namespace keypose
