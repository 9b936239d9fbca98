// The library's parts used through the store interface (store.h) with a second, in-memory
// implementation (memory_store.h): the scanner on copies of real clips gives the same
// identities in memory as in SQLite, and follows the identity rules of docs/library.md worked
// out by hand; the pose index ranks hand-made descriptors with no SQLite and no file read.
#include "core/keypose/edits.h"
#include "core/library/library_state.h"
#include "core/kinematics/pose_descriptor.h"
#include "core/library/pose_index.h"
#include "core/library/scanner.h"
#include "core/library/sqlite_store.h"
#include "memory_store.h"
#include "test_support.h"

#include <cmath>
#include <filesystem>

namespace keypose::library {
namespace {

namespace fs = std::filesystem;
using fake::MemoryStore;
using keypose::test::TempDir;

StoredClip named(std::int64_t id, const std::string& relPath)
{
    StoredClip c;
    c.id = id;
    c.relPath = relPath;
    return c;
}

const Pool kSerial = [](int count, const std::function<void(int)>& task) {
    for (int i = 0; i < count; ++i)
        task(i);
};

class ScannerOnTwoStores : public ::testing::Test {
protected:
    TempDir tmp;
    fs::path root;
    std::unique_ptr<SqliteStore> sqlite;
    MemoryStore memory;

    void SetUp() override
    {
        if (!fs::exists(keypose::test::mocapDir() / "bvh/07_01.bvh")) {
            if (keypose::test::inCi())
                FAIL() << "missing real clips in " << keypose::test::mocapDir() << " (CI=true)";
            GTEST_SKIP() << "missing real clips in " << keypose::test::mocapDir();
        }
        root = tmp.path / "lib";
        for (const char* rel : { "bvh/07_01.bvh", "bvh/05_20.bvh", "asf-amc/07.asf",
                 "asf-amc/07_02.amc" }) {
            fs::create_directories((root / rel).parent_path());
            fs::copy_file(keypose::test::mocapDir() / rel, root / rel);
            fs::permissions(root / rel, fs::perms::owner_write, fs::perm_options::add);
        }
        fs::create_directories(tmp.path / "db");
        sqlite = std::make_unique<SqliteStore>((tmp.path / "db").string());
    }

    // One scanner step on both stores; both must count the same.
    IndexSummary identify()
    {
        IndexSummary a, b;
        identifyFiles(*sqlite, root.string(), false, kSerial, [] { return false; }, a);
        identifyFiles(memory, root.string(), false, kSerial, [] { return false; }, b);
        EXPECT_EQ(a.added, b.added);
        EXPECT_EQ(a.changed, b.changed);
        EXPECT_EQ(a.unchanged, b.unchanged);
        EXPECT_EQ(a.moved, b.moved);
        EXPECT_EQ(a.failed, b.failed);
        expectSameClips();
        return a;
    }

    void expectSameClips()
    {
        const std::vector<StoredClip> s = sqlite->clips(), m = memory.clips();
        ASSERT_EQ(s.size(), m.size());
        for (size_t i = 0; i < s.size(); ++i) {
            SCOPED_TRACE(s[i].relPath);
            EXPECT_EQ(s[i].id, m[i].id);
            EXPECT_EQ(s[i].relPath, m[i].relPath);
            EXPECT_EQ(s[i].format, m[i].format);
            EXPECT_EQ(s[i].size, m[i].size);
            EXPECT_EQ(s[i].mtimeNs, m[i].mtimeNs);
            EXPECT_EQ(s[i].contentHash, m[i].contentHash);
            EXPECT_EQ(s[i].missing, m[i].missing);
        }
        const auto se = sqlite->allEdits(), me = memory.allEdits();
        ASSERT_EQ(se.size(), me.size());
        for (const auto& [id, e] : se) {
            ASSERT_TRUE(me.count(id));
            EXPECT_EQ(e.overrides, me.at(id).overrides);
        }
    }

