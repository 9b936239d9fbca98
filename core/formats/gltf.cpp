#include "core/formats/gltf.h"

#include "core/kinematics/forward_kinematics.h"

#include "core/formats/safe_open.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

// Own parser on nlohmann_json (already a dependency) rather than Debian's libtinygltf-dev 2.7:
// tinygltf decodes every image through stb_image (attack surface and time we do not need for a
// skeleton and its animation), loads every buffer, and reports errors as free text without the
// accessor / byte offset this project's errors carry. Here only the animation's accessors and
// the skin's nodes are read, each bounds-checked against its bufferView and buffer.

namespace keypose {
namespace {

using nlohmann::json;
using Quat = Eigen::Quaterniond;
using Vec3 = Eigen::Vector3d;

constexpr std::uint32_t kGlbMagic = 0x46546C67; // "glTF"
constexpr std::uint32_t kChunkJson = 0x4E4F534A;
constexpr std::uint32_t kChunkBin = 0x004E4942;
constexpr double kIrregularRate = 60.0; // frames per second when the keys are not evenly spaced
constexpr double kMinKeyRate = 10.0; // evenly spaced keys sparser than this: use 60 fps

std::uint32_t le32(const unsigned char* p)
{
    return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16
        | std::uint32_t(p[3]) << 24;
}

std::string lowerExt(const std::string& path)
{
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

std::string decodeBase64(std::string_view s, bool& ok)
{
    auto value = [](char c) -> int {
        if (c >= 'A' && c <= 'Z')
            return c - 'A';
        if (c >= 'a' && c <= 'z')
            return c - 'a' + 26;
        if (c >= '0' && c <= '9')
            return c - '0' + 52;
        if (c == '+' || c == '-')
            return 62;
        if (c == '/' || c == '_')
            return 63;
        return -1;
    };
    std::string out;
    out.reserve(s.size() / 4 * 3);
    std::uint32_t acc = 0;
    int bits = 0;
    ok = true;
    for (char c : s) {
        if (c == '=')
            break;
        const int v = value(c);
        if (v < 0) {
            ok = false;
            return {};
        }
        acc = (acc << 6) | static_cast<std::uint32_t>(v);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out.push_back(static_cast<char>((acc >> bits) & 0xFF));
        }
    }
    return out;
}

std::string percentDecode(const std::string& s)
{
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1]))
            && std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
            out.push_back(static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16)));
            i += 2;
        } else {
            out.push_back(s[i]);
        }
    }
    return out;
}

// One glTF document: its JSON and the bytes of each buffer, read on demand.
class Document {
public:
    Document(std::string_view bytes, std::string name, std::string baseDir, bool requireGlb)
        : m_name(std::move(name))
        , m_baseDir(std::move(baseDir))
    {
        const bool glb = bytes.size() >= 4 && le32(ubytes(bytes)) == kGlbMagic;
        if (requireGlb && !glb) {
            std::string found;
            for (std::size_t i = 0; i < std::min<std::size_t>(4, bytes.size()); ++i) {
                const unsigned char c = static_cast<unsigned char>(bytes[i]);
                found += std::isprint(c) ? std::string(1, static_cast<char>(c)) : "?";
            }
            fail("byte 0: expected the GLB magic 'glTF', found '" + found + "'");
        }
        if (glb)
            readGlb(bytes);
        else
            parseJson(bytes, 0);
        if (!m_json.is_object())
            fail("expected a JSON object at the top level");
        const json* asset = member(m_json, "asset");
        if (!asset || !asset->is_object())
            fail("expected an \"asset\" object (is this a glTF file?)");
        const json* version = member(*asset, "version");
        if (!version || !version->is_string() || version->get<std::string>().rfind("2.", 0) != 0)
            fail("asset.version: expected glTF version \"2.x\"");
    }

    [[noreturn]] void fail(const std::string& message) const
    {
        throw ParseError(m_name, 0, 0, message);
    }

    const json& root() const { return m_json; }
    const std::string& name() const { return m_name; }

    static const json* member(const json& object, const char* key)
    {
        if (!object.is_object())
            return nullptr;
        const auto it = object.find(key);
        return it == object.end() ? nullptr : &*it;
    }

    // `array`[index] as an object, or an error naming "what index".
    const json& item(const char* array, std::int64_t index, const std::string& what) const
    {
        const json* a = member(m_json, array);
        if (!a || !a->is_array() || index < 0 || index >= static_cast<std::int64_t>(a->size()))
            fail(what + ": expected an index into \"" + array + "\" (0.."
                + std::to_string(a && a->is_array() ? static_cast<std::int64_t>(a->size()) - 1 : -1)
                + "), found " + std::to_string(index));
        const json& o = (*a)[static_cast<std::size_t>(index)];
        if (!o.is_object())
            fail(std::string(array) + " " + std::to_string(index) + ": expected an object");
        return o;
    }

    std::size_t count(const char* array) const
    {
        const json* a = member(m_json, array);
        if (a && !a->is_array())
            fail(std::string("\"") + array + "\": expected an array");
        return a ? a->size() : 0;
    }

