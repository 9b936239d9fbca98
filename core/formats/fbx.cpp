#include "core/formats/fbx.h"

#include "core/kinematics/forward_kinematics.h"

#include "core/formats/safe_open.h"

#include <Eigen/Geometry>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <unordered_map>

// Own reader rather than Debian's libassimp-dev 5.2.5 (measured on the nine shared files,
// docs/formats.md "FBX"): assimp refuses FBX 6100, splits pivots and pre/post-rotations into
// `$AssimpFbx$` helper nodes (116 of 181 nodes in the HumanIK scene; the pivot file's only
// channel lands on a helper), and counts only skinned bones. The format is small: binary is a
// tree of node records with zlib'd arrays, ASCII a brace tree; both parse into one Node tree
// here and the scene is read from that.

namespace keypose {
namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

constexpr double kTicksPerSecond = 46186158000.0; // FBX KTime
constexpr int kMaxNesting = 64;                   // node records inside node records
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// ---------------------------------------------------------------------------------------------
// The node tree shared by the binary and the ASCII parser.

struct Value {
    enum Kind : std::uint8_t { Int, Real, String, Word, Array, Raw } kind = Int;
    std::int64_t i = 0;
    double d = 0;
    std::string s;  // String, Word
    // Array: ASCII numbers parsed; binary kept packed (decoded on use: geometry is never read).
    std::vector<double> numbers;
    char elem = 0;  // binary array element type: f d l i b
    std::uint32_t count = 0, encoding = 0;
    std::string_view packed;
    std::size_t offset = 0; // byte of the array in the file

    double number() const { return kind == Int ? static_cast<double>(i) : kind == Real ? d : 0.0; }
    bool isNumber() const { return kind == Int || kind == Real; }
};

struct Node {
    std::string name;
    std::vector<Value> props;
    std::vector<Node> children;
    std::size_t where = 0; // line (ASCII) or byte offset (binary)

    const Node* child(std::string_view n) const
    {
        for (const Node& c : children)
            if (c.name == n)
                return &c;
        return nullptr;
    }
};

class Document {
public:
    Document(std::string_view bytes, std::string name, const ParseLimits& limits)
        : m_bytes(bytes), m_name(std::move(name)), m_limits(limits)
    {
        static constexpr char kMagic[] = "Kaydara FBX Binary  ";
        if (bytes.size() >= 20 && std::memcmp(bytes.data(), kMagic, 20) == 0) {
            m_binary = true;
            parseBinary();
        } else {
            parseAscii();
        }
    }

    [[noreturn]] void fail(std::size_t where, const std::string& message) const
    {
        if (m_binary)
            throw ParseError(m_name, 0, 0, "byte " + std::to_string(where) + ": " + message);
        throw ParseError(m_name, static_cast<int>(std::min<std::size_t>(where, 1u << 30)), 0,
            message);
    }
    [[noreturn]] void fail(const Node& at, const std::string& message) const
    {
        fail(at.where, message);
    }

    const Node& root() const { return m_root; }
    bool binary() const { return m_binary; }
    int version() const { return m_version; }
    const std::string& name() const { return m_name; }

    // The numbers of an array property (binary) or of the node's "a:" child (ASCII), or its
    // plain number properties (FBX 6 style "Key: 1,2,3").
    std::vector<double> numbers(const Node& node) const
    {
        for (const Value& v : node.props)
            if (v.kind == Value::Array)
                return v.elem ? decode(v) : v.numbers;
        if (const Node* a = node.child("a")) {
            for (const Value& v : a->props)
                if (v.kind == Value::Array)
                    return v.numbers;
            return {};
        }
        std::vector<double> out;
        for (const Value& v : node.props)
            if (v.isNumber())
                out.push_back(v.number());
        return out;
    }

private:
    // ---- binary ------------------------------------------------------------------------------
    std::uint64_t readUint(std::size_t& pos, int bytes, std::size_t end) const
    {
        if (pos > end || end - pos < static_cast<std::size_t>(bytes))
            fail(pos, "expected " + std::to_string(bytes) + " more bytes, found the end of "
                + (end == m_bytes.size() ? std::string("the file") : std::string("the record")));
        std::uint64_t v = 0;
        for (int k = bytes - 1; k >= 0; --k)
            v = v << 8 | static_cast<unsigned char>(m_bytes[pos + static_cast<std::size_t>(k)]);
        pos += static_cast<std::size_t>(bytes);
        return v;
    }

    void parseBinary()
    {
        std::size_t pos = 23;
        if (m_bytes.size() < 27)
            fail(m_bytes.size(), "expected the 27-byte binary FBX header, found the end of the file");
        m_version = static_cast<int>(readUint(pos, 4, m_bytes.size()));
        if (m_version < 7000 || m_version >= 8000)
            fail(23, "expected binary FBX version 7000–7999, found " + std::to_string(m_version));
        m_wide = m_version >= 7500;
        parseRecords(pos, m_bytes.size(), m_root.children, 0, true);
    }

    // Records from `pos` until a null record or `end` (the top level may end at the footer).
    void parseRecords(std::size_t& pos, std::size_t end, std::vector<Node>& out, int depth, bool top)
    {
        if (depth > kMaxNesting)
            fail(pos, "expected at most " + std::to_string(kMaxNesting) + " levels of nested records");
        const int w = m_wide ? 8 : 4;
        const std::size_t headerSize = static_cast<std::size_t>(3 * w + 1);
        while (pos < end) {
            if (top && end - pos < headerSize)
                return; // the footer
            const std::size_t start = pos;
            const std::uint64_t recordEnd = readUint(pos, w, end);
            const std::uint64_t propCount = readUint(pos, w, end);
            const std::uint64_t propBytes = readUint(pos, w, end);
            const std::size_t nameLen = static_cast<std::size_t>(readUint(pos, 1, end));
            if (recordEnd == 0) { // the null record closes a list
                if (propCount != 0 || propBytes != 0 || nameLen != 0)
                    fail(start, "expected a null record (all zero), found a malformed one");
                return;
            }
            if (recordEnd > end || recordEnd <= start)
                fail(start, "record ends at byte " + std::to_string(recordEnd)
                    + ", expected it after its start and within " + std::to_string(end));
            const std::size_t rEnd = static_cast<std::size_t>(recordEnd);
            if (rEnd < pos || rEnd - pos < nameLen) // an end inside its own header, or the name
                fail(pos, "record name runs past the record's end");
            Node node;
            node.where = start;
            node.name.assign(m_bytes.data() + pos, nameLen);
            pos += nameLen;
            if (propBytes > rEnd - pos)
                fail(pos, "property list of " + std::to_string(propBytes)
                    + " bytes runs past the record's end");
            const std::size_t propsEnd = pos + static_cast<std::size_t>(propBytes);
            if (propCount > propBytes)
                fail(pos, "expected at most one property per byte, found "
                    + std::to_string(propCount));
            node.props.reserve(static_cast<std::size_t>(propCount));
            for (std::uint64_t k = 0; k < propCount; ++k)
                node.props.push_back(readProperty(pos, propsEnd));
            if (pos != propsEnd)
                fail(pos, "property list is " + std::to_string(propBytes)
                    + " bytes but its properties end at byte " + std::to_string(pos));
            if (pos < rEnd)
                parseRecords(pos, rEnd, node.children, depth + 1, false);
            if (pos != rEnd)
                fail(pos, "expected record '" + node.name + "' to end at byte "
                    + std::to_string(rEnd));
            if (++m_nodeCount > m_maxNodes)
                fail(start, "expected at most " + std::to_string(m_maxNodes) + " records");
            out.push_back(std::move(node));
        }
        if (!top)
            fail(pos, "expected a null record closing the nested list");
    }

