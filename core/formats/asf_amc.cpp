#include "core/formats/asf_amc.h"

#include "core/formats/safe_open.h"
#include "core/formats/text_reader.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <unordered_map>

namespace keypose {

namespace {

using detail::TextReader;

constexpr double kPi = 3.14159265358979323846;

struct Tok {
    std::string text;
    int line = 0;
    int column = 0;
};
// A token of in-memory text, viewed in place: the .amc frame loop reads ~30 lines per frame,
// and copying every token into a std::string cost ~5 % of indexing time.
struct TokView {
    std::string_view text;
    int line = 0;
    int column = 0;
};


std::string lower(std::string_view s)
{
    std::string out(s);
    for (char& c : out)
        if (c >= 'A' && c <= 'Z')
            c = static_cast<char>(c - 'A' + 'a');
    return out;
}

// The tokens of the next non-blank line, '#' comments removed. False at end of input.
// TokView only over in-memory text (a view must outlive the next line).
template <class T>
bool readLine(TextReader& in, std::vector<T>& toks)
{
    toks.clear();
    for (;;) {
        in.skipWhitespace();
        if (in.atEof())
            return false;
        while (!in.atLineEnd()) {
            const std::string_view t = in.token();
            if (!t.empty() && t[0] == '#') {
                in.skipRestOfLine();
                break;
            }
            toks.push_back({ decltype(T::text)(t), in.tokenLine(), in.tokenColumn() });
            in.skipBlanks();
        }
        if (!toks.empty())
            return true;
    }
}

template <class T>
[[noreturn]] void failAt(const TextReader& in, const T& t, const std::string& expected)
{
    in.fail(t.line, t.column, "expected " + expected + ", found " + TextReader::quote(t.text));
}

[[noreturn]] void failAfter(
    const TextReader& in, const std::vector<Tok>& toks, const std::string& expected)
{
    const Tok& last = toks.back();
    in.fail(last.line, last.column + static_cast<int>(last.text.size()),
        "expected " + expected + ", found end of line");
}

template <class T>
double numberAt(const TextReader& in, const T& t, const char* what)
{
    double v = 0.0;
    if (!TextReader::toDouble(t.text, v))
        failAt(in, t, what);
    if (!std::isfinite(v))
        failAt(in, t, std::string("a finite number for ") + what);
    return v;
}

Eigen::Vector3d vec3(const TextReader& in, const std::vector<Tok>& toks, const char* what)
{
    if (toks.size() < 4)
        failAfter(in, toks, std::string("three numbers for ") + what);
    if (toks.size() > 4)
        failAt(in, toks[4], std::string("the end of the line after three numbers for ") + what);
    return { numberAt(in, toks[1], what), numberAt(in, toks[2], what),
        numberAt(in, toks[3], what) };
}

Eigen::Matrix3d axisRotation(int axis, double deg)
{
    return Eigen::AngleAxisd(deg * kPi / 180.0, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

// Axis order "XYZ" (Acclaim): rotate about X first, then Y, then Z (fixed axes), i.e.
// C = Rz(az) · Ry(ay) · Rx(ax). In general order "abc" gives R_c · R_b · R_a.
bool parseOrder(std::string_view s, std::array<int, 3>& order)
{
    if (s.size() != 3)
        return false;
    bool seen[3] = { false, false, false };
    for (int i = 0; i < 3; ++i) {
        char c = s[i];
        if (c >= 'a' && c <= 'z')
            c = static_cast<char>(c - 'a' + 'A');
        if (c < 'X' || c > 'Z' || seen[c - 'X'])
            return false;
        seen[c - 'X'] = true;
        order[i] = c - 'X';
    }
    return true;
}

Eigen::Matrix3d axisMatrix(const Eigen::Vector3d& angles, const std::array<int, 3>& order)
{
    return axisRotation(order[2], angles[order[2]]) * axisRotation(order[1], angles[order[1]])
        * axisRotation(order[0], angles[order[0]]);
}

struct Bone {
    std::string name;
    Eigen::Vector3d direction = Eigen::Vector3d::Zero();
    double length = 0.0;
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    std::array<int, 3> order { 0, 1, 2 };
    std::vector<std::string> dofs; // lower case: rx ry rz tx ty tz l
    bool hasDirection = false, hasLength = false;
    int line = 0;
    int parent = -2; // -2 none yet, -1 root, else bone index
    std::vector<int> children;
};

class AsfParser {
public:
    AsfParser(TextReader& in, const ParseLimits& limits)
        : m_in(in)
        , m_limits(limits)
    {
    }

    AsfSkeleton parse()
    {
        std::vector<Tok> toks;
        std::string section;
        bool haveLine = readLine(m_in, toks);
        if (!haveLine)
            m_in.failHere("expected an ASF file (':version', ':root', ':bonedata', "
                          "':hierarchy'), found an empty file");
        bool sawRoot = false, sawBones = false, sawHierarchy = false;
        while (haveLine) {
            const Tok& first = toks[0];
            if (first.text[0] == ':') {
                section = lower(first.text.substr(1));
                if (section == "root")
                    sawRoot = true;
                else if (section == "bonedata")
                    sawBones = true;
                else if (section == "hierarchy")
                    sawHierarchy = true;
                else if (section != "version" && section != "name" && section != "units"
                    && section != "documentation")
                    m_result.warnings.push_back({ "asf-unknown-section",
                        "section " + TextReader::quote(first.text) + " ignored", first.line });
                haveLine = readLine(m_in, toks);
                continue;
            }
            if (section == "units")
                unitsLine(toks);
            else if (section == "root")
                rootLine(toks);
            else if (section == "bonedata") {
                bonedata(toks); // consumes the whole begin ... end block
            } else if (section == "hierarchy") {
                hierarchy(toks);
            } else if (section.empty()) {
                failAt(m_in, first, "an ASF section keyword such as ':version' or ':root'");
            }
            // :version, :name, :documentation and unknown sections: lines ignored.
            haveLine = readLine(m_in, toks);
        }
        if (!sawRoot)
            m_in.failHere("expected a ':root' section, found none");
        if (!sawBones)
            m_in.failHere("expected a ':bonedata' section, found none");
        if (!sawHierarchy)
            m_in.failHere("expected a ':hierarchy' section, found none");
        if (m_inHierarchy)
            m_in.failHere("expected 'end' closing ':hierarchy', found end of file");
        build();
        return std::move(m_result);
    }

private:
    void unitsLine(const std::vector<Tok>& toks)
    {
        const std::string key = lower(toks[0].text);
        if (toks.size() != 2)
            failAt(m_in, toks[0], TextReader::quote(toks[0].text) + " <value> in :units");
        if (key == "angle") {
            const std::string v = lower(toks[1].text);
            if (v == "deg" || v == "degree" || v == "degrees")
                m_result.degrees = true;
            else if (v == "rad" || v == "radian" || v == "radians")
                m_result.degrees = false;
            else
                failAt(m_in, toks[1], "'deg' or 'rad' after 'angle'");
        } else if (key == "length" || key == "mass") {
            const double v = numberAt(m_in, toks[1], "a unit scale");
            if (!(v > 0))
                failAt(m_in, toks[1], "a unit scale > 0");
            (key == "length" ? m_result.lengthScale : m_result.massScale) = v;
        } else {
            m_result.warnings.push_back(
                { "asf-unknown-unit", "unit '" + toks[0].text + "' ignored", toks[0].line });
        }
    }

    void rootLine(const std::vector<Tok>& toks)
    {
        const std::string key = lower(toks[0].text);
        if (key == "order") {
            m_rootOrder.clear();
            for (std::size_t i = 1; i < toks.size(); ++i) {
                const std::string d = lower(toks[i].text);
                static const char* kDofs[] = { "tx", "ty", "tz", "rx", "ry", "rz" };
                if (std::find(std::begin(kDofs), std::end(kDofs), d) == std::end(kDofs))
                    failAt(m_in, toks[i], "a root dof (TX TY TZ RX RY RZ)");
                if (std::find(m_rootOrder.begin(), m_rootOrder.end(), d) != m_rootOrder.end())
                    failAt(m_in, toks[i], "each root dof once");
                m_rootOrder.push_back(d);
            }
        } else if (key == "axis") {
            if (toks.size() != 2 || !parseOrder(toks[1].text, m_rootAxisOrder))
                failAt(m_in, toks.size() > 1 ? toks[1] : toks[0],
                    "an axis order such as XYZ after 'axis'");
        } else if (key == "position") {
            m_rootPosition = vec3(m_in, toks, "the root position");
        } else if (key == "orientation") {
            m_rootOrientation = vec3(m_in, toks, "the root orientation");
        } else {
            failAt(m_in, toks[0], "'order', 'axis', 'position' or 'orientation' in :root");
        }
    }

    void bonedata(std::vector<Tok>& toks)
    {
        if (lower(toks[0].text) != "begin")
            failAt(m_in, toks[0], "'begin' starting a bone in :bonedata");
        Bone bone;
        bone.line = toks[0].line;
        bool inLimits = false;
        for (;;) {
            if (!readLine(m_in, toks))
                m_in.failHere("expected 'end' closing the bone begun on line "
                    + std::to_string(bone.line) + ", found end of file");
            const std::string key = lower(toks[0].text);
            if (key == "end")
                break;
            if (!toks[0].text.empty() && toks[0].text[0] == ':')
                failAt(m_in, toks[0],
                    "'end' closing the bone begun on line " + std::to_string(bone.line));
            if (key == "begin")
                failAt(m_in, toks[0],
                    "'end' closing the bone begun on line " + std::to_string(bone.line));
            if (toks[0].text[0] == '(' && inLimits)
                continue; // limits continue on the following lines, one "(min max)" per dof
            inLimits = false;
            if (key == "id") {
                continue;
            } else if (key == "name") {
                if (toks.size() != 2)
                    failAt(m_in, toks[0], "'name <bone>'");
                bone.name = toks[1].text;
            } else if (key == "direction") {
                bone.direction = vec3(m_in, toks, "the bone direction");
                bone.hasDirection = true;
            } else if (key == "length") {
                if (toks.size() != 2)
                    failAt(m_in, toks[0], "'length <number>'");
                bone.length = numberAt(m_in, toks[1], "the bone length");
                bone.hasLength = true;
            } else if (key == "axis") {
                if (toks.size() < 4)
                    failAfter(m_in, toks, "'axis ax ay az ORDER'");
                bone.axis = { numberAt(m_in, toks[1], "an axis angle"),
                    numberAt(m_in, toks[2], "an axis angle"),
                    numberAt(m_in, toks[3], "an axis angle") };
                if (toks.size() >= 5 && !parseOrder(toks[4].text, bone.order))
                    failAt(m_in, toks[4], "an axis order such as XYZ");
                if (toks.size() > 5)
                    failAt(m_in, toks[5], "the end of the 'axis' line");
            } else if (key == "dof") {
                bone.dofs.clear();
                for (std::size_t i = 1; i < toks.size(); ++i) {
                    const std::string d = lower(toks[i].text);
                    static const char* kDofs[] = { "rx", "ry", "rz", "tx", "ty", "tz", "l" };
                    if (std::find(std::begin(kDofs), std::end(kDofs), d) == std::end(kDofs))
                        failAt(m_in, toks[i], "a dof (rx ry rz tx ty tz l)");
                    if (std::find(bone.dofs.begin(), bone.dofs.end(), d) != bone.dofs.end())
                        failAt(m_in, toks[i], "each dof once");
                    bone.dofs.push_back(d);
                }
            } else if (key == "limits" || key.rfind("limits", 0) == 0) {
                inLimits = true;
            } else if (key == "bodymass" || key == "cofmass") {
                continue;
            } else {
                failAt(m_in, toks[0],
                    "a bone field (id, name, direction, length, axis, dof, limits, end)");
            }
        }
        if (bone.name.empty())
            m_in.fail(bone.line, 0, "expected a 'name' in the bone begun on this line");
        if (!bone.hasDirection)
            m_in.fail(
                bone.line, 0, "expected a 'direction' in bone " + TextReader::quote(bone.name));
        if (!bone.hasLength)
            m_in.fail(bone.line, 0, "expected a 'length' in bone " + TextReader::quote(bone.name));
        if (bone.name == "root" || m_boneIndex.count(bone.name))
            m_in.fail(bone.line, 0,
                "expected unique bone names, found " + TextReader::quote(bone.name)
                    + " a second time");
        if (static_cast<int>(m_bones.size()) >= m_limits.maxJoints)
            m_in.fail(bone.line, 0,
                "expected at most " + std::to_string(m_limits.maxJoints)
                    + " bones (ParseLimits::maxJoints), found more");
        m_boneIndex[bone.name] = static_cast<int>(m_bones.size());
        m_bones.push_back(std::move(bone));
    }

    void hierarchy(const std::vector<Tok>& toks)
    {
        const std::string key = lower(toks[0].text);
        if (!m_inHierarchy) {
            if (key != "begin" || toks.size() != 1)
                failAt(m_in, toks[0], "'begin' after ':hierarchy'");
            m_inHierarchy = true;
            return;
        }
        if (key == "end" && toks.size() == 1) {
            m_inHierarchy = false;
            return;
        }
        int parent = -1;
        if (toks[0].text != "root") {
            const auto it = m_boneIndex.find(toks[0].text);
            if (it == m_boneIndex.end())
                failAt(m_in, toks[0], "a bone declared in :bonedata (or 'root')");
            parent = it->second;
        }
        if (toks.size() < 2)
            failAfter(
                m_in, toks, "child bones after the parent " + TextReader::quote(toks[0].text));
        for (std::size_t i = 1; i < toks.size(); ++i) {
            const auto it = m_boneIndex.find(toks[i].text);
            if (it == m_boneIndex.end())
                failAt(m_in, toks[i], "a bone declared in :bonedata");
            Bone& child = m_bones[it->second];
            if (child.parent != -2)
                failAt(m_in, toks[i],
                    "each bone to have one parent (" + TextReader::quote(child.name)
                        + " already has one)");
            if (it->second == parent)
                failAt(m_in, toks[i], "a bone other than its own parent");
            child.parent = parent;
            (parent < 0 ? m_rootChildren : m_bones[parent].children).push_back(it->second);
        }
    }

    void build()
    {
        Skeleton& s = m_result.skeleton;
        const double toDeg = m_result.degrees ? 1.0 : 180.0 / kPi;
        // Root: position channels in `order`, rotation channels in composition order.
        std::vector<Channel> rootChannels;
        for (const auto& d : m_rootOrder)
            if (d[0] == 't')
                rootChannels.push_back(static_cast<Channel>(d[1] - 'x'));
        for (int k = 2; k >= 0; --k) {
            const int ax = m_rootAxisOrder[k];
            const std::string d = std::string("r") + static_cast<char>('x' + ax);
            if (std::find(m_rootOrder.begin(), m_rootOrder.end(), d) != m_rootOrder.end())
                rootChannels.push_back(static_cast<Channel>(3 + ax));
        }
        s.addJoint("root", -1, m_rootPosition, rootChannels);
        s.axes[0] = axisMatrix(m_rootOrientation * toDeg, m_rootAxisOrder);
        AsfDofMap rootMap;
        rootMap.bone = "root";
        rootMap.joint = 0;
        for (const auto& d : m_rootOrder) {
            const Channel c = static_cast<Channel>((d[0] == 't' ? 0 : 3) + (d[1] - 'x'));
            const auto pos = std::find(rootChannels.begin(), rootChannels.end(), c);
            rootMap.columns.push_back(static_cast<int>(pos - rootChannels.begin()));
            rootMap.rotation.push_back(d[0] == 'r');
        }
        m_result.dofs.push_back(rootMap);

        // Depth-first from the root in hierarchy order, as asfamc.py adds joints.
        struct Item {
            int bone, parentJoint, depth;
        };
        std::vector<Item> stack;
        for (auto it = m_rootChildren.rbegin(); it != m_rootChildren.rend(); ++it)
            stack.push_back({ *it, 0, 1 });
        std::vector<bool> reached(m_bones.size(), false);
        while (!stack.empty()) {
            const Item item = stack.back();
            stack.pop_back();
            const Bone& b = m_bones[item.bone];
            reached[item.bone] = true;
            if (item.depth > m_limits.maxDepth)
                m_in.fail(b.line, 0,
                    "expected bones nested at most " + std::to_string(m_limits.maxDepth)
                        + " deep (ParseLimits::maxDepth), found deeper nesting");
            if (s.jointCount() + 2 > m_limits.maxJoints)
                m_in.fail(b.line, 0,
                    "expected at most " + std::to_string(m_limits.maxJoints)
                        + " joints (ParseLimits::maxJoints), found more");
            // The joint sits at the bone's start: the parent bone's tip.
            Eigen::Vector3d offset = Eigen::Vector3d::Zero();
            if (b.parent >= 0)
                offset = m_bones[b.parent].direction * m_bones[b.parent].length;
            std::vector<Channel> channels;
            for (int k = 2; k >= 0; --k) {
                const int ax = b.order[k];
                const std::string d = std::string("r") + static_cast<char>('x' + ax);
                if (std::find(b.dofs.begin(), b.dofs.end(), d) != b.dofs.end())
                    channels.push_back(static_cast<Channel>(3 + ax));
            }
            const int firstColumn = s.channelCount();
            const int joint = s.addJoint(b.name, item.parentJoint, offset, channels);
            s.axes[joint] = axisMatrix(b.axis * toDeg, b.order);
            if (!b.dofs.empty()) {
                AsfDofMap map;
                map.bone = b.name;
                map.joint = joint;
                std::vector<std::string> ignored;
                for (const auto& d : b.dofs) {
                    if (d[0] == 'r') {
                        const Channel c = static_cast<Channel>(3 + (d[1] - 'x'));
                        const auto pos = std::find(channels.begin(), channels.end(), c);
                        map.columns.push_back(
                            firstColumn + static_cast<int>(pos - channels.begin()));
                        map.rotation.push_back(true);
                    } else {
                        map.columns.push_back(-1);
                        map.rotation.push_back(false);
                        ignored.push_back(d);
                    }
                }
                if (!ignored.empty()) {
                    std::string list;
                    for (const auto& d : ignored)
                        list += (list.empty() ? "" : " ") + d;
                    m_result.warnings.push_back({ "asf-dof-ignored",
                        "bone " + TextReader::quote(b.name) + ": dofs " + TextReader::quote(list)
                            + " are read but ignored",
                        b.line });
                }
                m_result.dofs.push_back(std::move(map));
            }
            if (b.children.empty()) {
                s.addJoint(b.name + "_End", joint, b.direction * b.length, {}, true);
            } else {
                for (auto it = b.children.rbegin(); it != b.children.rend(); ++it)
                    stack.push_back({ *it, joint, item.depth + 1 });
            }
        }
        for (std::size_t i = 0; i < m_bones.size(); ++i)
            if (!reached[i])
                m_result.warnings.push_back({ "asf-unreachable-bone",
                    "bone '" + m_bones[i].name + "' is not below the root in :hierarchy; ignored",
                    m_bones[i].line });
        if (s.channelCount() > m_limits.maxChannels)
            m_in.failHere("expected at most " + std::to_string(m_limits.maxChannels)
                + " channels (ParseLimits::maxChannels), found "
                + std::to_string(s.channelCount()));
    }

    TextReader& m_in;
    const ParseLimits& m_limits;
    AsfSkeleton m_result;
    std::vector<std::string> m_rootOrder { "tx", "ty", "tz", "rx", "ry", "rz" };
    std::array<int, 3> m_rootAxisOrder { 0, 1, 2 };
    Eigen::Vector3d m_rootPosition = Eigen::Vector3d::Zero();
    Eigen::Vector3d m_rootOrientation = Eigen::Vector3d::Zero();
    std::vector<Bone> m_bones;
    std::unordered_map<std::string, int> m_boneIndex;
    std::vector<int> m_rootChildren;
    bool m_inHierarchy = false;
};

std::string readWholeFile(const std::string& path)
{
    // One read into a string of the file's size (an ostringstream copied every byte twice), and
    // only from a regular file: a FIFO or device in its place is an error, never a hang.
    return readRegularFile(path);
}

} // namespace

AsfSkeleton parseAsf(std::string_view text, const std::string& name, const ParseLimits& limits)
{
    TextReader in(text, name);
    return AsfParser(in, limits).parse();
}

AsfSkeleton loadAsf(const std::string& path, const ParseLimits& limits)
{
    const std::string text = readWholeFile(path);
    return parseAsf(text, path, limits);
}

Clip parseAmc(std::string_view text, const std::string& name, const AsfSkeleton& asf, double fps,
    const ParseLimits& limits)
{
    if (!(std::isfinite(fps) && fps >= 1.0 / kMaxFrameTime && fps <= 1.0 / kMinFrameTime))
        throw ParseError(name, 0, 0,
            "expected a frame rate from 0.1 to 10,000 fps, found " + std::to_string(fps));
    TextReader in(text, name);
    const int nch = asf.skeleton.channelCount();
    std::unordered_map<std::string, int> byName;
    for (std::size_t i = 0; i < asf.dofs.size(); ++i)
        byName[asf.dofs[i].bone] = static_cast<int>(i);
    // Bones without dofs (CMU lhipjoint) may appear with no values.
    for (int j = 0; j < asf.skeleton.jointCount(); ++j)
        if (!asf.skeleton.endSite[j] && !byName.count(asf.skeleton.names[j]))
            byName[asf.skeleton.names[j]] = -1;

    bool degrees = asf.degrees;
    std::vector<float> data;
    std::vector<char> seen(asf.dofs.size(), 0);
    std::vector<int> missingCount(asf.dofs.size(), 0), missingFirst(asf.dofs.size(), 0);
    std::int64_t frames = 0;
    std::int64_t firstNumber = 1, lastNumber = 0;
    std::int64_t firstFrameAt = 0;  // input offset after the first frame number
    const auto closeFrame = [&]() {
        for (std::size_t i = 0; i < seen.size(); ++i)
            if (!seen[i]) {
                if (missingCount[i]++ == 0)
                    missingFirst[i] = static_cast<int>(lastNumber);
            }
    };
    // Bones come in the same order every frame: the previous frame's order predicts each line's
    // bone, checked by one comparison, before the hash lookup.
    using Entry = const std::pair<const std::string, int>*;
    std::vector<Entry> order, lastOrder;
    std::vector<TokView> toks;
    // Most lines: the bone the previous frame predicts, then its plain numbers, read in one
    // pass; anything else (a frame number, a header, a comment, an unexpected bone, a bad
    // value) from the mark again, line by line below with its messages.
    const auto fastBoneLine = [&]() {
        in.skipWhitespace();
        if (frames == 0 || in.atEof() || !in.inMemory())
            return false;
        const TextReader::Mark mark = in.mark();
        const std::string_view name = in.token();
        const std::size_t at = order.size();
        const Entry it = at < lastOrder.size() ? lastOrder[at] : nullptr;
        if (!it || it->second < 0 || it->first != name || seen[it->second]) {
            in.reset(mark);
            return false;
        }
        const AsfDofMap& map = asf.dofs[it->second];
        float* row = data.data() + (frames - 1) * nch;
        const bool read = in.numbersToLineEnd(
            static_cast<std::int64_t>(map.columns.size()), [&](std::int64_t k, double v) {
                if (!std::isfinite(v))
                    return false;
                if (map.rotation[k] && !degrees)
                    v *= 180.0 / kPi;
                if (!(std::fabs(v) <= std::numeric_limits<float>::max()))
                    return false;
                if (map.columns[k] >= 0)
                    row[map.columns[k]] = static_cast<float>(v);
                return true;
            });
        if (!read) {
            in.reset(mark);
            return false;
        }
        order.push_back(it);
        seen[it->second] = 1;
        toks.clear();
        return true;
    };
    while (fastBoneLine() || readLine(in, toks)) {
        if (toks.empty())
            continue;  // the line was read by fastBoneLine
        const TokView& first = toks[0];
        if (first.text[0] == ':') {
            const std::string h = lower(first.text);
            if (h == ":degrees")
                degrees = true;
            else if (h == ":radians")
                degrees = false;
            continue; // :FULLY-SPECIFIED and other headers carry nothing we need
        }
        std::int64_t number = 0;
        if (toks.size() == 1 && TextReader::toInt(first.text, number)) {
            if (number < 0 || number > std::numeric_limits<int>::max() - 1)
                failAt(in, first,
                    "a frame number between 0 and "
                        + std::to_string(std::numeric_limits<int>::max() - 1));
            if (frames > 0) {
                closeFrame();
                if (number != lastNumber + 1)
                    in.fail(first.line, first.column,
                        "expected frame number " + std::to_string(lastNumber + 1)
                            + " (frames must be consecutive), found " + std::string(first.text));
            } else {
                firstNumber = number;
            }
            lastNumber = number;
            ++frames;
            if (nch > 0 && frames > limits.maxValues / nch)
                in.fail(first.line, first.column,
                    "expected at most " + std::to_string(limits.maxValues)
                        + " values (ParseLimits::maxValues), found more frames");
            if (frames == 2 && std::all_of(seen.begin(), seen.end(), [](char b) { return b; })) {
                // A complete first frame's bytes estimate the frame count: reserve once
                // (+10 %) rather than grow by doubling and copying. Bounded by maxValues.
                const std::int64_t perFrame = std::max<std::int64_t>(1, in.offset() - firstFrameAt);
                const std::int64_t estimate = (in.bytesLeft() / perFrame + 2) * 11 / 10 + 1;
                data.reserve(static_cast<std::size_t>(
                    std::min<std::int64_t>(estimate * nch, limits.maxValues) + nch));
            }
            if (frames == 1)
                firstFrameAt = in.offset();
            data.resize(data.size() + static_cast<std::size_t>(nch), 0.0f);
            std::fill(seen.begin(), seen.end(), 0);
            lastOrder.swap(order);
            order.clear();
            continue;
        }
        const std::size_t at = order.size();
        Entry it = at < lastOrder.size() && lastOrder[at]->first == first.text ? lastOrder[at]
                                                                               : nullptr;
        if (!it) {
            const auto found = byName.find(std::string(first.text));
            it = found == byName.end() ? nullptr : &*found;
        }
        if (frames > 0)
            order.push_back(it);
        if (!it)
            failAt(in, first,
                frames == 0 ? "a frame number" : "a frame number or a bone named in the .asf");
        if (frames == 0)
            failAt(in, first, "a frame number before the first bone line");
        const std::size_t want = it->second < 0 ? 0 : asf.dofs[it->second].columns.size();
        if (toks.size() - 1 != want) {
            const TokView& bad = toks.size() - 1 > want ? toks[want + 1] : toks.back();
            in.fail(bad.line, bad.column,
                "expected " + std::to_string(want) + " values for bone '" + std::string(first.text)
                    + "' (its dof count), found " + std::to_string(toks.size() - 1));
        }
        if (it->second < 0)
            continue;
        if (seen[it->second])
            failAt(in, first,
                "each bone once per frame ('" + std::string(first.text) + "' appears twice in frame "
                    + std::to_string(lastNumber) + ")");
        seen[it->second] = 1;
        const AsfDofMap& map = asf.dofs[it->second];
        float* row = data.data() + (frames - 1) * nch;
        for (std::size_t k = 0; k < want; ++k) {
            double v = numberAt(in, toks[k + 1], "a number");
            if (map.rotation[k] && !degrees)
                v *= 180.0 / kPi;
            if (!(std::fabs(v) <= std::numeric_limits<float>::max()))
                failAt(in, toks[k + 1], "a number that fits a float");
            if (map.columns[k] >= 0)
                row[map.columns[k]] = static_cast<float>(v);
        }
    }
    if (frames > 0)
        closeFrame();

    Clip clip;
    clip.path = name;
    clip.format = ClipFormat::AsfAmc;
    clip.skeleton = asf.skeleton;
    clip.motion.frameTime = 1.0 / fps;
    clip.motion.values = Eigen::Map<const ChannelMatrix>(data.data(), frames, nch);
    clip.firstFrameNumber = static_cast<int>(firstNumber);
    clip.lengthUnitToMetres = 0.0254 / asf.lengthScale; // Acclaim lengths are inches × scale
    clip.warnings = asf.warnings;
    std::string missing;
    int missingBones = 0;
    for (std::size_t i = 0; i < seen.size(); ++i)
        if (missingCount[i] > 0) {
            ++missingBones;
            missing += (missing.empty() ? "" : ", ") + asf.dofs[i].bone + " ("
                + std::to_string(missingCount[i]) + " frames from frame "
                + std::to_string(missingFirst[i]) + ")";
        }
    if (missingBones > 0)
        clip.warnings.push_back({ "amc-bone-missing",
            std::to_string(missingBones) + " bones missing from some frames keep zeros: " + missing,
            0 });
    return clip;
}

Clip loadAsfAmc(
    const std::string& asfPath, const std::string& amcPath, double fps, const ParseLimits& limits)
{
    const AsfSkeleton asf = loadAsf(asfPath, limits);
    const std::string text = readWholeFile(amcPath);
    Clip clip = parseAmc(text, amcPath, asf, fps, limits);
    clip.skeletonPath = asfPath;
    return clip;
}

std::string findAsfFor(const std::string& amcPath)
{
    namespace fs = std::filesystem;
    const fs::path amc(amcPath);
    fs::path dir = amc.parent_path();
    if (dir.empty())
        dir = ".";
    const std::string stem = amc.stem().string();
    const std::string subject = stem.substr(0, stem.find('_'));
    const fs::path beside = dir / (subject + ".asf");
    std::error_code ec;
    if (fs::is_regular_file(beside, ec))
        return (amc.parent_path() / (subject + ".asf")).string();
    std::vector<fs::path> found;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        std::string ext = e.path().extension().string();
        for (char& c : ext)
            c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        if (ext == ".asf" && e.is_regular_file(ec))
            found.push_back(e.path());
    }
    if (found.size() == 1)
        return found[0].string();
    throw ParseError(amcPath, 0, 0,
        "expected a skeleton " + subject
            + ".asf beside the .amc (or exactly one .asf "
              "in its folder, or --asf), found "
            + (found.empty() ? std::string("none")
                             : std::to_string(found.size()) + " other .asf files"));
}

} // namespace keypose