    // A non-negative integer member; `def` when absent (or an error when def < 0).
    std::int64_t integer(
        const json& object, const char* key, const std::string& where, std::int64_t def = -1) const
    {
        const json* v = member(object, key);
        if (!v) {
            if (def < 0)
                fail(where + ": expected \"" + key + "\"");
            return def;
        }
        if (!v->is_number_integer() && !v->is_number_unsigned())
            fail(where + "." + key + ": expected a non-negative integer");
        const std::int64_t i = v->is_number_unsigned()
            ? static_cast<std::int64_t>(
                std::min<std::uint64_t>(v->get<std::uint64_t>(), std::uint64_t(1) << 62))
            : v->get<std::int64_t>();
        if (i < 0)
            fail(where + "." + key + ": expected a non-negative integer, found "
                + std::to_string(i));
        return i;
    }

    // Numbers of a fixed-length array member, or `def` when absent.
    std::vector<double> numbers(const json& object, const char* key, std::size_t n,
        const std::string& where, std::vector<double> def) const
    {
        const json* v = member(object, key);
        if (!v)
            return def;
        if (!v->is_array() || v->size() != n)
            fail(where + "." + key + ": expected an array of " + std::to_string(n) + " numbers");
        std::vector<double> out;
        for (const json& x : *v) {
            if (!x.is_number() || !std::isfinite(x.get<double>()))
                fail(where + "." + key + ": expected finite numbers");
            out.push_back(x.get<double>());
        }
        return out;
    }

    // Accessor `index` as floats (count x components), read through its bufferView. Integer
    // components are taken as normalised (KHR_mesh_quantization rotations) when `normalizedOk`.
    std::vector<float> floats(
        std::int64_t index, const char* type, bool normalizedOk, std::int64_t maxCount) const
    {
        const std::string where = "accessor " + std::to_string(index);
        const json& a = item("accessors", index, "accessor " + std::to_string(index));
        const json* t = member(a, "type");
        if (!t || !t->is_string() || t->get<std::string>() != type)
            fail(where + ": expected type " + type + ", found "
                + (t && t->is_string() ? t->get<std::string>() : std::string("none")));
        const int comps = std::string(type) == "SCALAR" ? 1 : std::string(type) == "VEC3" ? 3 : 4;
        const std::int64_t componentType = integer(a, "componentType", where);
        const std::int64_t cnt = integer(a, "count", where);
        if (cnt < 1 || cnt > maxCount)
            fail(where + ": expected a count from 1 to " + std::to_string(maxCount) + ", found "
                + std::to_string(cnt));
        int size = 0;
        switch (componentType) {
        case 5126:
            size = 4;
            break;
        case 5120:
        case 5121:
            size = normalizedOk ? 1 : 0;
            break;
        case 5122:
        case 5123:
            size = normalizedOk ? 2 : 0;
            break;
        default:
            break;
        }
        if (size == 0)
            fail(where + ": expected componentType 5126 (FLOAT)"
                + std::string(normalizedOk ? " or a normalised integer type" : "") + ", found "
                + std::to_string(componentType));
        if (member(a, "sparse"))
            fail(where + ": sparse accessors are not supported in animations");
        const json* viewIndex = member(a, "bufferView");
        if (!viewIndex) // glTF: an accessor without a bufferView is all zeros
            return std::vector<float>(static_cast<std::size_t>(cnt * comps), 0.0f);
        const std::int64_t vi = integer(a, "bufferView", where);
        const std::string vwhere = "bufferView " + std::to_string(vi);
        const json& view = item("bufferViews", vi, where + ".bufferView");
        const std::int64_t bufferIndex = integer(view, "buffer", vwhere);
        const std::int64_t viewOffset = integer(view, "byteOffset", vwhere, 0);
        const std::int64_t viewLength = integer(view, "byteLength", vwhere);
        const std::int64_t elementSize = size * comps;
        std::int64_t stride = integer(view, "byteStride", vwhere, 0);
        if (stride == 0)
            stride = elementSize;
        if (stride < elementSize || stride > 252)
            fail(vwhere + ".byteStride: expected " + std::to_string(elementSize) + " to 252, found "
                + std::to_string(stride));
        const std::int64_t offset = integer(a, "byteOffset", where, 0);
        const std::string& buf = buffer(bufferIndex, vwhere + ".buffer");
        if (viewOffset > static_cast<std::int64_t>(buf.size())
            || viewLength > static_cast<std::int64_t>(buf.size()) - viewOffset)
            fail(vwhere + ": expected bytes " + std::to_string(viewOffset) + ".."
                + std::to_string(viewOffset + viewLength) + " inside buffer "
                + std::to_string(bufferIndex) + " of " + std::to_string(buf.size()) + " bytes");
        const std::int64_t need = offset + stride * (cnt - 1) + elementSize;
        if (offset > viewLength || need > viewLength)
            fail(where + ": expected " + std::to_string(cnt) + " elements of "
                + std::to_string(elementSize) + " bytes inside bufferView " + std::to_string(vi)
                + " (" + std::to_string(viewLength) + " bytes), needs " + std::to_string(need));
        std::vector<float> out(static_cast<std::size_t>(cnt * comps), 0.0f);
        const auto* base = reinterpret_cast<const unsigned char*>(buf.data()) + viewOffset + offset;
        for (std::int64_t i = 0; i < cnt; ++i)
            for (int c = 0; c < comps; ++c) {
                const unsigned char* p = base + i * stride + c * size;
                float v = 0;
                switch (componentType) {
                case 5126: {
                    const std::uint32_t u = le32(p);
                    std::memcpy(&v, &u, 4);
                    break;
                }
                case 5120:
                    v = std::max(static_cast<std::int8_t>(p[0]) / 127.0f, -1.0f);
                    break;
                case 5121:
                    v = p[0] / 255.0f;
                    break;
                case 5122:
                    v = std::max(static_cast<std::int16_t>(p[0] | p[1] << 8) / 32767.0f, -1.0f);
                    break;
                case 5123:
                    v = static_cast<std::uint16_t>(p[0] | p[1] << 8) / 65535.0f;
                    break;
                }
                if (!std::isfinite(v))
                    fail(where + ": element " + std::to_string(i) + " is not a finite number");
                out[static_cast<std::size_t>(i * comps + c)] = v;
            }
        return out;
    }

private:
    static const unsigned char* ubytes(std::string_view b)
    {
        return reinterpret_cast<const unsigned char*>(b.data());
    }

