#include "core/formats/c3d.h"

#include "core/formats/marker_clip.h"
#include "core/formats/safe_open.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>

namespace keypose {
namespace {

constexpr std::size_t kBlock = 512;

// A parameter as stored: type -1 char, 1 byte, 2 int16, 4 float; dims; raw bytes.
struct Param {
    int type = 0;
    std::vector<int> dims;
    std::size_t offset = 0; // of the data in the file
    std::size_t bytes = 0;
};

class Reader {
public:
    Reader(std::string_view bytes, const std::string& name)
        : m_b(bytes)
        , m_name(name)
    {
    }

    [[noreturn]] void fail(std::size_t at, const std::string& what) const
    {
        throw ParseError(m_name, 0, 0, "byte " + std::to_string(at) + ": " + what);
    }
    void need(std::size_t at, std::size_t n, const char* what) const
    {
        if (at > m_b.size() || n > m_b.size() - at)
            fail(at,
                std::string("expected ") + what + " (" + std::to_string(n)
                    + " bytes), found the end of the file at byte " + std::to_string(m_b.size()));
    }
    std::uint8_t u8(std::size_t at) const { return static_cast<std::uint8_t>(m_b[at]); }
    std::int8_t s8(std::size_t at) const { return static_cast<std::int8_t>(m_b[at]); }
    std::uint16_t u16(std::size_t at) const
    {
        const unsigned a = u8(at), b = u8(at + 1);
        return static_cast<std::uint16_t>(
            m_proc == C3dProcessor::Mips ? (a << 8) | b : a | (b << 8));
    }
    std::int16_t s16(std::size_t at) const { return static_cast<std::int16_t>(u16(at)); }
    float f32(std::size_t at) const
    {
        std::uint8_t b[4] = { u8(at), u8(at + 1), u8(at + 2), u8(at + 3) };
        std::uint32_t bits = 0;
        if (m_proc == C3dProcessor::Mips) {
            bits = std::uint32_t(b[0]) << 24 | std::uint32_t(b[1]) << 16 | std::uint32_t(b[2]) << 8
                | b[3];
        } else if (m_proc == C3dProcessor::Intel) {
            bits = std::uint32_t(b[3]) << 24 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[1]) << 8
                | b[0];
        } else {
            // DEC (VAX F-float): two little-endian 16-bit words, the high word first; exponent
            // bias 128 with the hidden bit at 0.1 (binary), so the IEEE reading is 4x the value.
            bits = std::uint32_t(b[1]) << 24 | std::uint32_t(b[0]) << 16 | std::uint32_t(b[3]) << 8
                | b[2];
            if ((bits & 0x7f800000u) == 0)
                return 0.0f; // VAX zero (and reserved operands) have exponent 0
            float f;
            std::memcpy(&f, &bits, 4);
            return f / 4.0f;
        }
        float f;
        std::memcpy(&f, &bits, 4);
        return f;
    }
    void setProcessor(C3dProcessor p) { m_proc = p; }
    std::size_t size() const { return m_b.size(); }
    std::string_view text(std::size_t at, std::size_t n) const { return m_b.substr(at, n); }

private:
    std::string_view m_b;
    const std::string& m_name;
    C3dProcessor m_proc = C3dProcessor::Intel;
};

std::string upper(std::string s)
{
    for (char& c : s)
        c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return s;
}

std::string trim(std::string_view s)
{
    const auto b = s.find_first_not_of(" \t\r\n\0", 0, 5);
    if (b == std::string_view::npos)
        return {};
    const auto e = s.find_last_not_of(" \t\r\n\0", std::string_view::npos, 5);
    return std::string(s.substr(b, e - b + 1));
}

// Reads every group and parameter: "GROUP:NAME" -> Param. The chain of "offset to next" words is
// followed forward only, so a crafted loop cannot hang.
std::map<std::string, Param> readParameters(const Reader& r, std::size_t start)
{
    std::map<int, std::string> groups;
    std::vector<std::pair<int, std::pair<std::string, Param>>> params;
    std::size_t at = start + 4;
    while (true) {
        if (at + 2 > r.size())
            break; // the section ran to the end of the file: take what was read
        const int nameLen = std::abs(static_cast<int>(r.s8(at)));
        const int id = r.s8(at + 1);
        if (nameLen == 0 || id == 0)
            break;
        r.need(at + 2, std::size_t(nameLen) + 2, "a parameter name and its next-offset word");
        const std::string name = upper(std::string(r.text(at + 2, std::size_t(nameLen))));
        const std::size_t offsetAt = at + 2 + std::size_t(nameLen);
        const int next = r.s16(offsetAt);
        const std::size_t body = offsetAt + 2;
        if (id < 0) {
            groups[-id] = name;
        } else {
            Param p;
            r.need(body, 2, "a parameter's type and dimension count");
            p.type = r.s8(body);
            const int ndims = r.u8(body + 1);
            if (p.type != -1 && p.type != 1 && p.type != 2 && p.type != 4)
                r.fail(body,
                    "expected a parameter type -1, 1, 2 or 4 for " + name + ", found "
                        + std::to_string(p.type));
            r.need(body + 2, std::size_t(ndims), "the parameter's dimensions");
            std::size_t count = 1;
            for (int d = 0; d < ndims; ++d) {
                p.dims.push_back(r.u8(body + 2 + std::size_t(d)));
                count *= std::size_t(p.dims.back()); // ≤ 255^7 fits; checked against the file
                if (count > r.size())
                    count = r.size() + 1;
            }
            p.offset = body + 2 + std::size_t(ndims);
            p.bytes = count * std::size_t(std::abs(p.type));
            r.need(p.offset, p.bytes, ("the values of parameter " + name).c_str());
            params.push_back({ id, { name, p } });
        }
        if (next <= 0)
            break; // 0 marks the last entry; a backward offset would loop
        at = offsetAt + std::size_t(next);
    }
    std::map<std::string, Param> out;
    for (auto& [id, np] : params) {
        const auto g = groups.find(id);
        out.emplace((g == groups.end() ? std::string("?") : g->second) + ":" + np.first, np.second);
    }
    return out;
}

const Param* find(const std::map<std::string, Param>& ps, const std::string& key)
{
    const auto it = ps.find(key);
    return it == ps.end() ? nullptr : &it->second;
}

std::size_t countOf(const Param& p)
{
    std::size_t n = 1;
    for (int d : p.dims)
        n *= std::size_t(d);
    return n;
}

double number(const Reader& r, const Param& p, std::size_t i = 0)
{
    if (countOf(p) <= i)
        return std::numeric_limits<double>::quiet_NaN();
    switch (p.type) {
    case 1:
        return r.u8(p.offset + i);
    case 2:
        return r.s16(p.offset + 2 * i);
    case 4:
        return r.f32(p.offset + 4 * i);
    default:
        return std::numeric_limits<double>::quiet_NaN();
    }
}

// Strings of a char parameter: dims [length, count...]; a 1-D one is a single string.
std::vector<std::string> strings(const Reader& r, const Param& p)
{
    std::vector<std::string> out;
    if (p.type != -1 || p.dims.empty())
        return out;
    const std::size_t len = std::size_t(p.dims[0]);
    const std::size_t n = len == 0 ? 0 : countOf(p) / len;
    for (std::size_t i = 0; i < n; ++i)
        out.push_back(trim(r.text(p.offset + i * len, len)));
    return out;
}

} // namespace