    Value readProperty(std::size_t& pos, std::size_t end)
    {
        Value v;
        const std::size_t at = pos;
        const char type = static_cast<char>(readUint(pos, 1, end));
        auto real = [&](int bytes) {
            const std::uint64_t bits = readUint(pos, bytes, end);
            if (bytes == 4) {
                float f;
                const auto b32 = static_cast<std::uint32_t>(bits);
                std::memcpy(&f, &b32, 4);
                return static_cast<double>(f);
            }
            double d;
            std::memcpy(&d, &bits, 8);
            return d;
        };
        switch (type) {
        case 'Y': v.i = static_cast<std::int16_t>(readUint(pos, 2, end)); break;
        case 'C': v.i = static_cast<std::int64_t>(readUint(pos, 1, end)); break;
        case 'I': v.i = static_cast<std::int32_t>(readUint(pos, 4, end)); break;
        case 'L': v.i = static_cast<std::int64_t>(readUint(pos, 8, end)); break;
        case 'F': v.kind = Value::Real; v.d = real(4); break;
        case 'D': v.kind = Value::Real; v.d = real(8); break;
        case 'S':
        case 'R': {
            const std::size_t n = static_cast<std::size_t>(readUint(pos, 4, end));
            if (n > end - pos)
                fail(at, "string of " + std::to_string(n) + " bytes runs past the record's end");
            v.kind = type == 'S' ? Value::String : Value::Raw;
            if (type == 'S')
                v.s.assign(m_bytes.data() + pos, n);
            pos += n;
            break;
        }
        case 'f': case 'd': case 'l': case 'i': case 'b': {
            v.kind = Value::Array;
            v.elem = type;
            v.offset = at;
            v.count = static_cast<std::uint32_t>(readUint(pos, 4, end));
            v.encoding = static_cast<std::uint32_t>(readUint(pos, 4, end));
            const std::size_t n = static_cast<std::size_t>(readUint(pos, 4, end));
            if (n > end - pos)
                fail(at, "array of " + std::to_string(n) + " bytes runs past the record's end");
            const std::uint64_t raw = std::uint64_t(v.count) * elemSize(type);
            if (v.encoding == 0 && raw != n)
                fail(at, "array of " + std::to_string(v.count) + " elements needs "
                    + std::to_string(raw) + " bytes, found " + std::to_string(n));
            if (v.encoding == 1 && raw > 1100 * std::uint64_t(n) + 64) // zlib expands ≤ 1032×
                fail(at, "compressed array claims " + std::to_string(v.count)
                    + " elements from " + std::to_string(n) + " bytes: more than zlib can hold");
            if (v.encoding > 1)
                fail(at, "expected array encoding 0 (raw) or 1 (zlib), found "
                    + std::to_string(v.encoding));
            v.packed = m_bytes.substr(pos, n);
            pos += n;
            break;
        }
        default:
            fail(at, std::string("expected a property type (Y C I L F D S R f d l i b), found byte ")
                + std::to_string(static_cast<unsigned char>(type)));
        }
        return v;
    }

    static std::uint64_t elemSize(char t) { return t == 'd' || t == 'l' ? 8 : t == 'b' ? 1 : 4; }

    std::vector<double> decode(const Value& v) const
    {
        const std::uint64_t raw = std::uint64_t(v.count) * elemSize(v.elem);
        if (raw > static_cast<std::uint64_t>(m_limits.maxValues) * 8)
            fail(v.offset, "array of " + std::to_string(v.count) + " elements is too large");
        std::string plain;
        std::string_view data = v.packed;
        if (v.encoding == 1) {
            plain.resize(static_cast<std::size_t>(raw));
            uLongf outLen = static_cast<uLongf>(raw);
            const int rc = uncompress(reinterpret_cast<Bytef*>(plain.data()), &outLen,
                reinterpret_cast<const Bytef*>(v.packed.data()), static_cast<uLong>(v.packed.size()));
            if (rc != Z_OK || outLen != raw)
                fail(v.offset, "array of " + std::to_string(v.count)
                    + " elements: the zlib data is damaged ("
                    + (rc == Z_OK ? "it holds " + std::to_string(outLen) + " bytes, expected "
                            + std::to_string(raw)
                                  : std::string(rc == Z_DATA_ERROR ? "bad stream"
                                          : rc == Z_BUF_ERROR      ? "too long or cut short"
                                                                   : "zlib error"))
                    + ")");
            data = plain;
        }
        std::vector<double> out(v.count);
        const auto* p = reinterpret_cast<const unsigned char*>(data.data());
        for (std::uint32_t k = 0; k < v.count; ++k) {
            std::uint64_t bits = 0;
            const std::uint64_t s = elemSize(v.elem);
            for (std::uint64_t b = s; b-- > 0;)
                bits = bits << 8 | p[k * s + b];
            switch (v.elem) {
            case 'f': { float f; const auto b32 = static_cast<std::uint32_t>(bits); std::memcpy(&f, &b32, 4); out[k] = f; break; }
            case 'd': { double d; std::memcpy(&d, &bits, 8); out[k] = d; break; }
            case 'l': out[k] = static_cast<double>(static_cast<std::int64_t>(bits)); break;
            case 'i': out[k] = static_cast<std::int32_t>(bits); break;
            default: out[k] = static_cast<double>(bits); break;
            }
        }
        return out;
    }

    // ---- ASCII -------------------------------------------------------------------------------
    struct Token {
        enum Kind { End, Name, String, Number, Word, Open, Close, Comma } kind = End;
        std::string_view text;
        int line = 0;
    };

    Token next()
    {
        const std::string_view b = m_bytes;
        for (;;) {
            while (m_pos < b.size() && (b[m_pos] == ' ' || b[m_pos] == '\t' || b[m_pos] == '\r'
                                           || b[m_pos] == '\n')) {
                if (b[m_pos] == '\n')
                    ++m_line;
                ++m_pos;
            }
            if (m_pos < b.size() && b[m_pos] == ';') {
                while (m_pos < b.size() && b[m_pos] != '\n')
                    ++m_pos;
                continue;
            }
            break;
        }
        Token t;
        t.line = m_line;
        if (m_pos >= b.size())
            return t;
        const char c = b[m_pos];
        const std::size_t start = m_pos;
        if (c == '{' || c == '}' || c == ',') {
            ++m_pos;
            t.kind = c == '{' ? Token::Open : c == '}' ? Token::Close : Token::Comma;
            t.text = b.substr(start, 1);
            return t;
        }
        if (c == '"') {
            const std::size_t close = b.find('"', m_pos + 1);
            if (close == std::string_view::npos)
                fail(static_cast<std::size_t>(m_line), "string is not closed by '\"'");
            for (std::size_t k = m_pos; k < close; ++k)
                if (b[k] == '\n')
                    ++m_line;
            t.kind = Token::String;
            t.text = b.substr(m_pos + 1, close - m_pos - 1);
            m_pos = close + 1;
            return t;
        }
        while (m_pos < b.size()) {
            const char d = b[m_pos];
            if (d == ' ' || d == '\t' || d == '\r' || d == '\n' || d == ',' || d == '{' || d == '}'
                || d == ':' || d == '"' || d == ';')
                break;
            ++m_pos;
        }
        t.text = b.substr(start, m_pos - start);
        if (t.text.empty())
            fail(static_cast<std::size_t>(m_line),
                std::string("unexpected character '") + c + "'");
        if (m_pos < b.size() && b[m_pos] == ':') {
            ++m_pos;
            t.kind = Token::Name;
            return t;
        }
        t.kind = (c == '-' || c == '+' || c == '.' || (c >= '0' && c <= '9')) ? Token::Number
                                                                                 : Token::Word;
        return t;
    }

    Token peek()
    {
        const std::size_t pos = m_pos;
        const int line = m_line;
        Token t = next();
        m_pos = pos;
        m_line = line;
        return t;
    }

    Value valueOf(const Token& t) const
    {
        Value v;
        if (t.kind == Token::String) {
            v.kind = Value::String;
            v.s = std::string(t.text);
        } else if (t.kind == Token::Number) {
            std::int64_t i = 0;
            const auto [p, ec] = std::from_chars(t.text.data(), t.text.data() + t.text.size(), i);
            if (ec == std::errc() && p == t.text.data() + t.text.size()) {
                v.i = i;
            } else {
                v.kind = Value::Real;
                const std::string s(t.text);
                char* endp = nullptr;
                v.d = std::strtod(s.c_str(), &endp);
                if (endp != s.c_str() + s.size())
                    fail(static_cast<std::size_t>(t.line), "expected a number, found '" + s + "'");
            }
        } else {
            v.kind = Value::Word;
            v.s = std::string(t.text);
        }
        return v;
    }

    void parseAscii()
    {
        m_line = 1;
        m_pos = 0;
        parseList(m_root.children, 0);
        const Token t = next();
        if (t.kind != Token::End)
            fail(static_cast<std::size_t>(t.line), "expected a node name ('Name:'), found '"
                + std::string(t.text) + "'");
        if (m_root.children.empty())
            fail(1, "expected an FBX file (binary 'Kaydara FBX Binary' or ASCII nodes 'Name: …'), "
                    "found neither");
    }