    void readGlb(std::string_view bytes)
    {
        if (bytes.size() < 12)
            fail("byte " + std::to_string(bytes.size())
                + ": expected a 12-byte GLB header, the file "
                  "ends (truncated)");
        const unsigned char* p = ubytes(bytes);
        if (le32(p + 4) != 2)
            fail("byte 4: expected GLB version 2, found " + std::to_string(le32(p + 4)));
        const std::uint64_t length = le32(p + 8);
        if (length > bytes.size())
            fail("byte 8: the GLB header says " + std::to_string(length) + " bytes, the file has "
                + std::to_string(bytes.size()) + " (truncated)");
        std::uint64_t at = 12;
        bool haveJson = false;
        while (at < length) {
            if (length - at < 8)
                fail("byte " + std::to_string(at) + ": expected a chunk header, the file ends");
            const std::uint64_t chunkLength = le32(p + at);
            const std::uint32_t type = le32(p + at + 4);
            if (chunkLength > length - at - 8)
                fail("byte " + std::to_string(at) + ": chunk of " + std::to_string(chunkLength)
                    + " bytes runs past the end of the file (" + std::to_string(length)
                    + " bytes; truncated)");
            const std::string_view data = bytes.substr(at + 8, chunkLength);
            if (!haveJson) {
                if (type != kChunkJson)
                    fail("byte " + std::to_string(at + 4) + ": expected the JSON chunk first");
                parseJson(data, at + 8);
                haveJson = true;
            } else if (type == kChunkBin && !m_haveBin) {
                m_bin = std::string(data);
                m_haveBin = true;
            } // other chunk types: ignored (spec)
            at += 8 + ((chunkLength + 3) & ~std::uint64_t(3));
        }
        if (!haveJson)
            fail("byte 12: expected a JSON chunk, the file ends");
    }

    void parseJson(std::string_view text, std::uint64_t base)
    {
        try {
            m_json = json::parse(text.begin(), text.end());
        } catch (const json::exception& e) {
            std::string what = e.what();
            if (const auto* pe = dynamic_cast<const json::parse_error*>(&e))
                fail("byte " + std::to_string(base + (pe->byte ? pe->byte - 1 : 0))
                    + ": expected valid JSON (" + what + ")");
            fail("expected valid JSON (" + what + ")");
        }
    }

    const std::string& buffer(std::int64_t index, const std::string& what) const
    {
        if (const auto it = m_buffers.find(index); it != m_buffers.end())
            return it->second;
        const std::string where = "buffer " + std::to_string(index);
        const json& b = item("buffers", index, what);
        const std::int64_t length = integer(b, "byteLength", where);
        std::string data;
        const json* uri = member(b, "uri");
        if (!uri) {
            if (index != 0 || !m_haveBin)
                fail(where
                    + ": expected a \"uri\" (only buffer 0 of a .glb may use the BIN "
                      "chunk)");
            data = m_bin;
        } else {
            if (!uri->is_string())
                fail(where + ".uri: expected a string");
            const std::string u = uri->get<std::string>();
            if (u.rfind("data:", 0) == 0) {
                const auto comma = u.find(',');
                if (comma == std::string::npos
                    || u.substr(0, comma).find(";base64") == std::string::npos)
                    fail(where + ".uri: expected a base64 data: URI");
                bool ok = false;
                data = decodeBase64(std::string_view(u).substr(comma + 1), ok);
                if (!ok)
                    fail(where + ".uri: expected base64 characters in the data: URI");
            } else {
                const std::string file = percentDecode(u);
                if (u.find("://") != std::string::npos || file.empty() || file[0] == '/')
                    fail(where + ".uri: expected a relative file name or a data: URI, found '" + u
                        + "'");
                if (m_baseDir.empty())
                    fail(where + ".uri: external buffer '" + u + "' cannot be read here");
                const std::string path = (std::filesystem::path(m_baseDir) / file).string();
                try {
                    data = readRegularFile(path);
                } catch (const ParseError& e) {
                    fail(
                        where + ": expected the file '" + u + "' beside the .gltf: " + e.message());
                }
            }
        }
        if (static_cast<std::int64_t>(data.size()) < length)
            fail(where + ": expected " + std::to_string(length) + " bytes, found "
                + std::to_string(data.size()) + " (truncated)");
        return m_buffers.emplace(index, std::move(data)).first->second;
    }