std::string_view c3dProcessorName(C3dProcessor p)
{
    switch (p) {
    case C3dProcessor::Intel:
        return "Intel";
    case C3dProcessor::Dec:
        return "DEC";
    case C3dProcessor::Mips:
        return "MIPS";
    }
    return "?";
}

C3dData parseC3d(std::string_view bytes, const std::string& name, const ParseLimits& limits)
{
    Reader r(bytes, name);
    r.need(0, kBlock, "a 512-byte C3D header");
    if (r.u8(1) != 0x50)
        r.fail(1,
            "expected the C3D key 0x50 (80), found " + std::to_string(r.u8(1))
                + ": not a C3D file");
    const std::size_t paramBlock = r.u8(0);
    if (paramBlock < 2)
        r.fail(0,
            "expected a parameter block pointer of 2 or more, found " + std::to_string(paramBlock));
    const std::size_t pstart = (paramBlock - 1) * kBlock;
    r.need(pstart, 4, ("a parameter block at block " + std::to_string(paramBlock)).c_str());
    C3dData d;
    switch (r.u8(pstart + 3)) {
    case 84:
        d.processor = C3dProcessor::Intel;
        break;
    case 85:
        d.processor = C3dProcessor::Dec;
        break;
    case 86:
        d.processor = C3dProcessor::Mips;
        break;
    default:
        r.fail(pstart + 3,
            "expected a parameter block with processor type 84 (Intel), 85 (DEC) "
            "or 86 (MIPS), found "
                + std::to_string(r.u8(pstart + 3)));
    }
    r.setProcessor(d.processor);
    const auto ps = readParameters(r, pstart);

    // Header words (1-based in the specification): 2 points, 3 analog values per frame, 4/5
    // first/last frame, 7-8 scale, 9 data start block, 11-12 frame rate.
    int points = r.u16(2);
    const std::size_t analogPerFrame = r.u16(4);
    d.firstFrame = r.u16(6);
    const int lastFrame = r.u16(8);
    double scale = r.f32(12);
    std::size_t dataBlock = r.u16(16);
    d.rate = r.f32(20);

    if (const Param* p = find(ps, "POINT:USED"); p && p->type == 2) {
        const int used = static_cast<std::uint16_t>(r.s16(p->offset));
        if (used != points)
            d.warnings.push_back({ "c3d-point-count",
                "POINT:USED (" + std::to_string(used)
                    + ") differs from the "
                      "header's point count ("
                    + std::to_string(points) + "); the header's count lays out the frames",
                0 });
    }
    if (const Param* p = find(ps, "POINT:SCALE"))
        if (const double s = number(r, *p); std::isfinite(s) && s != 0)
            scale = s;
    if (const Param* p = find(ps, "POINT:RATE"))
        if (const double v = number(r, *p); std::isfinite(v) && v > 0)
            d.rate = v;
    if (const Param* p = find(ps, "POINT:UNITS"); p && p->type == -1) {
        const auto s = strings(r, *p);
        if (!s.empty())
            d.units = s[0];
    }
    if (const Param* p = find(ps, "POINT:DATA_START"); p && p->type == 2)
        if (const int v = static_cast<std::uint16_t>(r.s16(p->offset)); v > 0)
            dataBlock = std::size_t(v);
    for (const char* key : { "MANUFACTURER:COMPANY", "MANUFACTURER:SOFTWARE" })
        if (const Param* p = find(ps, key); p && p->type == -1 && d.manufacturer.empty()) {
            const auto s = strings(r, *p);
            if (!s.empty())
                d.manufacturer = s[0];
        }

    if (!std::isfinite(scale) || scale == 0)
        r.fail(12, "expected a finite, non-zero POINT:SCALE");
    d.floatStorage = scale < 0;
    d.scale = std::abs(scale);
    if (!(std::isfinite(d.rate) && d.rate >= 1.0 / kMaxFrameTime && d.rate <= 1.0 / kMinFrameTime))
        r.fail(20,
            "expected a frame rate (POINT:RATE) from 0.1 to 10,000 Hz, found "
                + std::to_string(d.rate));

    // Frames: the header's first..last (16-bit); longer trials carry the count in
    // TRIAL:ACTUAL_START_FIELD / ACTUAL_END_FIELD (two 16-bit words each) or a float POINT:FRAMES.
    long long frames = lastFrame >= d.firstFrame ? lastFrame - d.firstFrame + 1 : 0;
    const Param* ts = find(ps, "TRIAL:ACTUAL_START_FIELD");
    const Param* te = find(ps, "TRIAL:ACTUAL_END_FIELD");
    if (ts && te && ts->type == 2 && te->type == 2 && countOf(*ts) >= 2 && countOf(*te) >= 2) {
        const long long s = std::uint16_t(r.s16(ts->offset))
            | (long long)std::uint16_t(r.s16(ts->offset + 2)) << 16;
        const long long e = std::uint16_t(r.s16(te->offset))
            | (long long)std::uint16_t(r.s16(te->offset + 2)) << 16;
        if (e >= s && e - s + 1 > frames && e > 65535)
            frames = e - s + 1;
    }
    if (const Param* p = find(ps, "POINT:FRAMES")) {
        double v = number(r, *p);
        if (p->type == 2)
            v = static_cast<std::uint16_t>(r.s16(p->offset));
        if (std::isfinite(v) && v > 65535 && v > frames && v < 1e12)
            frames = static_cast<long long>(v);
    }

    std::vector<std::string> labels;
    for (int k = 1; k < 1000; ++k) {
        const Param* p = find(ps, k == 1 ? "POINT:LABELS" : "POINT:LABELS" + std::to_string(k));
        if (!p)
            break;
        const auto s = strings(r, *p);
        labels.insert(labels.end(), s.begin(), s.end());
    }
    d.points = points;
    d.labels.resize(std::size_t(points));
    for (int i = 0; i < points; ++i)
        d.labels[std::size_t(i)]
            = i < static_cast<int>(labels.size()) && !labels[std::size_t(i)].empty()
            ? labels[std::size_t(i)]
            : "POINT" + std::to_string(i + 1);
    d.modelOutput.assign(std::size_t(points), false);
    for (const char* key : { "POINT:ANGLES", "POINT:FORCES", "POINT:MOMENTS", "POINT:POWERS",
             "POINT:SCALARS", "POINT:REACTIONS" })
        if (const Param* p = find(ps, key))
            for (const std::string& s : strings(r, *p))
                for (int i = 0; i < points; ++i)
                    if (!s.empty() && d.labels[std::size_t(i)] == s)
                        d.modelOutput[std::size_t(i)] = true;

    // Data: per frame, points x (X, Y, Z, residual) then the analog samples (skipped).
    const std::size_t word = d.floatStorage ? 4 : 2;
    const std::size_t frameBytes = (std::size_t(points) * 4 + analogPerFrame) * word;
    if (dataBlock < 2)
        r.fail(16, "expected a data start block of 2 or more, found " + std::to_string(dataBlock));
    const std::size_t dstart = (dataBlock - 1) * kBlock;
    if (dstart > r.size())
        r.fail(16,
            "expected the data start block " + std::to_string(dataBlock)
                + " inside the file, which ends at byte " + std::to_string(r.size()));
    if (frameBytes > 0 && frames > 0) {
        // As for BVH's Frames: (docs/formats.md): fewer whole frames than declared are read with a
        // warning (ezc3d's Optotrak sample holds 29 of its 1149); none at all is an error.
        const std::size_t available = (r.size() - dstart) / frameBytes;
        if (static_cast<unsigned long long>(frames) > available) {
            if (available == 0)
                r.fail(dstart,
                    "expected " + std::to_string(frames) + " frames of "
                        + std::to_string(frameBytes) + " bytes from byte " + std::to_string(dstart)
                        + ", found the end of the file at byte " + std::to_string(r.size()));
            d.warnings.push_back({ "frames-short",
                "the file declares " + std::to_string(frames) + " frames but holds "
                    + std::to_string(available) + " whole ones (it ends at byte "
                    + std::to_string(r.size()) + "); those were read",
                0 });
            frames = static_cast<long long>(available);
        }
    }
    if (frames > 0 && points > 0 && frames * 3LL * points > limits.maxValues)
        r.fail(2,
            "expected at most " + std::to_string(limits.maxValues) + " values, found "
                + std::to_string(frames) + " frames x " + std::to_string(points) + " points");
    // With no points nothing bounds the count by the file; a clip of 0 markers is refused later.
    d.frames = static_cast<int>(std::min<long long>(frames, points > 0 ? frames : 0));
    d.xyz.assign(std::size_t(d.frames) * std::size_t(points) * 3, 0.0f);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int f = 0; f < d.frames && points > 0; ++f) {
        const std::size_t base = dstart + std::size_t(f) * frameBytes;
        for (int i = 0; i < points; ++i) {
            const std::size_t at = base + std::size_t(i) * 4 * word;
            float v[4];
            for (int a = 0; a < 4; ++a)
                v[a] = d.floatStorage
                    ? r.f32(at + std::size_t(a) * 4)
                    : static_cast<float>(r.s16(at + std::size_t(a) * 2) * d.scale);
            // The residual word: negative = the marker was not seen (a gap), never a position.
            // In float storage it is a float holding the same 16-bit word's value.
            const bool gap = d.floatStorage ? !(v[3] >= 0.0f) : r.s16(at + 6) < 0;
            float* out = &d.xyz[(std::size_t(f) * points + std::size_t(i)) * 3];
            for (int a = 0; a < 3; ++a)
                out[a] = gap || !std::isfinite(v[a]) ? nan : v[a];
        }
    }
    return d;
}

Clip loadC3d(const std::string& path, const ParseLimits& limits)
{
    const std::string bytes = readRegularFile(path);
    Clip clip = markerClip(parseC3d(bytes, path, limits), path);
    clip.path = path;
    return clip;
}

} // namespace keypose
