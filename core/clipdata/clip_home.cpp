#include "core/clipdata/clip_home.h"

#include "core/kinematics/role_mapping_store.h"
#include "core/model/error.h"

#include <filesystem>

namespace keypose {

std::string ClipRef::name() const
{
    return path.empty() ? std::string("demo") : std::filesystem::path(path).filename().string();
}

const char* annotationName(AnnotationKind kind)
{
    return kind == AnnotationKind::Edits ? "edits" : "ground truth";
}

Params withRememberedMapping(
    Params params, const Skeleton& skeleton, const RoleMappingStore* mappings, bool strict)
{
    if (mappings && params.roleMap.empty()) {
        try {
            if (auto m = mappings->lookup(skeletonSignature(skeleton)))
                params.roleMap = *m;
        } catch (const std::exception&) {
            if (strict)
                throw;
        }
    }
    return params;
}

bool sameTruth(const std::optional<GroundTruth>& a, const std::optional<GroundTruth>& b)
{
    if (!a || !b)
        return a.has_value() == b.has_value();
    const auto spanOf = [](const GroundTruth& t) {
        return t.span ? std::optional(std::pair(t.span->first, t.span->last)) : std::nullopt;
    };
    return a->clip == b->clip && a->category == b->category && a->frames == b->frames
        && spanOf(*a) == spanOf(*b) && a->tolerance == b->tolerance && a->madeBy == b->madeBy
        && a->method == b->method;
}

std::string truthProblem(const GroundTruth& truth)
{
    if (!truth.tolerance && truth.frames.size() < 2)
        return "two or more marks are needed (one mark cannot be scored)";
    if (truth.span && !truth.frames.empty()
        && (truth.frames.front() < truth.span->first || truth.frames.back() > truth.span->last))
        return "a mark lies outside the scored span " + std::to_string(truth.span->first) + "–"
            + std::to_string(truth.span->last);
    try {
        truthFromJsonText(truthToJsonText(truth), "ground truth");
    } catch (const ParseError& e) {
        return e.what();
    }
    return {};
}

} // namespace keypose