    std::string m_name;
    std::string m_baseDir;
    json m_json;
    std::string m_bin;
    bool m_haveBin = false;
    mutable std::map<std::int64_t, std::string> m_buffers;
};

struct NodeRest {
    Vec3 t = Vec3::Zero();
    Quat r = Quat::Identity();
    Vec3 s = Vec3::Ones();
};

NodeRest restOf(const Document& doc, const json& node, const std::string& where)
{
    NodeRest out;
    if (Document::member(node, "matrix")) {
        const auto m = doc.numbers(node, "matrix", 16, where, {});
        Eigen::Matrix4d mat;
        for (int i = 0; i < 16; ++i)
            mat(i % 4, i / 4) = m[static_cast<std::size_t>(i)]; // column-major
        out.t = mat.block<3, 1>(0, 3);
        Eigen::Matrix3d rs = mat.block<3, 3>(0, 0);
        for (int c = 0; c < 3; ++c) {
            out.s[c] = rs.col(c).norm();
            if (!(out.s[c] > 1e-12) || !std::isfinite(out.s[c]))
                doc.fail(where + ".matrix: expected an invertible transform");
            rs.col(c) /= out.s[c];
        }
        if (rs.determinant() < 0) { // a mirror: keep it in the scale (ignored with a warning)
            rs.col(0) = -rs.col(0);
            out.s[0] = -out.s[0];
        }
        out.r = Quat(rs).normalized();
        return out;
    }
    const auto t = doc.numbers(node, "translation", 3, where, { 0, 0, 0 });
    const auto r = doc.numbers(node, "rotation", 4, where, { 0, 0, 0, 1 });
    const auto s = doc.numbers(node, "scale", 3, where, { 1, 1, 1 });
    out.t = Vec3(t[0], t[1], t[2]);
    out.r = Quat(r[3], r[0], r[1], r[2]);
    if (!(out.r.norm() > 1e-9) || !std::isfinite(out.r.norm()))
        doc.fail(where + ".rotation: expected a unit quaternion");
    out.r.normalize();
    out.s = Vec3(s[0], s[1], s[2]);
    return out;
}

bool unitScale(const Vec3& s)
{
    return (s - Vec3::Ones()).cwiseAbs().maxCoeff() < 1e-4;
}

enum class Interp { Linear, Step, Cubic };

struct Sampler {
    std::vector<float> times;
    std::vector<float> values; // per key (cubic: in-tangent, value, out-tangent)
    Interp interp = Interp::Linear;
    int comps = 3;
};

Sampler readSampler(const Document& doc, const json& samplers, std::int64_t index, int comps,
    const std::string& where, std::int64_t maxKeys)
{
    if (index < 0 || index >= static_cast<std::int64_t>(samplers.size()))
        doc.fail(where + ".sampler: expected an index into the animation's samplers (0.."
            + std::to_string(static_cast<std::int64_t>(samplers.size()) - 1) + "), found "
            + std::to_string(index));
    const json& s = samplers[static_cast<std::size_t>(index)];
    const std::string swhere = where + " sampler " + std::to_string(index);
    Sampler out;
    out.comps = comps;
    const json* interp = Document::member(s, "interpolation");
    const std::string mode = interp && interp->is_string() ? interp->get<std::string>() : "LINEAR";
    if (mode == "LINEAR")
        out.interp = Interp::Linear;
    else if (mode == "STEP")
        out.interp = Interp::Step;
    else if (mode == "CUBICSPLINE")
        out.interp = Interp::Cubic;
    else
        doc.fail(
            swhere + ".interpolation: expected LINEAR, STEP or CUBICSPLINE, found '" + mode + "'");
    out.times = doc.floats(doc.integer(s, "input", swhere), "SCALAR", false, maxKeys);
    for (std::size_t i = 0; i < out.times.size(); ++i)
        if (i > 0 && !(out.times[i] > out.times[i - 1]))
            doc.fail(swhere + ": input times must increase, key " + std::to_string(i) + " is "
                + std::to_string(out.times[i]) + " after " + std::to_string(out.times[i - 1]));
    if (out.times.front() < 0)
        doc.fail(swhere + ": input times must not be negative");
    out.values = doc.floats(
        doc.integer(s, "output", swhere), comps == 3 ? "VEC3" : "VEC4", comps == 4, maxKeys * 3);
    const std::size_t perKey
        = (out.interp == Interp::Cubic ? 3 : 1) * static_cast<std::size_t>(comps);
    if (out.values.size() != out.times.size() * perKey)
        doc.fail(swhere + ": expected " + std::to_string(out.times.size() * perKey / comps)
            + " output elements for " + std::to_string(out.times.size()) + " " + mode
            + " keys, found " + std::to_string(out.values.size() / comps));
    return out;
}

