// Per-frame changes and the three-way merge of another writer's changes (issue 14): hand-worked
// cases for keypose edits, marked frames and ground truth.
#include "core/evaluation/truth.h"
#include "core/keypose/edits.h"

#include <gtest/gtest.h>

using namespace keypose;

namespace {
KeyposeEdits edits(std::map<int, bool> o)
{
    return KeyposeEdits { std::move(o) };
}
} // namespace

TEST(EditChanges, NamesOnlyTheFramesThatDiffer)
{
    const KeyposeEdits from = edits({ { 10, true }, { 20, false }, { 30, true } });
    const KeyposeEdits to = edits({ { 10, true }, { 20, true }, { 40, false } });
    const EditChanges c = editChanges(from, to);
    // 10 unchanged; 20 false→true; 30 dropped (back to automatic); 40 new.
    const EditChanges expected { { 20, true }, { 30, std::nullopt }, { 40, false } };
    EXPECT_EQ(c, expected);
    KeyposeEdits applied = from;
    applyChanges(applied, c);
    EXPECT_EQ(applied, to);
    EXPECT_TRUE(editChanges(to, to).empty());
}

TEST(EditChanges, ApplyLeavesOtherFramesAlone)
{
    KeyposeEdits stored = edits({ { 5, true }, { 7, false } }); // another writer's frames
    applyChanges(stored, { { 9, true }, { 7, std::nullopt } });
    EXPECT_EQ(stored, edits({ { 5, true }, { 9, true } }));
}

TEST(MergeEdits, OwnChangesWinOthersTakeTheStoredValue)
{
    // base: what the window last stored. local: it then added 50 and removed 60's override.
    // stored: meanwhile a script added 70, removed 80 (automatic) and set 50 to false.
    const KeyposeEdits base = edits({ { 60, true }, { 90, true } });
    const KeyposeEdits local = edits({ { 50, true }, { 90, true } });
    const KeyposeEdits stored
        = edits({ { 50, false }, { 60, true }, { 70, true }, { 80, false }, { 90, true } });
    const KeyposeEdits merged = mergeEdits(base, local, stored);
    // 50: changed here → true (last writer wins); 60: dropped here → gone; 70, 80: theirs;
    // 90: untouched by both.
    EXPECT_EQ(merged, edits({ { 50, true }, { 70, true }, { 80, false }, { 90, true } }));
    // Nothing changed here: the stored set, whole.
    EXPECT_EQ(mergeEdits(base, base, stored), stored);
    // Nothing changed there: this writer's set.
    EXPECT_EQ(mergeEdits(base, local, base), local);
}

TEST(MergeFrames, AddedAndRemovedOnBothSides)
{
    const std::set<int> base { 1, 2, 3 };
    const std::set<int> local { 1, 3, 4 }; // removed 2, added 4
    const std::set<int> stored { 1, 2, 5 }; // removed 3, added 5
    EXPECT_EQ(mergeFrames(base, local, stored), (std::set<int> { 1, 4, 5 }));
}

TEST(MergeTruth, MarksFromBothWritersAndTheFieldsOfWhoChangedThem)
{
    GroundTruth base;
    base.clip = "07_01.bvh";
    base.category = "walk";
    base.frames = { 10, 50 };
    GroundTruth local = base;
    local.frames = { 10, 50, 90 };
    GroundTruth stored = base;
    stored.frames = { 10, 50, 130 };
    stored.madeBy = "script";
    auto merged = mergeTruth(base, local, stored);
    ASSERT_TRUE(merged);
    EXPECT_EQ(merged->frames, (std::vector<int> { 10, 50, 90, 130 }));
    EXPECT_EQ(merged->madeBy, "script"); // this writer changed no field: the stored ones
    local.category = "run";
    merged = mergeTruth(base, local, stored);
    ASSERT_TRUE(merged);
    EXPECT_EQ(merged->category, "run");
    EXPECT_EQ(merged->madeBy, ""); // this writer's fields, all of them
    // A truth made here while none was stored, and none stored since: this writer's.
    merged = mergeTruth(std::nullopt, local, std::nullopt);
    ASSERT_TRUE(merged);
    EXPECT_EQ(merged->frames, local.frames);
    // Every mark removed on both sides: no truth.
    GroundTruth none = base;
    none.frames = {};
    EXPECT_FALSE(mergeTruth(base, none, std::nullopt));
    // Removed here, another writer's mark added meanwhile: that mark survives.
    GroundTruth theirs = base;
    theirs.frames = { 10, 50, 70 };
    merged = mergeTruth(base, none, theirs);
    ASSERT_TRUE(merged);
    EXPECT_EQ(merged->frames, (std::vector<int> { 70 }));
}
