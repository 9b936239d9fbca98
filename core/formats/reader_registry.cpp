#include "core/formats/reader_registry.h"

#include "core/formats/asf_amc.h"
#include "core/formats/bvh.h"
#include "core/formats/c3d.h"
#include "core/formats/fbx.h"
#include "core/formats/gltf.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace keypose {
namespace {

std::string lowerExtension(const std::string& file)
{
    std::string ext = std::filesystem::path(file).extension().string();
    for (char& c : ext)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

// A reader whose file has its own rate: an --fps given overrides it.
Clip withRate(Clip clip, const LoadOptions& options)
{
    if (options.fps)
        clip.motion.frameTime = 1.0 / *options.fps;
    return clip;
}

Clip readBvh(const std::string& file, const std::string&, const LoadOptions& options)
{
    return withRate(loadBvh(file, options.limits), options);
}

Clip readC3d(const std::string& file, const std::string&, const LoadOptions& options)
{
    return withRate(loadC3d(file, options.limits), options);
}

Clip readGltf(const std::string& file, const std::string& part, const LoadOptions& options)
{
    return withRate(loadGltf(file, part, options.limits), options);
}

Clip readFbx(const std::string& file, const std::string& part, const LoadOptions& options)
{
    return withRate(loadFbx(file, part, options.limits), options);
}

// AMC has no rate of its own: 120 fps (the CMU capture rate) unless one is given.
Clip readAmc(const std::string& file, const std::string&, const LoadOptions& options)
{
    const std::string asf = !options.asfPath.empty() ? options.asfPath
        : !options.companions.empty()                ? options.companions.front()
                                                     : findAsfFor(file);
    return loadAsfAmc(asf, file, options.fps.value_or(120.0), options.limits);
}

std::vector<std::string> amcCompanions(const std::string& file) { return { findAsfFor(file) }; }

const ClipReader* byExtension(const std::string& ext)
{
    for (const ClipReader& r : clipReaders())
        if (std::find(r.extensions.begin(), r.extensions.end(), ext) != r.extensions.end())
            return &r;
    return nullptr;
}

}  // namespace

const std::vector<ClipReader>& clipReaders()
{
    // A new format: its module in core/formats and one line here.
    static const std::vector<ClipReader> readers = {
        { "bvh", "BVH", { ".bvh" }, {}, false, nullptr, readBvh },
        { "asf-amc", "ASF/AMC", { ".amc" },
            { { ".asf", "a skeleton (.asf); open the .amc and give this file as its skeleton" } },
            false, amcCompanions, readAmc },
        { "c3d", "C3D", { ".c3d" }, {}, false, nullptr, readC3d },
        { "gltf", "glTF", { ".gltf", ".glb" }, {}, true, nullptr, readGltf },
        { "fbx", "FBX", { ".fbx" }, {}, true, nullptr, readFbx },
    };
    return readers;
}

std::pair<std::string, std::string> splitClipReference(const std::string& path)
{
    const auto hash = path.rfind('#');
    if (hash == std::string::npos)
        return { path, {} };
    std::string file = path.substr(0, hash);
    const ClipReader* reader = byExtension(lowerExtension(file));
    if (!reader || !reader->hasParts)
        return { path, {} };
    return { std::move(file), path.substr(hash + 1) };
}

const ClipReader* readerFor(const std::string& path)
{
    return byExtension(lowerExtension(splitClipReference(path).first));
}

const ClipReader* readerForFile(const std::string& file)
{
    return byExtension(lowerExtension(file));
}

std::vector<std::string> companionFiles(const std::string& path)
{
    const auto [file, part] = splitClipReference(path);
    const ClipReader* reader = byExtension(lowerExtension(file));
    if (!reader || !reader->companions)
        return {};
    return reader->companions(file);
}

std::string clipFilePatterns()
{
    std::string out;
    for (const ClipReader& r : clipReaders())
        for (const std::string& ext : r.extensions)
            out += (out.empty() ? "*" : " *") + ext;
    return out;
}

bool isClipExtension(const std::string& ext) { return byExtension(ext) != nullptr; }

Clip loadClip(const std::string& path, const LoadOptions& options)
{
    const auto [file, part] = splitClipReference(path);
    const std::string ext = lowerExtension(file);
    if (options.fps
        && !(std::isfinite(*options.fps) && *options.fps >= 1.0 / kMaxFrameTime
             && *options.fps <= 1.0 / kMinFrameTime))
        throw ParseError(path, 0, 0,
            "expected a frame rate from 0.1 to 10,000 fps, found " + std::to_string(*options.fps));
    if (const ClipReader* reader = byExtension(ext))
        return reader->read(file, part, options);
    std::string expected;
    for (const ClipReader& r : clipReaders()) {
        for (const auto& [partner, what] : r.partners)
            if (partner == ext)
                throw ParseError(path, 0, 0, "expected a motion file, found " + what);
        for (const std::string& e : r.extensions)
            expected += (expected.empty() ? "" : ", ") + e;
    }
    throw ParseError(
        path, 0, 0, "expected a " + expected + " file, found extension '" + ext + "'");
}

}  // namespace keypose