    std::optional<StoredClip> byPath(const Store& store, const std::string& rel) const
    {
        for (const StoredClip& c : store.clips())
            if (c.relPath == rel)
                return c;
        return std::nullopt;
    }
};

TEST_F(ScannerOnTwoStores, IdentitiesAgreeAndFollowTheRules)
{
    // A sidecar beside a clip comes in once, when the clip is added.
    KeyposeEdits sidecar;
    sidecar.overrides = { { 12, true }, { 40, false } };
    saveEdits(sidecarPath((root / "bvh/07_01.bvh").string()), "07_01.bvh", sidecar);

    IndexSummary s = identify();
    EXPECT_EQ(s.added, 3); // two BVH and one AMC; the .asf is the AMC's, no clip of its own
    const auto walk = byPath(*sqlite, "bvh/07_01.bvh");
    const auto run = byPath(*sqlite, "bvh/05_20.bvh");
    const auto amc = byPath(*sqlite, "asf-amc/07_02.amc");
    ASSERT_TRUE(walk && run && amc);
    EXPECT_EQ(amc->format, "asf-amc");
    EXPECT_EQ(sqlite->edits(walk->id).overrides, sidecar.overrides);

    s = identify(); // nothing changed
    EXPECT_EQ(s.added + s.moved + s.changed, 0);
    EXPECT_EQ(s.unchanged, 3);

    // A move (one gone clip, one new path with its hash) keeps the id; a gone file leaves its
    // clip missing; an identical copy beside a clip still there is a new clip, not a move.
    fs::create_directories(root / "moved");
    fs::rename(root / "bvh/05_20.bvh", root / "moved/05_20.bvh");
    fs::remove(root / "asf-amc/07_02.amc");
    fs::copy_file(root / "bvh/07_01.bvh", root / "bvh/copy.bvh");
    s = identify();
    EXPECT_EQ(s.moved, 1);
    EXPECT_EQ(s.added, 1);
    const auto movedRun = byPath(*sqlite, "moved/05_20.bvh");
    ASSERT_TRUE(movedRun);
    EXPECT_EQ(movedRun->id, run->id);
    EXPECT_FALSE(movedRun->missing);
    EXPECT_TRUE(sqlite->clip(amc->id)->missing);
    const auto copy = byPath(*sqlite, "bvh/copy.bvh");
    ASSERT_TRUE(copy);
    EXPECT_NE(copy->id, walk->id);
    EXPECT_EQ(copy->contentHash, walk->contentHash);

    // Two identical files renamed together: which is which cannot be told, so no move — two
    // new clips, and both old ones missing with their edits (never one file's edits on another).
    fs::rename(root / "bvh/07_01.bvh", root / "bvh/a.bvh");
    fs::rename(root / "bvh/copy.bvh", root / "bvh/b.bvh");
    s = identify();
    EXPECT_EQ(s.moved, 0);
    EXPECT_EQ(s.added, 2);
    EXPECT_TRUE(sqlite->clip(walk->id)->missing);
    EXPECT_TRUE(sqlite->clip(copy->id)->missing);
    EXPECT_EQ(sqlite->edits(walk->id).overrides, sidecar.overrides);

    // The AMC back where it was: the same clip, no longer missing.
    fs::copy_file(keypose::test::mocapDir() / "asf-amc/07_02.amc", root / "asf-amc/07_02.amc");
    s = identify();
    EXPECT_FALSE(sqlite->clip(amc->id)->missing);
}

// The pose index over hand-made descriptors in the in-memory store: the query's own stored
// descriptor, distances δ/√16 for a δ on one coordinate (RMS over the 16 joints), keyposes
// after edits, missing clips left out, and the options applied as documented.
class PoseIndexInMemory : public ::testing::Test {
protected:
    TempDir tmp;
    LibraryState state;
    MemoryStore* store = nullptr;
    Descriptor base {};

    void SetUp() override
    {
        state.location.root = tmp.path.string();
        state.location.dbDir = tmp.path.string();
        state.realRoot = tmp.path.string();
        auto owned = std::make_unique<MemoryStore>();
        store = owned.get();
        state.store = std::move(owned);
        base[0] = 0.3f; // asymmetric: its mirror image differs from it
        add(named(1, "one.bvh"), { 10, 20 }, { { 10, 0.f }, { 20, 0.8f } });
        add(named(2, "two.bvh"), { 5, 7 }, { { 5, 0.2f }, { 6, 0.4f }, { 7, 0.f } });
        add(named(3, "gone.bvh"), { 1 }, { { 1, 0.f } });
        // Clip 2: frame 6 made a keypose by hand, frame 7 unmade; clip 3's file is gone.
        Store::Transaction tx(*store);
        store->setOverride(2, 6, true, 0);
        store->setOverride(2, 7, false, 0);
        StoredClip gone = *store->clip(3);
        gone.missing = true;
        store->updateClip(gone);
        tx.commit();
    }