// The sampler's value at time t (glTF 2.0 §Animations, Appendix C: clamped outside the keys,
// slerp for LINEAR rotations, Hermite for CUBICSPLINE, rotations normalised).
Eigen::Vector4d sample(const Sampler& s, double t)
{
    const int c = s.comps;
    const std::size_t n = s.times.size();
    const int stride = s.interp == Interp::Cubic ? 3 * c : c;
    const int valueAt = s.interp == Interp::Cubic ? c : 0;
    auto vec = [&](std::size_t key, int part) {
        Eigen::Vector4d v(0, 0, 0, 0);
        for (int i = 0; i < c; ++i)
            v[i] = s.values[key * stride + static_cast<std::size_t>(part + i)];
        return v;
    };
    auto finish = [&](Eigen::Vector4d v) {
        if (c == 4) {
            const double norm = v.norm();
            v = norm > 1e-12 ? Eigen::Vector4d(v / norm) : Eigen::Vector4d(0, 0, 0, 1);
        }
        return v;
    };
    if (t <= s.times.front() || n == 1)
        return finish(vec(0, valueAt));
    if (t >= s.times.back())
        return finish(vec(n - 1, valueAt));
    const std::size_t k = static_cast<std::size_t>(std::upper_bound(s.times.begin(), s.times.end(),
                                                       static_cast<float>(t))
                              - s.times.begin())
        - 1;
    const std::size_t k1 = std::min(k + 1, n - 1);
    const double t0 = s.times[k], t1 = s.times[k1];
    const double td = t1 - t0;
    const double u = td > 0 ? std::clamp((t - t0) / td, 0.0, 1.0) : 0.0;
    switch (s.interp) {
    case Interp::Step:
        return finish(vec(k, 0));
    case Interp::Linear:
        if (c == 4) {
            const Eigen::Vector4d a = vec(k, 0), b = vec(k1, 0);
            const Quat qa(a[3], a[0], a[1], a[2]), qb(b[3], b[0], b[1], b[2]);
            const Quat q = qa.normalized().slerp(u, qb.normalized());
            return Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
        }
        return vec(k, 0) * (1 - u) + vec(k1, 0) * u;
    case Interp::Cubic: {
        const double u2 = u * u, u3 = u2 * u;
        const Eigen::Vector4d v = (2 * u3 - 3 * u2 + 1) * vec(k, c)
            + td * (u3 - 2 * u2 + u) * vec(k, 2 * c) + (-2 * u3 + 3 * u2) * vec(k1, c)
            + td * (u3 - u2) * vec(k1, 0);
        return finish(v);
    }
    }
    return finish(vec(k, valueAt));
}


struct Joint {
    int node;
    int parent; // index into joints, -1 for the root
    NodeRest rest;
    const Sampler* translation = nullptr;
    const Sampler* rotation = nullptr;
    bool positionChannels = false;
};

} // namespace

std::pair<std::string, std::string> splitGltfReference(const std::string& reference)
{
    const auto hash = reference.rfind('#');
    if (hash == std::string::npos)
        return { reference, {} };
    const std::string file = reference.substr(0, hash);
    const std::string ext = lowerExt(file);
    if (ext != ".gltf" && ext != ".glb")
        return { reference, {} };
    return { file, reference.substr(hash + 1) };
}

