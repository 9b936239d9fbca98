#include "core/library/pose_index.h"

#include "core/clipdata/clip_home.h"
#include "core/keypose/params.h"
#include "core/kinematics/forward_kinematics.h"
#include "core/kinematics/pose_features.h"
#include "core/library/library_error.h"
#include "core/library/library_state.h"
#include "core/kinematics/pose_descriptor.h"

#include <algorithm>
#include <tuple>

namespace keypose::library {

// Pose descriptors of `frames` (file frames; those outside the clip are skipped).
StoredDescriptors descriptorsOf(std::int64_t clipId, const Clip& clip, const RoleMap& roles,
    const std::set<int>& frames)
{
    StoredDescriptors out;
    out.clipId = clipId;
    // A generic skeleton (no human roles: a creature, a marker cloud of unknown labels) has no
    // joint per role, so no descriptor: pose search covers the human clips only.
    if (roles.generic
        || std::any_of(roles.joints.begin(), roles.joints.end(),
                       [&](int j) { return j < 0 || j >= clip.skeleton.jointCount(); })
        || roles.pelvis < 0 || roles.pelvis >= clip.skeleton.jointCount())
        return out;
    const double height = restBodyHeight(clip.skeleton, roles);
    Pose pose;
    for (int f : frames) {
        if (f < 0 || f >= clip.motion.frameCount())
            continue;
        computePose(clip.skeleton, clip.motion.values.row(f).data(), pose);
        const Descriptor d = poseDescriptor(pose, roles, height);
        out.frames.push_back(f);
        out.values.insert(out.values.end(), d.begin(), d.end());
    }
    return out;
}

void PoseIndex::loadSearchData() const
{
    m_state.withCache(*m_state.store, [&] { loadSearchDataOnce(); });
}

void PoseIndex::loadSearchDataOnce() const
{
    const std::int64_t version = m_state.store->cacheDataVersion();
    if (version == m_loadedVersion && m_state.localWrites == m_loadedLocalWrites)
        return;
    m_entries.clear();
    m_values.clear();
    m_ranges.clear();
    m_automatic.clear();
    for (StoredDescriptors& d : m_state.store->descriptors()) {
        if (d.values.size() != d.frames.size() * kDescriptorSize)
            continue;
        const size_t first = m_entries.size();
        for (int f : d.frames)
            m_entries.push_back({ d.clipId, f });
        m_ranges[d.clipId] = { first, m_entries.size() };
        m_values.insert(m_values.end(), d.values.begin(), d.values.end());
    }
    for (auto& [id, e] : m_state.store->cacheEntries())
        m_automatic[id] = e.automatic;
    m_loadedVersion = version;
    m_loadedLocalWrites = m_state.localWrites;
}

// Index into m_entries/m_values of the stored descriptor of (clip, frame), or -1.
long PoseIndex::entryOf(std::int64_t clip, int frame) const
{
    const auto r = m_ranges.find(clip);
    if (r != m_ranges.end())
        for (size_t i = r->second.first; i < r->second.second; ++i)
            if (m_entries[i].frame == frame)
                return static_cast<long>(i);
    return -1;
}

// Keyposes after edits without a descriptor — frames a person added since the clip was
// indexed — get one now, computed from the file outside the lock and kept in cache.db, so
// that pose search covers every keypose. Each clip is tried once per Library object.
void PoseIndex::completeDescriptors(std::unique_lock<std::mutex>& lock,
    const std::map<std::int64_t, KeyposeEdits>& edits, const std::set<std::int64_t>& missing) const
{
    std::vector<std::pair<StoredClip, std::set<int>>> todo;
    for (const auto& [id, ed] : edits) {
        auto a = m_automatic.find(id);
        if (missing.count(id) || a == m_automatic.end() || m_triedDescriptors.count(id))
            continue;
        std::set<int> need;
        for (int f : addedFrames(ed))
            if (entryOf(id, f) < 0)
                need.insert(f);
        if (need.empty())
            continue;
        if (auto c = m_state.store->clip(id))
            todo.emplace_back(*c, std::move(need));
    }
    if (todo.empty())
        return;
    std::vector<std::pair<std::int64_t, Params>> params;
    for (auto& [c, need] : todo) {
        m_triedDescriptors.insert(c.id);
        params.emplace_back(c.id, m_state.paramsFor(*m_state.store, c.id));
    }
    lock.unlock();
    std::vector<StoredDescriptors> computed;
    for (size_t i = 0; i < todo.size(); ++i) {
        try { // a file that changed or vanished waits for the next index
            const Clip clip = m_state.load(todo[i].first.relPath, params[i].second);
            const RoleMap roles
                = findRoles(clip.skeleton,
                    withRememberedMapping(params[i].second, clip.skeleton, m_state.mappings.get())
                        .roleMap);
            computed.push_back(descriptorsOf(todo[i].first.id, clip, roles, todo[i].second));
        } catch (const std::exception&) {
        }
    }
    lock.lock();
    try {
        Store::Transaction tx(*m_state.store);
        for (const StoredDescriptors& d : computed)
            m_state.store->addDescriptors(d);
        tx.commit();
    } catch (const std::exception&) { // the cache is disposable: search without them
    }
    ++m_state.localWrites;
    loadSearchData();
}

void PoseIndex::prepareSearch() const
{
    std::lock_guard lock(m_state.mutex);
    loadSearchData();
}

bool PoseIndex::searchPrepared() const
{
    std::lock_guard lock(m_state.mutex);
    return m_loadedVersion >= 0 && m_loadedLocalWrites == m_state.localWrites;
}

std::vector<PoseIndex::Match> PoseIndex::similar(
    std::int64_t clipId, int frame, int top, bool mirror) const
{
    SimilarOptions options;
    options.top = top;
    options.mirror = mirror;
    return similar(clipId, frame, options);
}

std::vector<PoseIndex::Match> PoseIndex::similar(
    std::int64_t clipId, int frame, const SimilarOptions& options) const
{
    const bool mirror = options.mirror;
    std::unique_lock lock(m_state.mutex);
    loadSearchData();
    const std::map<std::int64_t, KeyposeEdits> edits = m_state.store->allEdits();
    std::set<std::int64_t> missing;
    for (const StoredClip& c : m_state.store->clips())
        if (c.missing)
            missing.insert(c.id);

    // The query: a stored descriptor, or computed from the file for any other frame.
    Descriptor query {};
    if (const long i = entryOf(clipId, frame); i >= 0) {
        std::copy_n(m_values.begin() + i * kDescriptorSize, kDescriptorSize, query.begin());
    } else {
        const auto c = m_state.store->clip(clipId);
        if (!c)
            throw LibraryError("no clip with id " + std::to_string(clipId));
        const Params p = m_state.paramsFor(*m_state.store, clipId);
        lock.unlock();
        const Clip clip = m_state.load(c->relPath, p);
        if (frame < 0 || frame >= clip.motion.frameCount())
            throw LibraryError(c->relPath + ": error: frame " + std::to_string(frame)
                + " is outside the clip (0–" + std::to_string(clip.motion.frameCount() - 1) + ")");
        const RoleMap roles = findRoles(clip.skeleton,
            withRememberedMapping(p, clip.skeleton, m_state.mappings.get()).roleMap);
        const StoredDescriptors d = descriptorsOf(clipId, clip, roles, { frame });
        if (d.values.size() < kDescriptorSize)
            throw LibraryError(c->relPath + ": error: no human joint roles (a generic skeleton); "
                "pose search covers human skeletons only");
        std::copy_n(d.values.begin(), kDescriptorSize, query.begin());
        lock.lock();
        loadSearchData();
    }
    completeDescriptors(lock, edits, missing);
    const Descriptor queryMirrored = mirrored(query);

    // A linear scan: ~26,000 keyposes for the CMU database is well under a millisecond per
    // thousand (docs/library.md); an index only pays at millions.
    std::vector<Match> out;
    std::int64_t current = -1;
    std::set<int> keyposes;
    for (size_t i = 0; i < m_entries.size(); ++i) {
        const auto& e = m_entries[i];
        if (e.clip != current) {
            current = e.clip;
            keyposes.clear();
            if (!missing.count(e.clip)) {
                const auto& automatic = m_automatic[e.clip];
                auto ed = edits.find(e.clip);
                const std::vector<int> k
                    = ed == edits.end() ? automatic : applyEdits(automatic, ed->second);
                keyposes.insert(k.begin(), k.end());
            }
        }
        if (!keyposes.count(e.frame))
            continue;
        if (options.excludeQueryClip && e.clip == clipId)
            continue;
        const float* v = m_values.data() + i * kDescriptorSize;
        const double d = descriptorDistance(query.data(), v);
        Match match { e.clip, e.frame, d, false };
        if (mirror) {
            const double dm = descriptorDistance(queryMirrored.data(), v);
            if (dm < d)
                match = { e.clip, e.frame, dm, true };
        }
        out.push_back(match);
    }
    auto byDistance = [](const Match& a, const Match& b) {
        return a.distance != b.distance ? a.distance < b.distance
                                        : std::tie(a.clip, a.frame) < std::tie(b.clip, b.frame);
    };
    if (options.accept) {
        // Asked once per clip, not per keypose (the window's predicate looks a row up).
        std::map<std::int64_t, bool> allowed;
        std::erase_if(out, [&](const Match& mt) {
            auto [it, fresh] = allowed.try_emplace(mt.clip, false);
            if (fresh)
                it->second = options.accept(mt.clip);
            return !it->second;
        });
    }
    if (options.bestPerClip) {
        // Each clip's nearest keypose (ties: the earlier frame, as byDistance orders them).
        std::map<std::int64_t, Match> best;
        for (const Match& mt : out) {
            auto [it, fresh] = best.try_emplace(mt.clip, mt);
            if (!fresh && byDistance(mt, it->second))
                it->second = mt;
        }
        out.clear();
        for (const auto& [id, mt] : best)
            out.push_back(mt);
    }
    const size_t n = std::min(out.size(), static_cast<size_t>(std::max(0, options.top)));
    std::partial_sort(out.begin(), out.begin() + n, out.end(), byDistance);
    out.resize(n);
    return out;
}

} // namespace keypose::library
