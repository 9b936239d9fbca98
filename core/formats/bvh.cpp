#include "core/formats/bvh.h"

#include "core/formats/safe_open.h"
#include "core/formats/text_reader.h"
#include "core/kinematics/forward_kinematics.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <unordered_set>

namespace keypose {

namespace {

using detail::TextReader;

bool iequals(std::string_view a, std::string_view b)
{
    if (a.size() != b.size())
        return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
        char x = a[i], y = b[i];
        if (x >= 'A' && x <= 'Z')
            x = static_cast<char>(x - 'A' + 'a');
        if (y >= 'A' && y <= 'Z')
            y = static_cast<char>(y - 'A' + 'a');
        if (x != y)
            return false;
    }
    return true;
}

bool channelFromName(std::string_view s, Channel& c)
{
    static constexpr std::string_view kNames[]
        = { "Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation" };
    for (int i = 0; i < 6; ++i)
        if (iequals(s, kNames[i])) {
            c = static_cast<Channel>(i);
            return true;
        }
    return false;
}

// Display-only unit guess from the rest pose's size: its largest extent (the height, or the arm
// span of a T-pose, which is about the same; Bandai Namco's rest pose lies along X):
//   0.5–3 units → metres; 10–40 → CMU/ASF units (1/0.45 inch = 0.056444 m, cgspeed MB/3dsMax,
//   ~25); 40–100 → inches; 100–250 → centimetres (Daz ~152, Bandai ~184); 250–2500 →
//   millimetres; anything else → 0 (unknown).
double guessBvhUnitToMetres(const Skeleton& skeleton)
{
    if (skeleton.jointCount() == 0)
        return 0.0;
    const Pose rest = restPose(skeleton);
    Eigen::Vector3d lo = rest.positions[0], hi = rest.positions[0];
    for (const auto& p : rest.positions) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    const Eigen::Vector3d ext = hi - lo;
    const double h = ext.maxCoeff();
    if (!std::isfinite(h))
        return 0.0;
    if (h >= 0.5 && h <= 3.0)
        return 1.0;
    if (h >= 10.0 && h < 40.0)
        return 0.0254 / 0.45;
    if (h >= 40.0 && h < 100.0)
        return 0.0254;
    if (h >= 100.0 && h < 250.0)
        return 0.01;
    if (h >= 250.0 && h <= 2500.0)
        return 0.001;
    return 0.0;
}

class BvhParser {
public:
    BvhParser(TextReader& in, const ParseLimits& limits)
        : m_in(in)
        , m_limits(limits)
    {
    }

    Clip parse()
    {
        skipBom();
        parseHierarchy();
        parseMotion();
        m_clip.format = ClipFormat::Bvh;
        m_clip.firstFrameNumber = 0;
        m_clip.lengthUnitToMetres = guessBvhUnitToMetres(m_clip.skeleton);
        return std::move(m_clip);
    }

private:
    std::string_view next()
    {
        m_in.skipWhitespace();
        return m_in.token();
    }
    [[noreturn]] void failTok(const std::string& expected, std::string_view found)
    {
        m_in.fail(m_in.tokenLine(), m_in.tokenColumn(),
            "expected " + expected + ", found " + TextReader::quote(found));
    }

    // The next token is `word` followed by ':', written as one token ("Frames:") or as two
    // ("Frames" ":"); `label` names it in the message, `expected` says what was expected.
    void expectLabel(std::string_view word, const char* label, const char* expected)
    {
        const std::string_view t = next();
        if (iequals(t, word)) {
            const std::string_view colon = next();
            if (colon != ":")
                failTok("':' after '" + std::string(label) + "'", colon);
        } else if (!iequals(t, std::string(word) + ":")) {
            failTok(expected, t);
        }
    }

    void skipBom()
    {
        // A UTF-8 byte-order mark is three bytes EF BB BF before the first token.
        m_in.skipWhitespace();
        std::string_view t = m_in.token();
        if (t.size() >= 3 && static_cast<unsigned char>(t[0]) == 0xEF
            && static_cast<unsigned char>(t[1]) == 0xBB && static_cast<unsigned char>(t[2]) == 0xBF)
            t.remove_prefix(3);
        if (t.empty())
            t = next();
        if (!iequals(t, "HIERARCHY"))
            failTok("'HIERARCHY' at the start of the file", t);
    }