    void parseList(std::vector<Node>& out, int depth)
    {
        if (depth > kMaxNesting)
            fail(static_cast<std::size_t>(m_line),
                "expected at most " + std::to_string(kMaxNesting) + " levels of nested braces");
        for (;;) {
            const Token t = peek();
            if (t.kind != Token::Name)
                return;
            next();
            Node node;
            node.name = std::string(t.text);
            node.where = static_cast<std::size_t>(t.line);
            const bool array = node.name == "a";
            Value numbers;
            numbers.kind = Value::Array;
            auto isValue = [](const Token& k) {
                return k.kind == Token::String || k.kind == Token::Number || k.kind == Token::Word;
            };
            Token v = peek();
            if (isValue(v)) {
                for (;;) {
                    next();
                    Value val = valueOf(v);
                    if (array && val.isNumber())
                        numbers.numbers.push_back(val.number());
                    else
                        node.props.push_back(std::move(val));
                    if (++m_valueCount > static_cast<std::uint64_t>(m_limits.maxValues))
                        fail(static_cast<std::size_t>(v.line), "too many values");
                    if (peek().kind != Token::Comma)
                        break;
                    next();
                    v = peek();
                    if (!isValue(v))
                        break; // a trailing comma
                }
            }
            if (array)
                node.props.push_back(std::move(numbers));
            if (peek().kind == Token::Open) {
                next();
                parseList(node.children, depth + 1);
                const Token close = next();
                if (close.kind != Token::Close)
                    fail(static_cast<std::size_t>(close.line),
                        "expected '}' closing '" + node.name + "' (line " + std::to_string(t.line)
                            + "), found "
                            + (close.kind == Token::End ? std::string("the end of the file")
                                                        : "'" + std::string(close.text) + "'"));
            }
            if (++m_nodeCount > m_maxNodes)
                fail(static_cast<std::size_t>(t.line), "too many nodes");
            out.push_back(std::move(node));
        }
    }

