#include "core/library/analysis_codec.h"

#include <nlohmann/json.hpp>

namespace keypose::library {
namespace {

using nlohmann::json;

json toJ(const Params& p)
{
    return { p.fc, p.fmax, p.fmin, p.rf, p.k, p.leadIn, p.leadOut, p.heightNormalise, p.fps,
        p.roleMap };
}

Params paramsFrom(const json& j)
{
    Params p;
    p.fc = j[0];
    p.fmax = j[1];
    p.fmin = j[2];
    p.rf = j[3];
    p.k = j[4];
    p.leadIn = j[5];
    p.leadOut = j[6];
    p.heightNormalise = j[7];
    p.fps = j[8];
    p.roleMap = j[9].get<std::map<std::string, std::string>>();
    return p;
}

json binary(const void* data, size_t bytes)
{
    const auto* p = static_cast<const std::uint8_t*>(data);
    return json::binary(std::vector<std::uint8_t>(p, p + bytes));
}

} // namespace

std::vector<std::uint8_t> encodeAnalysis(const Analysis& a)
{
    json scales = json::array();
    for (const ScaleLevel& s : a.scales)
        scales.push_back({ s.hz, s.minima, s.u, s.candidate, s.edgeZone });
    json candidates = json::array();
    for (const Candidate& c : a.candidates) {
        json chain = json::array();
        for (const ChainLink& l : c.chain)
            chain.push_back({ l.scale, l.hz, l.frame, l.u });
        candidates.push_back({ c.frame, c.intensity, c.rank, c.cluster, c.keypose, chain });
    }
    const Clustering& cl = a.clustering;
    json warnings = json::array();
    for (const Warning& w : a.warnings)
        warnings.push_back({ w.code, w.message, w.line });
    const Timings& t = a.timings;
    const json doc = {
        a.clip,
        a.fps,
        a.frames,
        a.firstFrame,
        a.lastFrame,
        a.leadIn,
        a.leadOut,
        a.frameConvention,
        { a.roles.scheme, a.roles.joints, a.roles.pelvis, a.roles.notes },
        a.roleJoints,
        a.bodyHeight,
        toJ(a.params),
        binary(a.speed.data(), a.speed.size() * sizeof(double)),
        scales,
        candidates,
        { cl.fusionLevels, cl.threshold, cl.count, cl.stopStage, cl.deletedCluster, cl.sizes,
            cl.means, cl.note },
        a.keyposes,
        warnings,
        { t.load, t.kinematics, t.filter, t.matching, t.clustering, t.total },
    };
    return json::to_msgpack(doc);
}

Analysis decodeAnalysis(const std::vector<std::uint8_t>& bytes)
{
    const json j = json::from_msgpack(bytes);
    if (!j.is_array() || j.size() != 19)
        throw std::runtime_error("cached analysis of another layout");
    Analysis a;
    a.clip = j[0];
    a.fps = j[1];
    a.frames = j[2];
    a.firstFrame = j[3];
    a.lastFrame = j[4];
    a.leadIn = j[5];
    a.leadOut = j[6];
    a.frameConvention = j[7];
    a.roles.scheme = j[8][0];
    a.roles.joints = j[8][1].get<std::array<int, kRoleCount>>();
    a.roles.pelvis = j[8][2];
    a.roles.notes = j[8][3].get<std::vector<std::string>>();
    a.roleJoints = j[9].get<std::vector<std::string>>();
    a.bodyHeight = j[10];
    a.params = paramsFrom(j[11]);
    const auto& speed = j[12].get_binary();
    a.speed.resize(static_cast<Eigen::Index>(speed.size() / sizeof(double)));
    std::memcpy(a.speed.data(), speed.data(), a.speed.size() * sizeof(double));
    for (const json& s : j[13])
        a.scales.push_back({ s[0], s[1].get<std::vector<int>>(), s[2].get<std::vector<double>>(),
            s[3].get<std::vector<int>>(), s[4] });
    for (const json& c : j[14]) {
        Candidate cand { c[0], c[1], c[2], c[3], c[4], {} };
        for (const json& l : c[5])
            cand.chain.push_back({ l[0], l[1], l[2], l[3] });
        a.candidates.push_back(std::move(cand));
    }
    const json& cl = j[15];
    a.clustering = { cl[0].get<std::vector<double>>(), cl[1].is_null() ? NAN : cl[1].get<double>(),
        cl[2], cl[3], cl[4], cl[5].get<std::vector<int>>(), cl[6].get<std::vector<double>>(),
        cl[7] };
    a.keyposes = j[16].get<std::vector<int>>();
    for (const json& w : j[17])
        a.warnings.push_back({ w[0], w[1], w[2] });
    const json& t = j[18];
    a.timings = { t[0], t[1], t[2], t[3], t[4], t[5] };
    return a;
}

} // namespace keypose::library
