// The JSON readers the fuzz harnesses found throwing what they do not document (issue 14):
// a number beyond a double ("1e999") escaped as nlohmann's out_of_range from truth, edits and
// role-mapping files, and a non-string "format" as type_error from an edits sidecar. Each must
// be a ParseError naming the file. Also roleMappingsFromJsonText, the role-mapping file's text
// entry point, on hand-worked files (the same answers as RoleMappingStore::lookup).
#include "core/evaluation/truth.h"
#include "core/keypose/edits.h"
#include "core/kinematics/role_mapping_store.h"
#include "core/model/error.h"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <unistd.h>

namespace keypose {
namespace {

using Mappings = std::map<std::string, std::map<std::string, std::string>>;

// The message of the ParseError `f` throws; "" if it throws nothing, "other: …" for another type.
template <class F> std::string parseErrorOf(F&& f)
{
    try {
        f();
    } catch (const ParseError& e) {
        return e.what();
    } catch (const std::exception& e) {
        return std::string("other: ") + e.what();
    }
    return "";
}

TEST(JsonReaders, ANumberBeyondADoubleIsAParseError)
{
    const std::string truth = R"({"format": "keypose-truth", "version": 1, "clip": "a.bvh",
        "category": "walk", "frames": [1, 5], "made_by": "x", "tolerance": 1e999})";
    EXPECT_EQ(parseErrorOf([&] { truthFromJsonText(truth, "a.truth.json"); }),
        "a.truth.json: error: expected JSON ground truth: a number is out of range");
    EXPECT_EQ(parseErrorOf([] {
        editsFromJsonText(R"({"format": "keypose-edits", "added": [-1e400]})", "a.keypose.json");
    }),
        "a.keypose.json: error: expected JSON keypose edits: a number is out of range");
    EXPECT_EQ(parseErrorOf([] { roleMappingsFromJsonText(R"({"v": 1e999})", "rm.json"); }),
        "rm.json: error: not a role-mapping file: a number is out of range");
    // A large number that is still a double reads as before.
    EXPECT_EQ(parseErrorOf([] {
        editsFromJsonText(R"({"format": "keypose-edits", "x": 1e300, "added": [2]})", "e");
    }),
        "");
}

TEST(JsonReaders, AnEditsFormatThatIsNotAStringIsAParseError)
{
    for (const char* format : { "5", "null", "[\"keypose-edits\"]", "{}" })
        EXPECT_EQ(parseErrorOf([&] {
            editsFromJsonText(std::string(R"({"format": )") + format + R"(, "added": [1]})", "e");
        }),
            "e:1:1: error: expected an object with \"format\": \"keypose-edits\"")
            << format;
}

TEST(JsonReaders, RoleMappingsFromTextAreWhatLookupReturns)
{
    const std::string text = R"({"version": 1, "mappings": {
        "00000000000000aa": {"LWrist": "LeftHand", "Head": "Head", "RWrist": 3},
        "00000000000000bb": {}}})";
    const Mappings want
        = { { "00000000000000aa", { { "LWrist", "LeftHand" }, { "Head", "Head" } } },
              { "00000000000000bb", {} } };
    EXPECT_EQ(roleMappingsFromJsonText(text, "rm.json"), want);
    EXPECT_EQ(roleMappingsFromJsonText("{}", "rm.json"), Mappings {});

    const auto dir = std::filesystem::temp_directory_path()
        / ("keypose-json-readers-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "role_mappings.json") << text;
    const RoleMappingStore store(dir);
    EXPECT_EQ(store.lookup("00000000000000aa"), want.at("00000000000000aa"));
    EXPECT_EQ(store.lookup("00000000000000bb"), want.at("00000000000000bb"));
    EXPECT_EQ(store.lookup("00000000000000cc"), std::nullopt);
    std::filesystem::remove_all(dir);

    EXPECT_EQ(parseErrorOf([] { roleMappingsFromJsonText(R"({"mappings": [1]})", "rm.json"); }),
        "rm.json: error: expected {\"mappings\": {signature: {role: joint}}}");
    EXPECT_NE(parseErrorOf([] {
        roleMappingsFromJsonText("{\"mappings\": ", "rm.json");
    }).rfind("rm.json: error: not a role-mapping file: ", 0),
        std::string::npos);
}

} // namespace
} // namespace keypose
