#include "core/formats/text_reader.h"

#include <cstring>

namespace keypose::detail {

TextReader::TextReader(std::string_view text, std::string name)
    : m_name(std::move(name))
    , m_bufStart(text.data())
    , m_p(text.data())
    , m_end(text.data() + text.size())
    , m_eof(true)
    , m_size(static_cast<std::int64_t>(text.size()))
{
}

TextReader::TextReader(std::FILE* file, std::int64_t size, std::string name, std::size_t chunkBytes)
    : m_name(std::move(name))
    , m_file(file)
    , m_eof(false)
    , m_size(size)
{
    // No larger than the file (plus the look-ahead): a 1 MB zero-filled buffer per clip cost
    // 8 % of indexing time on the shared clips (fresh pages from mmap, then memset). The
    // buffer is not zeroed; only bytes fread wrote are read. A file that grew since `size`
    // is still read whole, in more refills.
    const std::size_t want = size > 0 ? static_cast<std::size_t>(size) : 0;
    const std::size_t chunk = chunkBytes < 4 * kMaxToken ? 4 * kMaxToken : chunkBytes;
    m_bufSize = (want < chunk ? (want < 4 * kMaxToken ? 4 * kMaxToken : want) : chunk) + kMaxToken;
    m_buf.reset(new char[m_bufSize]);
    m_bufStart = m_p = m_end = m_buf.get();
    refill();
}

bool TextReader::refill()
{
    if (m_eof)
        return m_p != m_end;
    const std::size_t keep = static_cast<std::size_t>(m_end - m_p);
    m_base += m_p - m_bufStart;
    if (keep > 0 && m_p != m_buf.get())
        std::memmove(m_buf.get(), m_p, keep);
    char* data = m_buf.get();
    std::size_t filled = keep;
    // Read until the buffer is full or the file ends (fread may return short counts).
    while (filled < m_bufSize) {
        const std::size_t got = std::fread(data + filled, 1, m_bufSize - filled, m_file);
        if (got == 0) {
            m_eof = true;
            break;
        }
        filled += got;
    }
    m_bufStart = data;
    m_p = data;
    m_end = data + filled;
    if (m_eof) {
        // The size given may be stale if the file changed; trust what was read.
        m_size = m_base + static_cast<std::int64_t>(filled);
    }
    return m_p != m_end;
}

std::string TextReader::quote(std::string_view tok, const char* emptyAs)
{
    if (tok.empty())
        return emptyAs;
    std::string out = "'";
    const std::size_t n = tok.size() < 40 ? tok.size() : 40;
    for (std::size_t i = 0; i < n; ++i) {
        const unsigned char c = static_cast<unsigned char>(tok[i]);
        out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
    }
    if (tok.size() > n)
        out += "...";
    out += '\'';
    return out;
}

} // namespace keypose::detail