    void addJoint(std::string name, int parent, const Eigen::Vector3d& offset,
        std::vector<Channel> channels, bool endSite, int line, int column)
    {
        Skeleton& s = m_clip.skeleton;
        if (s.jointCount() >= m_limits.maxJoints)
            m_in.fail(line, column,
                "expected at most " + std::to_string(m_limits.maxJoints)
                    + " joints (ParseLimits::maxJoints), found more");
        if (m_channelTotal + static_cast<std::int64_t>(channels.size()) > m_limits.maxChannels)
            m_in.fail(line, column,
                "expected at most " + std::to_string(m_limits.maxChannels)
                    + " channels in all (ParseLimits::maxChannels), found more");
        s.names.push_back(std::move(name));
        s.parents.push_back(parent);
        s.offsets.push_back(offset);
        s.firstChannel.push_back(static_cast<int>(m_channelTotal));
        m_channelTotal += static_cast<std::int64_t>(channels.size());
        s.channels.push_back(std::move(channels));
        s.endSite.push_back(endSite);
        s.axes.push_back(Eigen::Matrix3d::Identity());
    }

    Eigen::Vector3d readOffset()
    {
        Eigen::Vector3d v;
        for (int k = 0; k < 3; ++k) {
            const std::string_view t = next();
            v[k] = m_in.number(t, "an OFFSET number");
        }
        return v;
    }

    std::vector<Channel> readChannels()
    {
        const std::string_view countTok = next();
        std::int64_t n = 0;
        if (!TextReader::toInt(countTok, n) || n < 0)
            failTok("a channel count after CHANNELS", countTok);
        if (n > m_limits.maxChannelsPerJoint)
            m_in.fail(m_in.tokenLine(), m_in.tokenColumn(),
                "expected at most " + std::to_string(m_limits.maxChannelsPerJoint)
                    + " channels per joint, found CHANNELS " + std::to_string(n));
        std::vector<Channel> out;
        for (std::int64_t i = 0; i < n; ++i) {
            const std::string_view t = next();
            Channel c;
            if (!channelFromName(t, c))
                failTok("a channel name (Xposition ... Zrotation), channel " + std::to_string(i + 1)
                        + " of " + std::to_string(n),
                    t);
            for (Channel seen : out)
                if (seen == c)
                    m_in.fail(m_in.tokenLine(), m_in.tokenColumn(),
                        "expected each channel once per joint, found " + TextReader::quote(t)
                            + " twice");
            out.push_back(c);
        }
        return out;
    }