Clip parseGltf(std::string_view bytes, const std::string& name, const std::string& baseDir,
    const std::string& animation, const ParseLimits& limits)
{
    const Document doc(bytes, name, baseDir, lowerExt(name) == ".glb");
    Warnings warnings;

    // Nodes: parent of each, refusing a node with two parents or a cycle.
    const std::size_t nodeCount = doc.count("nodes");
    if (nodeCount > static_cast<std::size_t>(limits.maxJoints) * 16)
        doc.fail("expected at most " + std::to_string(limits.maxJoints * 16) + " nodes, found "
            + std::to_string(nodeCount));
    std::vector<int> parentOf(nodeCount, -1);
    std::vector<std::vector<int>> childrenOf(nodeCount);
    for (std::size_t n = 0; n < nodeCount; ++n) {
        const json& node = doc.item("nodes", static_cast<std::int64_t>(n), "node");
        const json* children = Document::member(node, "children");
        if (!children)
            continue;
        if (!children->is_array())
            doc.fail("node " + std::to_string(n) + ".children: expected an array");
        for (const json& c : *children) {
            if (!c.is_number_integer() || c.get<std::int64_t>() < 0
                || c.get<std::int64_t>() >= static_cast<std::int64_t>(nodeCount))
                doc.fail("node " + std::to_string(n) + ".children: expected node indices 0.."
                    + std::to_string(nodeCount - 1));
            const int ci = c.get<int>();
            if (parentOf[static_cast<std::size_t>(ci)] >= 0 || ci == static_cast<int>(n))
                doc.fail("node " + std::to_string(ci)
                    + ": expected one parent, found it as a "
                      "child of node "
                    + std::to_string(n) + " too (not a tree)");
            parentOf[static_cast<std::size_t>(ci)] = static_cast<int>(n);
            childrenOf[n].push_back(ci);
        }
    }
    // Depth check (which also catches a cycle): every chain reaches a root within maxDepth, so
    // the walks up the tree below stay O(nodes x maxDepth).
    for (std::size_t n = 0; n < nodeCount; ++n) {
        int p = static_cast<int>(n);
        for (int steps = 0; p >= 0; ++steps) {
            if (steps > limits.maxDepth)
                doc.fail("node " + std::to_string(n) + ": expected at most "
                    + std::to_string(limits.maxDepth)
                    + " levels of parents, found more (or a cycle)");
            p = parentOf[static_cast<std::size_t>(p)];
        }
    }

    // The skeleton: skin 0's joints plus the nodes between them (and, when they have several
    // top nodes, their ancestors), so that parents come before children.
    if (doc.count("skins") == 0)
        doc.fail("expected a skin (\"skins\"): a glTF without one has no skeleton to read");
    if (doc.count("skins") > 1)
        warnings.push_back({ "gltf-skins",
            "the file has " + std::to_string(doc.count("skins")) + " skins; the first is read",
            0 });
    const json& skin = doc.item("skins", 0, "skin 0");
    const json* jointList = Document::member(skin, "joints");
    if (!jointList || !jointList->is_array() || jointList->empty())
        doc.fail("skin 0.joints: expected a non-empty array of node indices");
    if (jointList->size() > static_cast<std::size_t>(limits.maxJoints))
        doc.fail("skin 0.joints: expected at most " + std::to_string(limits.maxJoints)
            + " joints, found " + std::to_string(jointList->size()));
    std::vector<char> inSet(nodeCount, 0);
    for (const json& j : *jointList) {
        if (!j.is_number_integer() || j.get<std::int64_t>() < 0
            || j.get<std::int64_t>() >= static_cast<std::int64_t>(nodeCount))
            doc.fail("skin 0.joints: expected node indices 0.." + std::to_string(nodeCount - 1));
        inSet[j.get<std::size_t>()] = 1;
    }
    auto closeOverPaths = [&] {
        for (std::size_t n = 0; n < nodeCount; ++n) {
            if (!inSet[n])
                continue;
            std::vector<int> path;
            int p = parentOf[n];
            while (p >= 0 && !inSet[static_cast<std::size_t>(p)]) {
                path.push_back(p);
                p = parentOf[static_cast<std::size_t>(p)];
            }
            if (p >= 0)
                for (int q : path)
                    inSet[static_cast<std::size_t>(q)] = 1;
        }
    };
    auto tops = [&] {
        std::vector<int> out;
        for (std::size_t n = 0; n < nodeCount; ++n)
            if (inSet[n] && (parentOf[n] < 0 || !inSet[static_cast<std::size_t>(parentOf[n])]))
                out.push_back(static_cast<int>(n));
        return out;
    };
    closeOverPaths();
    if (tops().size() > 1) {
        for (int t : tops())
            for (int p = parentOf[static_cast<std::size_t>(t)]; p >= 0;
                 p = parentOf[static_cast<std::size_t>(p)])
                inSet[static_cast<std::size_t>(p)] = 1;
    }
    std::vector<int> topNodes = tops();
    if (topNodes.size() > 1)
        warnings.push_back({ "gltf-roots",
            "the skin's joints hang from " + std::to_string(topNodes.size())
                + " separate scene roots; a joint \"root\" at the origin joins "
                  "them",
            0 });

    // The world transform above each top node (nodes outside the skeleton; scale ignored).
    bool scaleSeen = false;
    auto above = [&](int node) {
        Eigen::Isometry3d g = Eigen::Isometry3d::Identity();
        for (int p = parentOf[static_cast<std::size_t>(node)]; p >= 0;
             p = parentOf[static_cast<std::size_t>(p)]) {
            const NodeRest r
                = restOf(doc, doc.item("nodes", p, "node"), "node " + std::to_string(p));
            scaleSeen = scaleSeen || !unitScale(r.s);
            Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
            local.translate(r.t);
            local.rotate(r.r);
            g = local * g;
        }
        return g;
    };

    // Depth-first order, children in file order.
    std::vector<Joint> joints;
    std::vector<int> jointOfNode(nodeCount, -1);
    std::vector<Eigen::Isometry3d> topFrame; // per joint: identity unless a top node
    const bool synthetic = topNodes.size() > 1;
    if (synthetic) {
        joints.push_back({ -1, -1, {}, nullptr, nullptr, false });
        topFrame.push_back(Eigen::Isometry3d::Identity());
    }
    for (int top : topNodes) {
        std::vector<std::pair<int, int>> stack { { top, synthetic ? 0 : -1 } };
        while (!stack.empty()) {
            const auto [node, parent] = stack.back();
            stack.pop_back();
            const int index = static_cast<int>(joints.size());
            if (index >= limits.maxJoints)
                doc.fail("expected at most " + std::to_string(limits.maxJoints) + " joints");
            jointOfNode[static_cast<std::size_t>(node)] = index;
            Joint j { node, parent,
                restOf(doc, doc.item("nodes", node, "node"), "node " + std::to_string(node)),
                nullptr, nullptr, node == top };
            scaleSeen = scaleSeen || !unitScale(j.rest.s);
            joints.push_back(j);
            topFrame.push_back(node == top ? above(node) : Eigen::Isometry3d::Identity());
            const auto& kids = childrenOf[static_cast<std::size_t>(node)];
            for (auto it = kids.rbegin(); it != kids.rend(); ++it)
                if (inSet[static_cast<std::size_t>(*it)])
                    stack.push_back({ *it, index });
        }
    }

    // The animation.
    const std::size_t animationCount = doc.count("animations");
    std::int64_t chosen = -1;
    if (!animation.empty()) {
        for (std::size_t a = 0; a < animationCount && chosen < 0; ++a) {
            const json* n = Document::member(
                doc.item("animations", static_cast<std::int64_t>(a), "animation"), "name");
            if (n && n->is_string() && n->get<std::string>() == animation)
                chosen = static_cast<std::int64_t>(a);
        }
        if (chosen < 0
            && std::all_of(
                animation.begin(), animation.end(), [](char c) { return c >= '0' && c <= '9'; })
            && animation.size() < 9
            && std::stoll(animation) < static_cast<std::int64_t>(animationCount))
            chosen = std::stoll(animation);
        if (chosen < 0)
            doc.fail("expected an animation named or numbered '" + animation + "' (the file has "
                + std::to_string(animationCount) + ")");
    } else if (animationCount > 0) {
        chosen = 0;
    }
    std::vector<Sampler> samplers; // kept alive for Joint pointers
    if (chosen < 0) {
        warnings.push_back({ "gltf-no-animation",
            "the file has no animation: one frame of the "
            "rest pose",
            0 });
    } else {
        const std::string where = "animation " + std::to_string(chosen);
        const json& anim = doc.item("animations", chosen, "animation");
        const json* chans = Document::member(anim, "channels");
        const json* samps = Document::member(anim, "samplers");
        if (!chans || !chans->is_array() || !samps || !samps->is_array())
            doc.fail(where + ": expected \"channels\" and \"samplers\" arrays");
        samplers.reserve(chans->size());
        int outside = 0, morph = 0;
        const std::int64_t maxKeys = std::max<std::int64_t>(1, limits.maxValues / 4);
        for (std::size_t c = 0; c < chans->size(); ++c) {
            const std::string cwhere = where + " channel " + std::to_string(c);
            const json& ch = (*chans)[c];
            const json* target = Document::member(ch, "target");
            if (!target || !target->is_object())
                doc.fail(cwhere + ": expected a \"target\" object");
            const json* path = Document::member(*target, "path");
            if (!path || !path->is_string())
                doc.fail(cwhere + ".target.path: expected a string");
            const std::string p = path->get<std::string>();
            const std::int64_t sampler = doc.integer(ch, "sampler", cwhere);
            const std::int64_t node
                = doc.integer(*target, "node", cwhere + ".target", nodeCount + 1);
            if (node > static_cast<std::int64_t>(nodeCount)) // absent (an extension's target)
                continue;
            if (node == static_cast<std::int64_t>(nodeCount))
                doc.fail(cwhere + ".target.node: expected a node index 0.."
                    + std::to_string(nodeCount - 1) + ", found " + std::to_string(node));
            if (p == "weights") {
                ++morph;
                continue;
            }
            if (p != "translation" && p != "rotation" && p != "scale")
                continue; // unknown paths are allowed by extensions
            const int j = jointOfNode[static_cast<std::size_t>(node)];
            samplers.push_back(
                readSampler(doc, *samps, sampler, p == "rotation" ? 4 : 3, cwhere, maxKeys));
            const Sampler& s = samplers.back();
            if (j < 0) {
                ++outside;
                continue;
            }
            if (p == "scale") {
                for (float v : s.values)
                    scaleSeen = scaleSeen || std::abs(v - 1.0f) > 1e-4f;
                continue;
            }
            if (p == "rotation") {
                joints[static_cast<std::size_t>(j)].rotation = &s;
            } else {
                joints[static_cast<std::size_t>(j)].translation = &s;
                // A non-root joint gets position channels only when its translation moves.
                for (std::size_t k = 0; k + 2 < s.values.size(); k += 3)
                    for (int a = 0; a < 3; ++a)
                        if (std::abs(
                                s.values[k + a] - joints[static_cast<std::size_t>(j)].rest.t[a])
                            > 1e-5)
                            joints[static_cast<std::size_t>(j)].positionChannels = true;
            }
        }
        if (morph)
            warnings.push_back({ "gltf-morph",
                std::to_string(morph) + " morph-target weight channel(s) ignored", 0 });
        if (outside)
            warnings.push_back({ "gltf-outside",
                std::to_string(outside)
                    + " animation channel(s) target nodes outside the skeleton: "
                      "ignored",
                0 });
    }
    if (scaleSeen)
        warnings.push_back({ "gltf-scale",
            "node scale other than 1 ignored (joint positions "
            "use translations and rotations only)",
            0 });

    // The rate: the key spacing when every key of every sampler lies on one even grid of at
    // least 10 fps, else 60 fps.
    std::vector<double> keys;
    for (const Sampler& s : samplers)
        keys.insert(keys.end(), s.times.begin(), s.times.end());
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end(),
                   [](double a, double b) { return std::abs(a - b) < 1e-5; }),
        keys.end());
    double frameTime = 1.0 / kIrregularRate;
    double start = 0, end = 0;
    if (!keys.empty()) {
        start = keys.front();
        end = keys.back();
    }
    if (keys.size() >= 2) {
        const double mean = (end - start) / static_cast<double>(keys.size() - 1);
        bool regular = mean > 0;
        for (std::size_t i = 1; i < keys.size() && regular; ++i)
            regular = std::abs(keys[i] - keys[i - 1] - mean) <= 1e-3 * mean + 1e-5;
        if (regular && 1.0 / mean >= kMinKeyRate && mean >= kMinFrameTime)
            frameTime = mean;
    }
    const double span = (end - start) / frameTime;
    if (!(span < static_cast<double>(limits.maxValues)))
        doc.fail("the animation spans " + std::to_string(end - start) + " s: too many frames");
    const std::int64_t frames = static_cast<std::int64_t>(std::floor(span + 1e-6)) + 1;

    // The Skeleton, expressed relative to the rest pose (as BVH is): W_j is joint j's world
    // rotation at rest (the nodes' rest TRS, the nodes above the skin included). Offsets are
    // W_parent · t_j, and the channels hold M_j = W_parent · L_j(t) · W_jᵀ, so that all channels
    // zero (restPose) is the glTF rest pose and FK gives the glTF world positions at every frame.
    // Root Xposition Yposition Zposition, every joint Zrotation Yrotation Xrotation (R = Rz·Ry·Rx).
    std::vector<Quat> restWorld(joints.size(), Quat::Identity());
    std::vector<Quat> restParent(joints.size(), Quat::Identity());
    for (std::size_t j = 0; j < joints.size(); ++j) {
        const Joint& jt = joints[j];
        if (jt.parent >= 0)
            restParent[j] = restWorld[static_cast<std::size_t>(jt.parent)];
        if (jt.node >= 0)
            restWorld[j] = (restParent[j] * Quat(topFrame[j].rotation()) * jt.rest.r).normalized();
    }
    Clip clip;
    clip.format = ClipFormat::Gltf;
    clip.lengthUnitToMetres = 1.0; // glTF is metres
    std::set<std::string> used;
    for (std::size_t j = 0; j < joints.size(); ++j) {
        Joint& jt = joints[j];
        std::string jname = "root";
        if (jt.node >= 0) {
            const json* n = Document::member(doc.item("nodes", jt.node, "node"), "name");
            jname = n && n->is_string() && !n->get<std::string>().empty()
                ? n->get<std::string>()
                : "node" + std::to_string(jt.node);
        }
        if (used.count(jname))
            jname += "_" + std::to_string(jt.node);
        used.insert(jname);
        const Vec3 offset
            = jt.node >= 0 ? Vec3(restParent[j] * (topFrame[j] * jt.rest.t)) : Vec3::Zero();
        std::vector<Channel> ch;
        if (jt.positionChannels || jt.parent < 0)
            ch = { Channel::Xposition, Channel::Yposition, Channel::Zposition };
        if (jt.node >= 0) {
            ch.push_back(Channel::Zrotation);
            ch.push_back(Channel::Yrotation);
            ch.push_back(Channel::Xrotation);
        }
        jt.positionChannels = jt.positionChannels || jt.parent < 0;
        clip.skeleton.addJoint(jname, jt.parent, offset, ch);
    }
    const int columns = clip.skeleton.channelCount();
    if (frames * columns > limits.maxValues)
        doc.fail("expected at most " + std::to_string(limits.maxValues)
            + " values, the animation "
              "needs "
            + std::to_string(frames * columns));
    clip.motion.frameTime = frameTime;
    clip.motion.values.resize(frames, columns);
    std::vector<Vec3> previous(joints.size(), Vec3::Zero());
    for (std::int64_t f = 0; f < frames; ++f) {
        const double t = std::min(start + static_cast<double>(f) * frameTime, end);
        float* row = clip.motion.values.row(f).data();
        for (std::size_t j = 0; j < joints.size(); ++j) {
            const Joint& jt = joints[j];
            float* v = row + clip.skeleton.firstChannel[j];
            Vec3 pos = jt.rest.t;
            Quat rot = jt.rest.r;
            if (jt.translation)
                pos = sample(*jt.translation, t).head<3>();
            if (jt.rotation) {
                const Eigen::Vector4d q = sample(*jt.rotation, t);
                rot = Quat(q[3], q[0], q[1], q[2]);
            }
            if (jt.node >= 0) {
                pos = restParent[j] * (topFrame[j] * pos);
                rot = restParent[j] * Quat(topFrame[j].rotation()) * rot * restWorld[j].conjugate();
            }
            if (jt.positionChannels) {
                for (int a = 0; a < 3; ++a) {
                    *v++ = static_cast<float>(pos[a]);
                    if (!std::isfinite(v[-1]))
                        doc.fail("node " + std::to_string(jt.node) + ": translation at "
                            + std::to_string(t) + " s is out of range");
                }
            }
            if (jt.node >= 0) {
                const Vec3 e =
                    zyxDegreesNear(rot.normalized().toRotationMatrix(), previous[j], f > 0);
                previous[j] = e;
                for (int a = 0; a < 3; ++a)
                    *v++ = static_cast<float>(e[a]);
            }
        }
    }
    clip.path = name;
    clip.warnings = std::move(warnings);
    return clip;
}

Clip loadGltf(const std::string& path, const std::string& animation, const ParseLimits& limits)
{
    const std::string bytes = readRegularFile(path);
    Clip clip = parseGltf(bytes, path,
        std::filesystem::path(path).parent_path().string().empty()
            ? std::string(".")
            : std::filesystem::path(path).parent_path().string(),
        animation, limits);
    clip.path = animation.empty() ? path : path + "#" + animation;
    return clip;
}

std::vector<std::string> gltfAnimationNames(const std::string& path)
{
    const std::string bytes = readRegularFile(path);
    const Document doc(bytes, path, {}, lowerExt(path) == ".glb");
    std::vector<std::string> out;
    for (std::size_t a = 0; a < doc.count("animations"); ++a) {
        const json* n = Document::member(
            doc.item("animations", static_cast<std::int64_t>(a), "animation"), "name");
        out.push_back(n && n->is_string() ? n->get<std::string>() : std::string());
    }
    return out;
}

} // namespace keypose
