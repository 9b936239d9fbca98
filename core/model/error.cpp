#include "core/model/error.h"

namespace keypose {

std::string formatLocation(const std::string& file, int line, int column)
{
    std::string out = file;
    if (line > 0) {
        out += ':' + std::to_string(line);
        if (column > 0)
            out += ':' + std::to_string(column);
    }
    return out;
}

ParseError::ParseError(std::string file, int line, int column, std::string message)
    : std::runtime_error(formatLocation(file, line, column) + ": error: " + message)
    , m_file(std::move(file))
    , m_line(line)
    , m_column(column)
    , m_message(std::move(message))
{
}

}  // namespace keypose