    // ROOT/JOINT blocks, iteratively (explicit stack) so nesting depth costs no call stack.
    void parseHierarchy()
    {
        std::string_view t = next();
        if (!iequals(t, "ROOT"))
            failTok("'ROOT' after HIERARCHY", t);
        std::unordered_set<std::string> names;
        struct Open {
            int joint;
            bool hasChildren;
        };
        std::vector<Open> stack;
        bool isRoot = true;
        for (;;) {
            // At "ROOT"/"JOINT"/"End": read the name, '{', OFFSET, CHANNELS.
            const int kwLine = m_in.tokenLine();
            const int kwColumn = m_in.tokenColumn();
            const bool endSite = iequals(t, "End");
            std::string name;
            const int parent = stack.empty() ? -1 : stack.back().joint;
            if (endSite) {
                const std::string_view site = next();
                if (!iequals(site, "Site"))
                    failTok("'Site' after End", site);
                const std::string base = m_clip.skeleton.names[parent] + "_End";
                name = base;
                for (int k = 2; names.count(name); ++k)
                    name = base + std::to_string(k);
            } else {
                const std::string_view nameTok = next();
                if (nameTok.empty() || nameTok == "{" || nameTok == "}")
                    failTok(
                        std::string("a joint name after ") + (isRoot ? "ROOT" : "JOINT"), nameTok);
                name = std::string(nameTok);
                if (names.count(name))
                    m_in.fail(m_in.tokenLine(), m_in.tokenColumn(),
                        "expected unique joint names, found " + TextReader::quote(nameTok)
                            + " a second time");
            }
            const std::string_view brace = next();
            if (brace != "{")
                failTok(std::string("'{' after ")
                        + (endSite ? "End Site" : (isRoot ? "ROOT name" : "JOINT name")),
                    brace);
            if (static_cast<int>(stack.size()) >= m_limits.maxDepth)
                m_in.fail(m_in.tokenLine(), m_in.tokenColumn(),
                    "expected joints nested at most " + std::to_string(m_limits.maxDepth)
                        + " deep (ParseLimits::maxDepth), found deeper nesting");
            t = next();
            if (!iequals(t, "OFFSET"))
                failTok(std::string("OFFSET in ")
                        + (endSite ? "End Site" : "joint " + TextReader::quote(name)),
                    t);
            const Eigen::Vector3d offset = readOffset();
            std::vector<Channel> channels;
            t = next();
            if (iequals(t, "CHANNELS")) {
                if (endSite)
                    failTok("'}' closing End Site (an End Site has no channels)", t);
                channels = readChannels();
                t = next();
            }
            names.insert(name);
            addJoint(
                std::move(name), parent, offset, std::move(channels), endSite, kwLine, kwColumn);
            if (!stack.empty())
                stack.back().hasChildren = true;
            stack.push_back({ m_clip.skeleton.jointCount() - 1, false });
            isRoot = false;
            // Children and closing braces until a new block starts or the hierarchy ends.
            for (;;) {
                if (t == "}") {
                    stack.pop_back();
                    if (stack.empty())
                        break;
                    t = next();
                    continue;
                }
                const bool endKw = iequals(t, "End");
                if (iequals(t, "JOINT") || endKw) {
                    if (m_clip.skeleton.endSite[stack.back().joint])
                        failTok("'}' closing End Site", t);
                    break;
                }
                if (iequals(t, "CHANNELS") || iequals(t, "OFFSET"))
                    failTok("JOINT, End Site or '}' (" + std::string(t)
                            + " must come right after the joint's '{')",
                        t);
                if (iequals(t, "ROOT"))
                    failTok("JOINT, End Site or '}' (only one ROOT is supported)", t);
                if (t.empty())
                    failTok(
                        "'}' closing joint '" + m_clip.skeleton.names[stack.back().joint] + "'", t);
                failTok("JOINT, End Site or '}'", t);
            }
            if (stack.empty())
                break;
        }
        if (m_channelTotal == 0)
            m_in.failHere("expected at least one channel in HIERARCHY, found none");
    }

    void parseMotion()
    {
        std::string_view t = next();
        if (!iequals(t, "MOTION")) {
            if (iequals(t, "ROOT"))
                failTok("'MOTION' after the hierarchy (only one ROOT is supported)", t);
            failTok("'MOTION' after the hierarchy", t);
        }
        expectLabel("Frames", "Frames", "'Frames:' after MOTION");
        t = next();
        std::int64_t declared = 0;
        if (!TextReader::toInt(t, declared) || declared < 0)
            failTok("a frame count (an integer >= 0) after 'Frames:'", t);
        const int framesLine = m_in.tokenLine();
        const int framesColumn = m_in.tokenColumn();
        t = next();
        if (!iequals(t, "Frame"))
            failTok("'Frame Time:' after the frame count", t);
        expectLabel("Time", "Frame Time", "'Frame Time:' after the frame count");
        t = next();
        double frameTime = 0.0;
        if (!TextReader::toDouble(t, frameTime) || !std::isfinite(frameTime) || frameTime <= 0.0)
            failTok("a finite Frame Time > 0 (seconds per frame)", t);
        if (frameTime < kMinFrameTime || frameTime > kMaxFrameTime)
            failTok("a Frame Time from 0.0001 to 10 seconds per frame (10,000 fps to 0.1 fps)", t);
        m_clip.motion.frameTime = frameTime;

        const std::int64_t nch = m_channelTotal;
        if (declared > 0 && declared > m_limits.maxValues / nch)
            m_in.fail(framesLine, framesColumn,
                "expected at most " + std::to_string(m_limits.maxValues)
                    + " values (ParseLimits::maxValues), found Frames: " + std::to_string(declared)
                    + " x " + std::to_string(nch) + " channels");
        // Never allocate from the declared count alone: every value takes at least two bytes
        // (one digit and a separator, the very last one possibly without), so the bytes left
        // bound the rows the file can hold.
        m_in.skipBlanks();
        m_in.skipLineEnd();
        const std::int64_t capacity = (m_in.bytesLeft() + 1) / (2 * nch);
        const std::int64_t rows = declared < capacity ? declared : capacity;
        ChannelMatrix& values = m_clip.motion.values;
        values.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(nch));

