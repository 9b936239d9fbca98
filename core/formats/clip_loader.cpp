#include "core/formats/clip_loader.h"

#include "core/formats/asf_amc.h"
#include "core/formats/bvh.h"
#include "core/formats/c3d.h"
#include "core/formats/fbx.h"
#include "core/formats/gltf.h"

#include <cmath>
#include <filesystem>
#include <tuple>

namespace keypose {

Clip loadClip(const std::string& path, const LoadOptions& options)
{
    // "Fox.glb#Walk": one animation of a glTF file (the first without a fragment).
    // "walk.fbx#Take 001": one take of an FBX file (the first with curves without a fragment).
    auto [file, animation] = splitGltfReference(path);
    if (animation.empty())
        std::tie(file, animation) = splitFbxReference(path);
    std::string ext = std::filesystem::path(file).extension().string();
    for (char& c : ext)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (options.fps
        && !(std::isfinite(*options.fps) && *options.fps >= 1.0 / kMaxFrameTime
             && *options.fps <= 1.0 / kMinFrameTime))
        throw ParseError(path, 0, 0,
            "expected a frame rate from 0.1 to 10,000 fps, found " + std::to_string(*options.fps));
    if (ext == ".bvh") {
        Clip clip = loadBvh(path, options.limits);
        if (options.fps)
            clip.motion.frameTime = 1.0 / *options.fps;
        return clip;
    }
    if (ext == ".c3d") {
        Clip clip = loadC3d(path, options.limits);
        if (options.fps)
            clip.motion.frameTime = 1.0 / *options.fps;
        return clip;
    }
    if (ext == ".gltf" || ext == ".glb") {
        Clip clip = loadGltf(file, animation, options.limits);
        if (options.fps)
            clip.motion.frameTime = 1.0 / *options.fps;
        return clip;
    }
    if (ext == ".fbx") {
        Clip clip = loadFbx(file, animation, options.limits);
        if (options.fps)
            clip.motion.frameTime = 1.0 / *options.fps;
        return clip;
    }
    if (ext == ".amc") {
        const std::string asf = options.asfPath.empty() ? findAsfFor(path) : options.asfPath;
        return loadAsfAmc(asf, path, options.fps.value_or(120.0), options.limits);
    }
    if (ext == ".asf")
        throw ParseError(path, 0, 0,
            "expected a motion file (.bvh or .amc), found a skeleton (.asf); open "
            "the .amc and give this file as its skeleton");
    throw ParseError(path, 0, 0,
        "expected a .bvh, .amc, .c3d, .gltf, .glb or .fbx file, found extension '" + ext + "'");
}

} // namespace keypose