    // A clip with automatic keyposes and descriptors base + δ on coordinate 0.
    void add(StoredClip c, std::vector<int> keyposes, std::vector<std::pair<int, float>> frames)
    {
        {
            Store::Transaction tx(*store);
            store->insertClip(c);
            tx.commit();
        }
        CacheEntry e;
        e.clipId = c.id;
        e.automatic = keyposes;
        StoredDescriptors d;
        d.clipId = c.id;
        for (auto [f, delta] : frames) {
            Descriptor v = base;
            v[0] += delta;
            d.frames.push_back(f);
            d.values.insert(d.values.end(), v.begin(), v.end());
        }
        store->storeResult(e, {}, d);
    }

    static std::vector<std::tuple<std::int64_t, int, bool>> keys(
        const std::vector<PoseIndex::Match>& ms)
    {
        std::vector<std::tuple<std::int64_t, int, bool>> out;
        for (const auto& m : ms)
            out.emplace_back(m.clip, m.frame, m.mirrored);
        return out;
    }
};

TEST_F(PoseIndexInMemory, RanksKeyposesByHandWorkedDistances)
{
    PoseIndex index(state);
    EXPECT_FALSE(index.searchPrepared());
    index.prepareSearch();
    EXPECT_TRUE(index.searchPrepared());

    const auto all = index.similar(1, 10);
    using K = std::vector<std::tuple<std::int64_t, int, bool>>;
    // Clip 2's frame 7 is no keypose after the edit; clip 3 is missing; frame 6 was added.
    EXPECT_EQ(keys(all),
        (K { { 1, 10, false }, { 2, 5, false }, { 2, 6, false }, { 1, 20, false } }));
    ASSERT_EQ(all.size(), 4u);
    EXPECT_NEAR(all[0].distance, 0.0, 1e-7);
    EXPECT_NEAR(all[1].distance, 0.2 / std::sqrt(16.0), 1e-6);
    EXPECT_NEAR(all[2].distance, 0.4 / std::sqrt(16.0), 1e-6);
    EXPECT_NEAR(all[3].distance, 0.8 / std::sqrt(16.0), 1e-6);

    PoseIndex::SimilarOptions o;
    o.excludeQueryClip = true;
    EXPECT_EQ(keys(index.similar(1, 10, o)), (K { { 2, 5, false }, { 2, 6, false } }));
    o = {};
    o.bestPerClip = true;
    EXPECT_EQ(keys(index.similar(1, 10, o)), (K { { 1, 10, false }, { 2, 5, false } }));
    o = {};
    o.accept = [](std::int64_t clip) { return clip != 2; };
    EXPECT_EQ(keys(index.similar(1, 10, o)), (K { { 1, 10, false }, { 1, 20, false } }));
    o = {};
    o.top = 2;
    EXPECT_EQ(keys(index.similar(1, 10, o)), (K { { 1, 10, false }, { 2, 5, false } }));
}

TEST_F(PoseIndexInMemory, AMirroredPoseIsFoundAtDistanceZero)
{
    // Clip 4's only keypose is the query pose mirrored left↔right.
    const Descriptor m = mirrored(base);
    {
        Store::Transaction tx(*store);
        store->insertClip(named(4, "mirror.bvh"));
        tx.commit();
    }
    CacheEntry e;
    e.clipId = 4;
    e.automatic = { 3 };
    StoredDescriptors d { 4, { 3 }, std::vector<float>(m.begin(), m.end()) };
    store->storeResult(e, {}, d);

    PoseIndex index(state);
    const auto plain = index.similar(1, 10, 50, false);
    const auto withMirror = index.similar(1, 10, 50, true);
    // Unmirrored it differs by 0.3 on two coordinates: √(2·0.09/16).
    auto find = [](const std::vector<PoseIndex::Match>& ms, std::int64_t clip) {
        return *std::find_if(ms.begin(), ms.end(), [&](const auto& x) { return x.clip == clip; });
    };
    EXPECT_NEAR(find(plain, 4).distance, std::sqrt(2 * 0.09 / 16), 1e-6);
    EXPECT_FALSE(find(plain, 4).mirrored);
    EXPECT_NEAR(find(withMirror, 4).distance, 0.0, 1e-7);
    EXPECT_TRUE(find(withMirror, 4).mirrored);
    // Ties rank by clip then frame: the query's own pose first.
    ASSERT_GE(withMirror.size(), 2u);
    EXPECT_EQ(withMirror[0].clip, 1);
    EXPECT_EQ(withMirror[1].clip, 4);
}

} // namespace
} // namespace keypose::library