        std::int64_t row = 0; // rows stored
        std::int64_t extra = 0; // complete rows beyond the declared count (or capacity)
        int extraLine = 0;
        std::vector<float> scratch(static_cast<std::size_t>(nch));
        for (;;) {
            m_in.skipWhitespace();
            if (m_in.atEof())
                break;
            float* dst = row < rows ? values.data() + row * nch : scratch.data();
            const int rowLine = m_in.line();
            // Most rows: plain numbers in the buffer, read in one pass; the rest token by token.
            const auto toFloat = [dst](std::int64_t c, double v) {
                if (!(std::fabs(v) <= std::numeric_limits<float>::max()))
                    return false;
                dst[c] = static_cast<float>(v);
                return true;
            };
            if (!m_in.numbersToLineEnd(nch, toFloat)) {
                for (std::int64_t c = 0; c < nch; ++c) {
                    if (c > 0) {
                        m_in.skipBlanks();
                        if (m_in.atLineEnd()) {
                            // A short row: tolerated only as the last one (a truncated file).
                            const int shortLine = m_in.line();
                            const int shortColumn = m_in.column();
                            m_in.skipWhitespace();
                            if (!m_in.atEof())
                                m_in.fail(shortLine, shortColumn,
                                    "expected " + std::to_string(nch)
                                        + " values in the frame row, found " + std::to_string(c));
                            m_clip.warnings.push_back({ "partial-row",
                                "the last frame row has " + std::to_string(c) + " of "
                                    + std::to_string(nch) + " values; dropped",
                                shortLine });
                            finishMotion(declared, row, extra, extraLine, framesLine);
                            return;
                        }
                    }
                    const std::string_view tok = m_in.token();
                    double v = 0.0;
                    if (!TextReader::toDouble(tok, v))
                        m_in.fail(m_in.tokenLine(), m_in.tokenColumn(),
                            "expected a number (frame " + std::to_string(row + extra) + ", channel "
                                + std::to_string(c + 1) + "), found " + TextReader::quote(tok));
                    if (!(std::fabs(v) <= std::numeric_limits<float>::max()))
                        m_in.fail(m_in.tokenLine(), m_in.tokenColumn(),
                            "expected a finite number that fits a float (frame "
                                + std::to_string(row + extra) + ", channel " + std::to_string(c + 1)
                                + "), found " + TextReader::quote(tok));
                    dst[c] = static_cast<float>(v);
                }
                m_in.skipBlanks();
                if (!m_in.atLineEnd()) {
                    const std::string_view tok = m_in.token();
                    m_in.fail(m_in.tokenLine(), m_in.tokenColumn(),
                        "expected the end of the frame row after " + std::to_string(nch)
                            + " values, found " + TextReader::quote(tok));
                }
            }
            if (row < rows) {
                ++row;
            } else {
                if (extra == 0)
                    extraLine = rowLine;
                ++extra;
            }
        }
        finishMotion(declared, row, extra, extraLine, framesLine);
    }

    void finishMotion(
        std::int64_t declared, std::int64_t row, std::int64_t extra, int extraLine, int framesLine)
    {
        ChannelMatrix& values = m_clip.motion.values;
        if (row < values.rows())
            values.conservativeResize(static_cast<Eigen::Index>(row), values.cols());
        if (row < declared)
            m_clip.warnings.push_back({ "frames-short",
                "'Frames:' declares " + std::to_string(declared) + " frames but the file has "
                    + std::to_string(row) + "; using " + std::to_string(row),
                framesLine });
        if (extra > 0)
            m_clip.warnings.push_back({ "frames-extra",
                "'Frames:' declares " + std::to_string(declared) + " frames but the file has "
                    + std::to_string(row + extra) + "; the " + std::to_string(extra)
                    + " extra rows are ignored",
                extraLine });
    }

    TextReader& m_in;
    const ParseLimits& m_limits;
    Clip m_clip;
    std::int64_t m_channelTotal = 0;
};

} // namespace

Clip parseBvh(std::string_view text, const std::string& name, const ParseLimits& limits)
{
    TextReader in(text, name);
    Clip clip = BvhParser(in, limits).parse();
    clip.path = name;
    return clip;
}

Clip loadBvh(const std::string& path, const ParseLimits& limits)
{
    std::int64_t size = 0;
    const FilePtr file = openRegularFile(path, &size); // a FIFO or device: an error, never a hang
    TextReader in(file.get(), size, path);
    Clip clip = BvhParser(in, limits).parse();
    clip.path = path;
    return clip;
}

} // namespace keypose