    std::string_view m_bytes;
    std::string m_name;
    ParseLimits m_limits;
    bool m_binary = false;
    bool m_wide = false;
    int m_version = 0;
    Node m_root;
    std::size_t m_pos = 0;
    int m_line = 1;
    std::uint64_t m_nodeCount = 0;
    std::uint64_t m_valueCount = 0;
    std::uint64_t m_maxNodes = 20'000'000;
};

// ---------------------------------------------------------------------------------------------
// The scene: models, their properties, takes and curves, from either layout (FBX 6: objects
// named "Model::X" and connected by name, animation in Takes; FBX 7: objects by id,
// connections "OO"/"OP", animation stacks → layers → curve nodes → curves).

struct Curve {
    std::vector<double> times;  // seconds
    std::vector<double> values;
    std::vector<char> constant; // per key: hold its value until the next key
    double at(double t) const
    {
        if (times.empty())
            return 0;
        if (t <= times.front())
            return values.front();
        if (t >= times.back())
            return values.back();
        const auto it = std::upper_bound(times.begin(), times.end(), t);
        const std::size_t k = static_cast<std::size_t>(it - times.begin()) - 1;
        if (constant[k] || times[k + 1] <= times[k])
            return values[k];
        // Linear between keys (cubic tangents are not read: docs/formats.md, "FBX").
        const double u = (t - times[k]) / (times[k + 1] - times[k]);
        return values[k] + u * (values[k + 1] - values[k]);
    }
};

enum Prop { kT, kR, kS }; // Lcl Translation, Rotation, Scaling

struct Model {
    std::string name;
    std::string type;  // LimbNode, Null, Root, Mesh, …
    int parent = -1;
    Vec3 t = Vec3::Zero(), r = Vec3::Zero(), s = Vec3::Ones();
    Vec3 preRotation = Vec3::Zero(), postRotation = Vec3::Zero();
    Vec3 rotationOffset = Vec3::Zero(), rotationPivot = Vec3::Zero();
    Vec3 scalingOffset = Vec3::Zero(), scalingPivot = Vec3::Zero();
    int rotationOrder = 0;
    int inheritType = 1;
    bool bone = false;
};

struct TakeData {
    std::string name;
    double start = 0, stop = 0;
    bool haveRange = false;
    // model -> {T, R, S} x {X, Y, Z}; curve index or -1, and the curve node's default values.
    std::map<int, std::array<int, 9>> channels;
    std::map<int, std::array<double, 9>> defaults;
    int layers = 0;
};

struct Scene {
    std::vector<Model> models;
    std::vector<int> order; // models with every parent before its children
    std::vector<Curve> curves;
    std::vector<TakeData> takes;
    double fps = 0;
    double unitScale = 1;  // centimetres per file unit
    int upAxis = 1, upSign = 1;
    int timeMode = 0;
    bool haveTimeMode = false;
    Warnings warnings;
};

// An enum or int property as an int; -1 when it is not a whole number in range (never UB).
int enumValue(double v)
{
    return std::isfinite(v) && v >= -1e6 && v <= 1e6 && v == std::floor(v) ? static_cast<int>(v) : -1;
}

std::string cleanName(const std::string& raw)
{
    const auto sep = raw.find(std::string_view("\x00\x01", 2));
    if (sep != std::string::npos)
        return raw.substr(0, sep); // binary: "Name\0\1Class"
    const auto colons = raw.find("::");
    if (colons != std::string::npos)
        return raw.substr(colons + 2); // ASCII: "Class::Name"
    return raw;
}

std::string lower(std::string s)
{
    for (char& c : s)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// The values of property `name` in a Properties70 ("P": name, type, label, flags, values) or
// Properties60 ("Property": name, type, flags, values) block; nullptr when absent.
const Value* findProperty(const Node* block, std::string_view name, std::size_t& count)
{
    if (!block)
        return nullptr;
    const bool p70 = block->name == "Properties70";
    const std::string_view item = p70 ? "P" : "Property";
    const std::size_t first = p70 ? 4 : 3;
    for (const Node& p : block->children) {
        if (p.name != item || p.props.empty() || p.props[0].kind != Value::String
            || p.props[0].s != name)
            continue;
        if (p.props.size() <= first) {
            count = 0;
            return nullptr;
        }
        count = p.props.size() - first;
        return &p.props[first];
    }
    return nullptr;
}

const Node* propertiesOf(const Node& object)
{
    if (const Node* p = object.child("Properties70"))
        return p;
    return object.child("Properties60");
}

class SceneReader {
public:
    SceneReader(const Document& doc, const ParseLimits& limits) : m_doc(doc), m_limits(limits) {}

    Scene read()
    {
        const Node& root = m_doc.root();
        readGlobals(root);
        readTemplate(root);
        const Node* objects = root.child("Objects");
        if (!objects)
            m_doc.fail(root.children.empty() ? 0 : root.children.front().where,
                "expected an 'Objects' section, found none: not an FBX scene");
        const Node* connections = root.child("Connections");
        const bool legacy = !m_doc.binary() && isLegacy(root);
        if (legacy)
            readLegacy(*objects, connections, root.child("Takes"));
        else
            readModern(*objects, connections);
        checkTree();
        // Evaluation order: by depth (a child may come before its parent in the file).
        std::vector<int> depth(m_scene.models.size(), 0);
        for (std::size_t m = 0; m < m_scene.models.size(); ++m)
            for (int p = m_scene.models[m].parent; p >= 0;
                 p = m_scene.models[static_cast<std::size_t>(p)].parent)
                ++depth[m];
        m_scene.order.resize(m_scene.models.size());
        for (std::size_t m = 0; m < m_scene.order.size(); ++m)
            m_scene.order[m] = static_cast<int>(m);
        std::stable_sort(m_scene.order.begin(), m_scene.order.end(),
            [&](int a, int b) { return depth[static_cast<std::size_t>(a)] < depth[static_cast<std::size_t>(b)]; });
        if (!(m_scene.fps > 0))
            m_scene.fps = 30;
        return std::move(m_scene);
    }

private:
    static bool isLegacy(const Node& root)
    {
        if (const Node* h = root.child("FBXHeaderExtension"))
            if (const Node* v = h->child("FBXVersion"))
                if (!v->props.empty() && v->props[0].isNumber())
                    return v->props[0].number() < 7000;
        return !root.child("Definitions")
            || (root.child("Takes") != nullptr && !root.child("Objects")->child("AnimationStack"));
    }

    double number(const Node* block, std::string_view name, double fallback) const
    {
        std::size_t n = 0;
        const Value* v = findProperty(block, name, n);
        if (!v || n == 0 || !v->isNumber())
            return fallback;
        return v->number();
    }

    Vec3 vec(const Node* block, std::string_view name, const Vec3& fallback, const Node& at) const
    {
        std::size_t n = 0;
        const Value* v = findProperty(block, name, n);
        if (!v)
            return fallback;
        if (n < 3 || !v[0].isNumber() || !v[1].isNumber() || !v[2].isNumber())
            m_doc.fail(at, "property '" + std::string(name) + "': expected three numbers");
        Vec3 out(v[0].number(), v[1].number(), v[2].number());
        if (!out.allFinite() || out.cwiseAbs().maxCoeff() > 1e15)
            m_doc.fail(at, "property '" + std::string(name) + "': expected finite values");
        return out;
    }

    void readGlobals(const Node& root)
    {
        const Node* g = root.child("GlobalSettings");
        if (!g)
            if (const Node* o = root.child("Objects"))
                g = o->child("GlobalSettings"); // FBX 6
        const Node* p = g ? propertiesOf(*g) : nullptr;
        if (!p)
            return;
        m_scene.upAxis = enumValue(number(p, "UpAxis", 1));
        m_scene.upSign = number(p, "UpAxisSign", 1) < 0 ? -1 : 1;
        if (m_scene.upAxis < 0 || m_scene.upAxis > 2)
            m_scene.upAxis = 1;
        const double unit = number(p, "UnitScaleFactor", 1);
        m_scene.unitScale = std::isfinite(unit) && unit > 0 ? unit : 1;
        std::size_t n = 0;
        if (findProperty(p, "TimeMode", n) && n > 0) {
            m_scene.haveTimeMode = true;
            m_scene.timeMode = enumValue(number(p, "TimeMode", 0));
        }
        // FbxTime::EMode; 14 = custom (CustomFrameRate), 0 = default (30 in the FBX SDK).
        static const std::map<int, double> kRates { { 0, 30 }, { 1, 120 }, { 2, 100 }, { 3, 60 },
            { 4, 50 }, { 5, 48 }, { 6, 30 }, { 7, 30 }, { 8, 30000.0 / 1001 },
            { 9, 30000.0 / 1001 }, { 10, 25 }, { 11, 24 }, { 12, 1000 }, { 13, 24000.0 / 1001 },
            { 15, 96 }, { 16, 72 }, { 17, 60000.0 / 1001 }, { 18, 120000.0 / 1001 } };
        if (m_scene.timeMode == 14) {
            const double custom = number(p, "CustomFrameRate", -1);
            if (custom > 0 && std::isfinite(custom))
                m_scene.fps = custom;
            else
                m_doc.fail(*g, "TimeMode 14 (custom) needs a CustomFrameRate above 0, found "
                    + std::to_string(custom));
        } else if (const auto it = kRates.find(m_scene.timeMode); it != kRates.end()) {
            m_scene.fps = it->second;
        } else {
            m_doc.fail(*g, "expected a TimeMode 0–18, found " + std::to_string(m_scene.timeMode));
        }
        if (m_scene.fps < 1.0 / kMaxFrameTime || m_scene.fps > 1.0 / kMinFrameTime)
            m_doc.fail(*g, "expected a frame rate from 0.1 to 10,000 fps, found "
                + std::to_string(m_scene.fps));
    }

    // Properties70 of the "FbxNode" template: defaults for every Model (FBX 7).
    void readTemplate(const Node& root)
    {
        const Node* defs = root.child("Definitions");
        if (!defs)
            return;
        for (const Node& ot : defs->children)
            if (ot.name == "ObjectType" && !ot.props.empty() && ot.props[0].s == "Model")
                for (const Node& pt : ot.children)
                    if (pt.name == "PropertyTemplate")
                        m_template = pt.child("Properties70");
    }

    Model readModel(const Node& obj, const std::string& rawName, const std::string& type)
    {
        Model m;
        m.name = cleanName(rawName);
        m.type = type;
        const std::string lt = lower(type);
        m.bone = lt == "limbnode" || lt == "limb" || lt == "root";
        const Node* own = propertiesOf(obj);
        auto v3 = [&](std::string_view prop, const Vec3& def) {
            return vec(own, prop, vec(m_template, prop, def, obj), obj);
        };
        auto num = [&](std::string_view prop, double def) {
            return number(own, prop, number(m_template, prop, def));
        };
        m.t = v3("Lcl Translation", Vec3::Zero());
        m.r = v3("Lcl Rotation", Vec3::Zero());
        m.s = v3("Lcl Scaling", Vec3::Ones());
        m.preRotation = v3("PreRotation", Vec3::Zero());
        m.postRotation = v3("PostRotation", Vec3::Zero());
        m.rotationOffset = v3("RotationOffset", Vec3::Zero());
        m.rotationPivot = v3("RotationPivot", Vec3::Zero());
        m.scalingOffset = v3("ScalingOffset", Vec3::Zero());
        m.scalingPivot = v3("ScalingPivot", Vec3::Zero());
        m.rotationOrder = enumValue(num("RotationOrder", 0));
        if (m.rotationOrder < 0 || m.rotationOrder > 6)
            m_doc.fail(obj, "model '" + m.name + "': expected RotationOrder 0–6, found "
                + std::to_string(m.rotationOrder));
        m.inheritType = enumValue(num("InheritType", 1));
        if (m.inheritType < 0 || m.inheritType > 2)
            m.inheritType = 1;
        if (static_cast<int>(m_scene.models.size()) >= m_limits.maxJoints * 16)
            m_doc.fail(obj, "expected at most " + std::to_string(m_limits.maxJoints * 16)
                + " models");
        return m;
    }

    void checkCurve(const Curve& c, const Node& at)
    {
        if (c.times.size() != c.values.size())
            m_doc.fail(at, "curve has " + std::to_string(c.times.size()) + " key times but "
                + std::to_string(c.values.size()) + " values");
        for (std::size_t k = 0; k < c.times.size(); ++k) {
            if (!std::isfinite(c.times[k]) || !std::isfinite(c.values[k]))
                m_doc.fail(at, "curve key " + std::to_string(k) + ": expected finite numbers");
            if (k > 0 && c.times[k] < c.times[k - 1])
                m_doc.fail(at, "curve key " + std::to_string(k)
                    + ": expected key times in increasing order");
        }
        if (m_keyCount + c.times.size() > static_cast<std::uint64_t>(m_limits.maxValues))
            m_doc.fail(at, "too many curve keys");
    }

    int addCurve(Curve c, const Node& at)
    {
        checkCurve(c, at);
        c.constant.resize(c.times.size(), 0);
        m_keyCount += c.times.size();
        m_scene.curves.push_back(std::move(c));
        return static_cast<int>(m_scene.curves.size()) - 1;
    }

    // ---- FBX 7 -------------------------------------------------------------------------------
    void readModern(const Node& objects, const Node* connections)
    {
        std::unordered_map<std::int64_t, int> modelOf, curveOf, stackOf;
        std::unordered_map<std::int64_t, const Node*> layerObj, curveNodeObj;
        std::vector<const Node*> stackObjs;
        for (const Node& o : objects.children) {
            if (o.props.empty() || o.props[0].kind != Value::Int)
                continue;
            const std::int64_t id = o.props[0].i;
            const std::string raw = o.props.size() > 1 ? o.props[1].s : std::string();
            if (o.name == "Model") {
                modelOf[id] = static_cast<int>(m_scene.models.size());
                m_scene.models.push_back(
                    readModel(o, raw, o.props.size() > 2 ? o.props[2].s : std::string()));
            } else if (o.name == "AnimationStack") {
                stackOf[id] = static_cast<int>(m_scene.takes.size());
                TakeData take;
                take.name = cleanName(raw);
                const Node* p = propertiesOf(o);
                std::size_t n = 0;
                const bool haveStart = findProperty(p, "LocalStart", n) != nullptr;
                const bool haveStop = findProperty(p, "LocalStop", n) != nullptr;
                take.start = number(p, "LocalStart", 0) / kTicksPerSecond;
                take.stop = number(p, "LocalStop", 0) / kTicksPerSecond;
                take.haveRange = (haveStart || haveStop) && take.stop > take.start;
                m_scene.takes.push_back(take);
            } else if (o.name == "AnimationLayer") {
                layerObj[id] = &o;
            } else if (o.name == "AnimationCurveNode") {
                curveNodeObj[id] = &o;
            } else if (o.name == "AnimationCurve") {
                Curve c;
                const Node* kt = o.child("KeyTime");
                const Node* kv = o.child("KeyValueFloat");
                if (!kv)
                    kv = o.child("KeyValueDouble");
                if (!kt || !kv)
                    m_doc.fail(o, "AnimationCurve: expected KeyTime and KeyValueFloat arrays");
                c.times = m_doc.numbers(*kt);
                for (double& t : c.times)
                    t /= kTicksPerSecond;
                c.values = m_doc.numbers(*kv);
                const int index = addCurve(std::move(c), o);
                // Constant keys: KeyAttrFlags (bit 0x2) shared by KeyAttrRefCount keys each.
                const Node* fl = o.child("KeyAttrFlags");
                const Node* rc = o.child("KeyAttrRefCount");
                if (fl && rc) {
                    const std::vector<double> flags = m_doc.numbers(*fl);
                    const std::vector<double> refs = m_doc.numbers(*rc);
                    Curve& cv = m_scene.curves[static_cast<std::size_t>(index)];
                    std::size_t key = 0;
                    for (std::size_t a = 0; a < flags.size() && a < refs.size(); ++a) {
                        const bool constant = (enumValue(std::fmod(flags[a], 65536.0)) & 0x2) != 0;
                        const double nref = std::clamp(refs[a], 0.0, 1e12);
                        for (double k = 0; k < nref && key < cv.constant.size(); ++k, ++key)
                            cv.constant[key] = constant;
                    }
                }
                curveOf[id] = index;
            }
        }
        if (!connections)
            m_doc.fail(objects, "expected a 'Connections' section, found none");
        // Curve node -> (model, property), curve -> (curve node, axis), layer -> stack.
        std::unordered_map<std::int64_t, std::pair<int, int>> nodeTarget;
        std::unordered_map<std::int64_t, std::int64_t> nodeLayer, layerStack;
        std::vector<std::tuple<std::int64_t, std::int64_t, int>> curveLinks;
        for (const Node& c : connections->children) {
            if (c.name != "C" || c.props.size() < 3 || c.props[1].kind != Value::Int
                || c.props[2].kind != Value::Int)
                continue;
            const std::string& kind = c.props[0].s;
            const std::int64_t child = c.props[1].i, parent = c.props[2].i;
            const std::string prop = c.props.size() > 3 ? c.props[3].s : std::string();
            if (kind == "OO") {
                const auto mc = modelOf.find(child);
                const auto mp = modelOf.find(parent);
                if (mc != modelOf.end() && mp != modelOf.end()) {
                    Model& m = m_scene.models[static_cast<std::size_t>(mc->second)];
                    if (m.parent >= 0 && m.parent != mp->second)
                        m_doc.fail(c, "model '" + m.name + "': expected one parent, found two");
                    m.parent = mp->second;
                } else if (curveNodeObj.count(child) && layerObj.count(parent)) {
                    nodeLayer[child] = parent;
                } else if (layerObj.count(child) && stackOf.count(parent)) {
                    layerStack[child] = parent;
                } else if (mc != modelOf.end()) {
                    // A model under a non-model (e.g. a NodeAttribute): ignored.
                }
            } else if (kind == "OP") {
                if (curveNodeObj.count(child) && modelOf.count(parent)) {
                    const int p = prop == "Lcl Translation" ? kT
                        : prop == "Lcl Rotation"            ? kR
                        : prop == "Lcl Scaling"             ? kS
                                                            : -1;
                    if (p >= 0)
                        nodeTarget[child] = { modelOf[parent], p };
                } else if (curveOf.count(child) && curveNodeObj.count(parent)) {
                    const int axis = prop == "d|X" ? 0 : prop == "d|Y" ? 1 : prop == "d|Z" ? 2 : -1;
                    if (axis >= 0)
                        curveLinks.emplace_back(child, parent, axis);
                }
            }
        }
        // Node attributes of type LimbNode mark bones too (some exporters type the Model Null).
        for (auto& [layer, stack] : layerStack)
            ++m_scene.takes[static_cast<std::size_t>(stackOf[stack])].layers;
        std::set<std::int64_t> firstLayers; // per stack, its first layer in file order
        for (const Node& o : objects.children)
            if (o.name == "AnimationLayer" && !o.props.empty() && layerStack.count(o.props[0].i)) {
                const std::int64_t stack = layerStack[o.props[0].i];
                bool seen = false;
                for (std::int64_t l : firstLayers)
                    seen = seen || layerStack[l] == stack;
                if (!seen)
                    firstLayers.insert(o.props[0].i);
            }
        for (auto& [node, target] : nodeTarget) {
            const auto nl = nodeLayer.find(node);
            if (nl == nodeLayer.end() || !firstLayers.count(nl->second))
                continue;
            TakeData& take
                = m_scene.takes[static_cast<std::size_t>(stackOf[layerStack[nl->second]])];
            const Model& m = m_scene.models[static_cast<std::size_t>(target.first)];
            if (!take.channels.count(target.first)) {
                // Every axis without a curve keeps the model's static value.
                take.channels[target.first].fill(-1);
                auto& def = take.defaults[target.first];
                for (int p = 0; p < 3; ++p)
                    for (int a = 0; a < 3; ++a)
                        def[static_cast<std::size_t>(p * 3 + a)]
                            = (p == kT ? m.t : p == kR ? m.r : m.s)[a];
            }
            auto& def = take.defaults[target.first];
            const Vec3 stat = target.second == kT ? m.t : target.second == kR ? m.r : m.s;
            const Node* p = propertiesOf(*curveNodeObj[node]);
            for (int a = 0; a < 3; ++a)
                def[static_cast<std::size_t>(target.second * 3 + a)]
                    = number(p, a == 0 ? "d|X" : a == 1 ? "d|Y" : "d|Z", stat[a]);
        }
        for (const auto& [curve, node, axis] : curveLinks) {
            const auto nt = nodeTarget.find(node);
            const auto nl = nodeLayer.find(node);
            if (nt == nodeTarget.end() || nl == nodeLayer.end() || !firstLayers.count(nl->second))
                continue;
            TakeData& take
                = m_scene.takes[static_cast<std::size_t>(stackOf[layerStack[nl->second]])];
            take.channels[nt->second.first][static_cast<std::size_t>(nt->second.second * 3 + axis)]
                = curveOf[curve];
        }
        for (TakeData& take : m_scene.takes)
            if (take.layers > 1)
                m_scene.warnings.push_back({ "fbx-layers",
                    "take '" + take.name + "' has " + std::to_string(take.layers)
                        + " animation layers; only the first is read",
                    0 });
    }

    // ---- FBX 6 -------------------------------------------------------------------------------
    void readLegacy(const Node& objects, const Node* connections, const Node* takes)
    {
        std::map<std::string, int> modelOf;
        for (const Node& o : objects.children) {
            if (o.name != "Model" || o.props.empty() || o.props[0].kind != Value::String)
                continue;
            modelOf[o.props[0].s] = static_cast<int>(m_scene.models.size());
            m_scene.models.push_back(
                readModel(o, o.props[0].s, o.props.size() > 1 ? o.props[1].s : std::string()));
        }
        if (connections)
            for (const Node& c : connections->children) {
                if (c.name != "Connect" || c.props.size() < 3 || c.props[0].s != "OO")
                    continue;
                const auto mc = modelOf.find(c.props[1].s);
                const auto mp = modelOf.find(c.props[2].s);
                if (mc == modelOf.end() || mp == modelOf.end())
                    continue;
                Model& m = m_scene.models[static_cast<std::size_t>(mc->second)];
                if (m.parent >= 0 && m.parent != mp->second)
                    m_doc.fail(c, "model '" + m.name + "': expected one parent, found two");
                m.parent = mp->second;
            }
        if (!takes)
            return;
        for (const Node& t : takes->children) {
            if (t.name != "Take")
                continue;
            TakeData take;
            take.name = t.props.empty() ? std::string() : t.props[0].s;
            take.layers = 1;
            const Node* lt = t.child("LocalTime");
            if (!lt)
                lt = t.child("ReferenceTime");
            if (lt && lt->props.size() >= 2 && lt->props[0].isNumber() && lt->props[1].isNumber()) {
                take.start = lt->props[0].number() / kTicksPerSecond;
                take.stop = lt->props[1].number() / kTicksPerSecond;
                take.haveRange = take.stop > take.start;
            }
            for (const Node& mn : t.children) {
                if (mn.name != "Model" || mn.props.empty())
                    continue;
                const auto mi = modelOf.find(mn.props[0].s);
                if (mi == modelOf.end())
                    continue;
                const Node* tr = nullptr;
                for (const Node& ch : mn.children)
                    if (ch.name == "Channel" && !ch.props.empty() && ch.props[0].s == "Transform")
                        tr = &ch;
                if (!tr)
                    continue;
                std::array<int, 9> ch;
                ch.fill(-1);
                std::array<double, 9> def {};
                const Model& m = m_scene.models[static_cast<std::size_t>(mi->second)];
                for (int p = 0; p < 3; ++p)
                    for (int a = 0; a < 3; ++a)
                        def[static_cast<std::size_t>(p * 3 + a)] = (p == 0 ? m.t : p == 1 ? m.r : m.s)[a];
                for (const Node& pc : tr->children) {
                    if (pc.name != "Channel" || pc.props.empty())
                        continue;
                    const std::string& pn = pc.props[0].s;
                    const int p = pn == "T" ? kT : pn == "R" ? kR : pn == "S" ? kS : -1;
                    if (p < 0)
                        continue;
                    for (const Node& ac : pc.children) {
                        if (ac.name != "Channel" || ac.props.empty())
                            continue;
                        const std::string& an = ac.props[0].s;
                        const int a = an == "X" ? 0 : an == "Y" ? 1 : an == "Z" ? 2 : -1;
                        if (a < 0)
                            continue;
                        const std::size_t slot = static_cast<std::size_t>(p * 3 + a);
                        if (const Node* d = ac.child("Default"))
                            if (!d->props.empty() && d->props[0].isNumber())
                                def[slot] = d->props[0].number();
                        if (const Node* k = ac.child("Key"))
                            ch[slot] = addCurve(legacyKeys(*k, ac.child("KeyCount")), *k);
                    }
                }
                take.channels[mi->second] = ch;
                take.defaults[mi->second] = def;
            }
            m_scene.takes.push_back(std::move(take));
        }
    }

    // "Key: t,v,flags…, t,v,flags…": flags are C (constant, then one letter), L (linear) or
    // U (cubic: a tangent letter — s/b with two slopes, t with three TCB numbers — then a
    // weight letter: r/l with one number, a with two, n with none).
    Curve legacyKeys(const Node& key, const Node* countNode)
    {
        Curve c;
        const auto& v = key.props;
        std::size_t i = 0;
        auto word = [&](std::size_t k) { return k < v.size() && v[k].kind == Value::Word; };
        auto skipNumbers = [&](int n) {
            for (int k = 0; k < n && i < v.size() && v[i].isNumber(); ++k)
                ++i;
        };
        while (i < v.size()) {
            if (!v[i].isNumber() || i + 1 >= v.size() || !v[i + 1].isNumber())
                m_doc.fail(key, "Key: expected 'time,value' at value " + std::to_string(i + 1));
            c.times.push_back(v[i].number() / kTicksPerSecond);
            c.values.push_back(v[i + 1].number());
            i += 2;
            char constant = 0;
            if (word(i)) {
                const std::string f = v[i++].s;
                if (f == "C") {
                    constant = 1;
                    if (word(i))
                        ++i;
                } else if (f == "U") {
                    if (word(i)) {
                        const std::string tangent = v[i++].s;
                        skipNumbers(tangent == "s" || tangent == "b" ? 2 : tangent == "t" ? 3 : 0);
                    }
                    if (word(i)) {
                        const std::string weight = v[i++].s;
                        skipNumbers(weight == "a" ? 2 : weight == "r" || weight == "l" ? 1 : 0);
                    }
                }
            }
            c.constant.push_back(constant);
        }
        if (countNode && !countNode->props.empty() && countNode->props[0].isNumber()
            && countNode->props[0].number() != static_cast<double>(c.times.size()))
            m_doc.fail(key, "expected " + std::to_string(countNode->props[0].i)
                + " keys (KeyCount), found " + std::to_string(c.times.size()));
        checkCurve(c, key);
        return c;
    }

    void checkTree()
    {
        const int n = static_cast<int>(m_scene.models.size());
        for (int m = 0; m < n; ++m) {
            int p = m;
            for (int steps = 0; p >= 0; ++steps) {
                if (steps > m_limits.maxDepth)
                    m_doc.fail(0, "model '" + m_scene.models[static_cast<std::size_t>(m)].name
                        + "': expected at most " + std::to_string(m_limits.maxDepth)
                        + " levels of parents, found more (or a cycle)");
                p = m_scene.models[static_cast<std::size_t>(p)].parent;
            }
        }
    }

    const Document& m_doc;
    const ParseLimits& m_limits;
    Scene m_scene;
    const Node* m_template = nullptr;
    std::uint64_t m_keyCount = 0;
};

// ---------------------------------------------------------------------------------------------
// Evaluation: the FBX transform stack per model (FBX SDK, "Computing transformation matrix"):
//   L = T · Roff · Rp · Rpre · R · Rpost⁻¹ · Rp⁻¹ · Soff · Sp · S · Sp⁻¹
// with R from the Euler angles in the node's RotationOrder and Rpre/Rpost always XYZ. The world
// position is the parent's world transform applied to L's translation; the world rotation is
// R_parent · Rpre · R · Rpost⁻¹; scale is carried per axis with InheritType (1 RSrs: the parent's
// scale applies; 2 Rrs, Maya's segment scale compensation: the parent's own scale does not).

Mat3 axisRotation(int axis, double degrees)
{
    return Eigen::AngleAxisd(degrees * kDeg, Vec3::Unit(axis)).toRotationMatrix();
}

// RotationOrder 0 XYZ … 5 ZYX: "XYZ" turns about X first, so R = Rz · Ry · Rx.
Mat3 eulerMatrix(const Vec3& deg, int order)
{
    static constexpr int kAxes[6][3] = { { 0, 1, 2 }, { 0, 2, 1 }, { 1, 2, 0 }, { 1, 0, 2 },
        { 2, 0, 1 }, { 2, 1, 0 } };
    const int* a = kAxes[order >= 0 && order < 6 ? order : 0];
    return axisRotation(a[2], deg[a[2]]) * axisRotation(a[1], deg[a[1]])
        * axisRotation(a[0], deg[a[0]]);
}

struct World {
    Mat3 rotation = Mat3::Identity();
    Vec3 scale = Vec3::Ones();
    Vec3 position = Vec3::Zero();
};


// `needed`: the models to evaluate (the skeleton and the nodes above it), or null for all.
void evaluate(const Scene& scene, const TakeData* take, double t, std::vector<World>& world,
    const std::vector<char>* needed = nullptr)
{
    world.resize(scene.models.size());
    for (const int mi : scene.order) {
        const std::size_t m = static_cast<std::size_t>(mi);
        if (needed && !(*needed)[m])
            continue;
        const Model& md = scene.models[m];
        Vec3 trs[3] = { md.t, md.r, md.s };
        if (take) {
            const auto it = take->channels.find(static_cast<int>(m));
            if (it != take->channels.end()) {
                const auto& def = take->defaults.at(static_cast<int>(m));
                for (std::size_t k = 0; k < 9; ++k) {
                    const int c = it->second[k];
                    trs[k / 3][static_cast<int>(k % 3)] = c >= 0
                        ? scene.curves[static_cast<std::size_t>(c)].at(t)
                        : def[k];
                }
            }
        }
        const Mat3 r = eulerMatrix(trs[1], md.rotationOrder);
        const Mat3 pre = eulerMatrix(md.preRotation, 0);
        const Mat3 post = eulerMatrix(md.postRotation, 0);
        const Mat3 lr = pre * r * post.transpose();
        // Translation part of L: T + Roff + Rp + lr·(−Rp + Soff + Sp + S·(−Sp)).
        const Vec3 s = trs[2];
        const Vec3 local = trs[0] + md.rotationOffset + md.rotationPivot
            + lr * (-md.rotationPivot + md.scalingOffset + md.scalingPivot
                       - s.cwiseProduct(md.scalingPivot));
        World& w = world[m];
        if (md.parent < 0) {
            w.rotation = lr;
            w.scale = s;
            w.position = local;
        } else {
            const World& pw = world[static_cast<std::size_t>(md.parent)];
            w.position = pw.position + pw.rotation * pw.scale.cwiseProduct(local);
            w.rotation = pw.rotation * lr;
            Vec3 inherited = pw.scale;
            if (md.inheritType == 2) {
                const Vec3 ps = scene.models[static_cast<std::size_t>(md.parent)].s;
                for (int a = 0; a < 3; ++a)
                    inherited[a] = ps[a] != 0 ? inherited[a] / ps[a] : inherited[a];
            }
            w.scale = inherited.cwiseProduct(s);
        }
    }
}

bool takeAnimates(const Scene& scene, const TakeData& take, const std::vector<char>& inSkeleton)
{
    for (const auto& [model, ch] : take.channels) {
        if (!inSkeleton[static_cast<std::size_t>(model)])
            continue;
        for (int c : ch)
            if (c >= 0 && !scene.curves[static_cast<std::size_t>(c)].times.empty())
                return true;
    }
    return false;
}

struct Selection {
    std::vector<char> inSet;
    std::vector<int> order; // models in depth-first order
    std::vector<int> parentJoint;
    bool synthetic = false;
};

// The skeleton: the bones (LimbNode, Limb, Root) and the nodes between them; a file without
// bones (a posed mesh) uses every model. Several top nodes hang from a joint "root".
Selection selectSkeleton(const Scene& scene)
{
    const std::size_t n = scene.models.size();
    Selection sel;
    sel.inSet.assign(n, 0);
    bool anyBone = false;
    for (std::size_t m = 0; m < n; ++m)
        anyBone = anyBone || scene.models[m].bone;
    for (std::size_t m = 0; m < n; ++m) {
        const std::string t = lower(scene.models[m].type);
        sel.inSet[m] = anyBone ? scene.models[m].bone
                               : t != "camera" && t != "light" && t != "cameraswitcher";
    }
    for (std::size_t m = 0; m < n; ++m) {
        if (!sel.inSet[m])
            continue;
        std::vector<int> path;
        int p = scene.models[m].parent;
        while (p >= 0 && !sel.inSet[static_cast<std::size_t>(p)]) {
            path.push_back(p);
            p = scene.models[static_cast<std::size_t>(p)].parent;
        }
        if (p >= 0)
            for (int q : path)
                sel.inSet[static_cast<std::size_t>(q)] = 1;
    }
    std::vector<std::vector<int>> children(n);
    std::vector<int> tops;
    for (std::size_t m = 0; m < n; ++m) {
        if (!sel.inSet[m])
            continue;
        const int p = scene.models[m].parent;
        if (p >= 0 && sel.inSet[static_cast<std::size_t>(p)])
            children[static_cast<std::size_t>(p)].push_back(static_cast<int>(m));
        else
            tops.push_back(static_cast<int>(m));
    }
    sel.synthetic = tops.size() > 1;
    std::vector<int> jointOf(n, -1);
    for (int top : tops) {
        std::vector<int> stack { top };
        while (!stack.empty()) {
            const int m = stack.back();
            stack.pop_back();
            const int p = scene.models[static_cast<std::size_t>(m)].parent;
            const int pj = m == top ? (sel.synthetic ? 0 : -1) : jointOf[static_cast<std::size_t>(p)];
            jointOf[static_cast<std::size_t>(m)]
                = static_cast<int>(sel.order.size()) + (sel.synthetic ? 1 : 0);
            sel.order.push_back(m);
            sel.parentJoint.push_back(pj);
            const auto& kids = children[static_cast<std::size_t>(m)];
            for (auto it = kids.rbegin(); it != kids.rend(); ++it)
                stack.push_back(*it);
        }
    }
    return sel;
}

std::string axisName(int axis, int sign)
{
    return std::string(sign < 0 ? "−" : "+") + static_cast<char>('X' + axis);
}

} // namespace

std::pair<std::string, std::string> splitFbxReference(const std::string& reference)
{
    const auto hash = reference.rfind('#');
    if (hash == std::string::npos)
        return { reference, {} };
    const std::string file = reference.substr(0, hash);
    if (lower(std::filesystem::path(file).extension().string()) != ".fbx")
        return { reference, {} };
    return { file, reference.substr(hash + 1) };
}

namespace {

struct Loaded {
    Scene scene;
    Selection selection;
    std::vector<FbxTake> takes;
    int version = 0;
    bool binary = false;
};

Loaded readScene(std::string_view bytes, const std::string& name, const ParseLimits& limits)
{
    const Document doc(bytes, name, limits);
    Loaded out;
    out.binary = doc.binary();
    out.version = doc.version();
    if (!doc.binary())
        if (const Node* h = doc.root().child("FBXHeaderExtension"))
            if (const Node* v = h->child("FBXVersion"))
                if (!v->props.empty() && v->props[0].isNumber())
                    out.version = enumValue(v->props[0].number());
    out.scene = SceneReader(doc, limits).read();
    out.selection = selectSkeleton(out.scene);
    if (out.selection.order.empty())
        throw ParseError(name, 0, 0, "expected bones or other models to read a skeleton from, "
                                     "found no Model objects");
    for (const TakeData& t : out.scene.takes) {
        FbxTake info;
        info.name = t.name;
        info.animated = takeAnimates(out.scene, t, out.selection.inSet);
        double start = t.start, stop = t.stop;
        if (!t.haveRange)
            for (const auto& [m, ch] : t.channels)
                for (int c : ch)
                    if (c >= 0 && !out.scene.curves[static_cast<std::size_t>(c)].times.empty()) {
                        stop = std::max(stop, out.scene.curves[static_cast<std::size_t>(c)].times.back());
                        start = std::min(start, out.scene.curves[static_cast<std::size_t>(c)].times.front());
                    }
        const double span = (stop - start) * out.scene.fps;
        if (!(span >= 0 && span < static_cast<double>(limits.maxValues)))
            throw ParseError(name, 0, 0, "take '" + t.name + "' spans "
                + std::to_string(stop - start) + " s: expected a non-negative span with fewer than "
                + std::to_string(limits.maxValues) + " frames");
        info.frames = static_cast<int>(std::llround(span)) + 1;
        out.takes.push_back(info);
    }
    return out;
}

} // namespace

Clip parseFbx(std::string_view bytes, const std::string& name, const std::string& take,
    const ParseLimits& limits)
{
    Loaded loaded = readScene(bytes, name, limits);
    const Scene& scene = loaded.scene;
    const Selection& sel = loaded.selection;
    Warnings warnings = scene.warnings;

    // The take: by name, by index, or the first with curves.
    int chosen = -1;
    const int takeCount = static_cast<int>(scene.takes.size());
    if (!take.empty()) {
        for (int t = 0; t < takeCount && chosen < 0; ++t)
            if (scene.takes[static_cast<std::size_t>(t)].name == take)
                chosen = t;
        if (chosen < 0 && take.size() < 9
            && std::all_of(take.begin(), take.end(), [](char c) { return c >= '0' && c <= '9'; })
            && std::stoi(take) < takeCount)
            chosen = std::stoi(take);
        if (chosen < 0) {
            std::string names;
            for (const TakeData& t : scene.takes)
                names += (names.empty() ? "" : ", ") + ("'" + t.name + "'");
            throw ParseError(name, 0, 0, "expected a take named or numbered '" + take
                + "', found " + (names.empty() ? std::string("no takes") : names));
        }
    } else {
        for (int t = 0; t < takeCount && chosen < 0; ++t)
            if (loaded.takes[static_cast<std::size_t>(t)].animated)
                chosen = t;
    }
    const TakeData* td = chosen >= 0 ? &scene.takes[static_cast<std::size_t>(chosen)] : nullptr;
    int frames = 1;
    double start = 0;
    if (!td || !loaded.takes[static_cast<std::size_t>(chosen)].animated) {
        warnings.push_back({ "fbx-no-animation",
            td ? "take '" + td->name + "' has no curves on the skeleton: one frame of the rest pose"
               : std::string("the file has no animated take: one frame of the rest pose"),
            0 });
    } else {
        frames = loaded.takes[static_cast<std::size_t>(chosen)].frames;
        start = td->start;
        if (!td->haveRange) {
            start = 1e300;
            for (const auto& [m, ch] : td->channels)
                for (int c : ch)
                    if (c >= 0 && !scene.curves[static_cast<std::size_t>(c)].times.empty())
                        start = std::min(start, scene.curves[static_cast<std::size_t>(c)].times.front());
            start = std::min(start, 0.0);
        }
    }

    // Joints and their rest pose (the models' own properties, no animation).
    const std::size_t jointCount = sel.order.size() + (sel.synthetic ? 1 : 0);
    if (jointCount > static_cast<std::size_t>(limits.maxJoints))
        throw ParseError(name, 0, 0, "expected at most " + std::to_string(limits.maxJoints)
            + " joints, found " + std::to_string(jointCount));
    std::vector<char> needed = sel.inSet; // the skeleton and every node above it
    for (std::size_t m = 0; m < needed.size(); ++m)
        if (sel.inSet[m])
            for (int p = scene.models[m].parent; p >= 0 && !needed[static_cast<std::size_t>(p)];
                 p = scene.models[static_cast<std::size_t>(p)].parent)
                needed[static_cast<std::size_t>(p)] = 1;
    std::vector<World> rest, now;
    evaluate(scene, nullptr, 0, rest, &needed);
    const int base = sel.synthetic ? 1 : 0;
    // Skeleton expressed relative to the rest pose (as the glTF reader does): offsets are rest
    // world differences, channels hold G_parentᵀ·G_j with G_j = R_j(t)·R_j(rest)ᵀ, so that FK
    // gives the FBX world positions at every frame (exact for rigid joints and constant uniform
    // scale; non-uniform or animated scale is warned about).
    std::vector<char> moves(sel.order.size(), 0);
    if (td)
        for (std::size_t k = 0; k < sel.order.size(); ++k) {
            const auto it = td->channels.find(sel.order[k]);
            if (it == td->channels.end())
                continue;
            for (int a = 0; a < 3; ++a) {
                const int c = it->second[static_cast<std::size_t>(kT * 3 + a)];
                if (c >= 0) {
                    const Curve& cv = scene.curves[static_cast<std::size_t>(c)];
                    for (double v : cv.values)
                        if (std::abs(v - scene.models[static_cast<std::size_t>(sel.order[k])].t[a])
                            > 1e-6 * (1 + std::abs(v)))
                            moves[k] = 1;
                }
            }
        }
    bool nonUniform = false;
    for (std::size_t k = 0; k < sel.order.size(); ++k) {
        const Vec3& s = rest[static_cast<std::size_t>(sel.order[k])].scale;
        nonUniform = nonUniform || std::abs(s.x() - s.y()) > 1e-4 * std::abs(s.x())
            || std::abs(s.x() - s.z()) > 1e-4 * std::abs(s.x());
    }

    Clip clip;
    clip.format = ClipFormat::Fbx;
    clip.lengthUnitToMetres = scene.unitScale * 0.01; // UnitScaleFactor: centimetres per unit
    std::set<std::string> used;
    if (sel.synthetic) {
        clip.skeleton.addJoint("root", -1, Vec3::Zero(),
            { Channel::Xposition, Channel::Yposition, Channel::Zposition });
        used.insert("root");
    }
    std::vector<char> positionChannels(sel.order.size(), 0);
    for (std::size_t k = 0; k < sel.order.size(); ++k) {
        const int m = sel.order[k];
        const Model& md = scene.models[static_cast<std::size_t>(m)];
        const int pj = sel.parentJoint[k];
        std::string jname = md.name.empty() ? "node" + std::to_string(m) : md.name;
        if (used.count(jname))
            jname += "_" + std::to_string(m);
        used.insert(jname);
        const Vec3 p = rest[static_cast<std::size_t>(m)].position;
        const Vec3 offset = pj >= base && pj >= 0
            ? Vec3(p - rest[static_cast<std::size_t>(sel.order[static_cast<std::size_t>(pj - base)])].position)
            : p;
        bool hasChildren = false;
        for (std::size_t q = k + 1; q < sel.order.size() && !hasChildren; ++q)
            hasChildren = sel.parentJoint[q] == static_cast<int>(k) + base;
        const std::string ln = lower(jname);
        const bool end = !hasChildren && ln.size() > 3 && ln.compare(ln.size() - 3, 3, "end") == 0
            && !(td && td->channels.count(m));
        positionChannels[k] = !end && (pj < 0 || pj < base || moves[k]);
        if (pj == 0 && sel.synthetic)
            positionChannels[k] = !end;
        std::vector<Channel> ch;
        if (positionChannels[k])
            ch = { Channel::Xposition, Channel::Yposition, Channel::Zposition };
        if (!end) {
            ch.push_back(Channel::Zrotation);
            ch.push_back(Channel::Yrotation);
            ch.push_back(Channel::Xrotation);
        }
        clip.skeleton.addJoint(jname, pj, offset, ch, end);
    }
    const std::int64_t columns = clip.skeleton.channelCount();
    if (static_cast<std::int64_t>(frames) * columns > limits.maxValues)
        throw ParseError(name, 0, 0, "expected at most " + std::to_string(limits.maxValues)
            + " values, the take needs " + std::to_string(std::int64_t(frames) * columns));
    clip.motion.frameTime = 1.0 / scene.fps;
    clip.motion.values.resize(frames, columns);
    std::vector<Vec3> previous(sel.order.size(), Vec3::Zero());
    std::vector<Mat3> g(sel.order.size());
    bool scaleMoves = false;
    for (int f = 0; f < frames; ++f) {
        evaluate(scene, td, start + f / scene.fps, now, &needed);
        float* row = clip.motion.values.row(f).data();
        for (std::size_t k = 0; k < sel.order.size(); ++k) {
            const std::size_t m = static_cast<std::size_t>(sel.order[k]);
            const int joint = static_cast<int>(k) + base;
            const int pj = sel.parentJoint[k];
            const bool hasParent = pj >= base;
            const std::size_t pk = hasParent ? static_cast<std::size_t>(pj - base) : 0;
            g[k] = now[m].rotation * rest[m].rotation.transpose();
            float* v = row + clip.skeleton.firstChannel[static_cast<std::size_t>(joint)];
            const Mat3 gp = hasParent ? g[pk] : Mat3::Identity();
            if (positionChannels[k]) {
                const Vec3 pos = hasParent
                    ? Vec3(gp.transpose() * (now[m].position - now[static_cast<std::size_t>(sel.order[pk])].position))
                    : now[m].position;
                for (int a = 0; a < 3; ++a) {
                    if (!std::isfinite(pos[a]) || std::abs(pos[a]) > 1e30)
                        throw ParseError(name, 0, 0, "model '" + scene.models[m].name
                            + "': position at frame " + std::to_string(f) + " is out of range");
                    *v++ = static_cast<float>(pos[a]);
                }
            }
            if (!clip.skeleton.endSite[static_cast<std::size_t>(joint)]) {
                const Vec3 e = zyxDegreesNear(gp.transpose() * g[k], previous[k], f > 0);
                previous[k] = e;
                for (int a = 0; a < 3; ++a)
                    *v++ = std::isfinite(e[a]) ? static_cast<float>(e[a]) : 0.0f;
            }
        }
        if (sel.synthetic)
            for (int a = 0; a < 3; ++a)
                row[a] = 0.0f;
        for (std::size_t k = 0; k < sel.order.size() && !scaleMoves; ++k) {
            const std::size_t m = static_cast<std::size_t>(sel.order[k]);
            scaleMoves = (now[m].scale - rest[m].scale).cwiseAbs().maxCoeff()
                > 1e-4 * rest[m].scale.cwiseAbs().maxCoeff();
        }
    }
    if (nonUniform || scaleMoves)
        warnings.push_back({ "fbx-scale",
            std::string(nonUniform ? "non-uniform" : "animated")
                + " node scale: joint positions follow translations and rotations only",
            0 });

    // What Clip ▸ Info shows about the file.
    std::string takes;
    for (const FbxTake& t : loaded.takes)
        takes += (takes.empty() ? "" : ", ") + ("'" + t.name + "'")
            + (t.animated ? " (" + std::to_string(t.frames) + " frames)" : " (no curves)");
    clip.facts.push_back({ "Format",
        std::string("FBX ") + std::to_string(loaded.version) + (loaded.binary ? " binary" : " ASCII") });
    clip.facts.push_back({ "Takes", takes.empty() ? std::string("none") : takes });
    if (td)
        clip.facts.push_back({ "Take read", td->name });
    char unit[64];
    std::snprintf(unit, sizeof unit, "UnitScaleFactor %g (1 unit = %g cm)", scene.unitScale,
        scene.unitScale);
    clip.facts.push_back({ "File unit", unit });
    clip.facts.push_back({ "File up axis", axisName(scene.upAxis, scene.upSign) + " (UpAxis "
            + std::to_string(scene.upAxis) + ")" });
    clip.path = name;
    clip.warnings = std::move(warnings);
    return clip;
}

Clip loadFbx(const std::string& path, const std::string& take, const ParseLimits& limits)
{
    const std::string bytes = readRegularFile(path);
    Clip clip = parseFbx(bytes, path, take, limits);
    clip.path = take.empty() ? path : path + "#" + take;
    return clip;
}

std::vector<FbxNodeWorld> fbxWorldTransforms(
    std::string_view bytes, const std::string& name, double seconds, const std::string& take)
{
    const Loaded loaded = readScene(bytes, name, {});
    const TakeData* td = nullptr;
    for (const TakeData& t : loaded.scene.takes)
        if (!take.empty() && t.name == take)
            td = &t;
    if (!take.empty() && !td)
        throw ParseError(name, 0, 0, "expected a take named '" + take + "'");
    std::vector<World> world;
    evaluate(loaded.scene, td, seconds, world);
    std::vector<FbxNodeWorld> out;
    for (std::size_t m = 0; m < world.size(); ++m)
        out.push_back({ loaded.scene.models[m].name, loaded.scene.models[m].type, world[m].rotation,
            world[m].position, world[m].scale });
    return out;
}

std::vector<FbxTake> fbxTakes(const std::string& path)
{
    const std::string bytes = readRegularFile(path);
    return readScene(bytes, path, {}).takes;
}

} // namespace keypose
