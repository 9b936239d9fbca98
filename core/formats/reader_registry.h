// The clip readers behind one registry (issue 15: "a new format is one module"): each format is
// one entry — its name, the extensions it reads, whether one file holds several clips named by
// "#part", the files it reads besides the clip's own (the .asf of an .amc) and its read function.
// loadClip, the library's scanner, the CLI and the open dialogs ask the registry, never a format
// header. The list is explicit (reader_registry.cpp), not self-registration: a static library
// drops objects nothing references, and one list is easier to read (F3D lists its readers the
// same way at build time).
#pragma once

#include "core/formats/clip_loader.h"
#include "core/model/clip.h"

#include <string>
#include <utility>
#include <vector>

namespace keypose {

struct ClipReader {
    const char* name;  // stable id, stored by the library: "bvh", "asf-amc", "c3d", "gltf", "fbx"
    const char* label; // for a person: "BVH", "ASF/AMC", …
    std::vector<std::string> extensions; // lower case with the dot: {".gltf", ".glb"}
    // Files that belong to a clip of this format but are not clips: extension, and what
    // loadClip says they are and what to open instead.
    std::vector<std::pair<std::string, std::string>> partners;
    bool hasParts = false; // "walk.fbx#Take 001", "Fox.glb#Walk": one clip of several
    // The files read besides the clip's own, e.g. the .asf of an .amc (findAsfFor); ParseError
    // when a required one is missing. Null: none.
    std::vector<std::string> (*companions)(const std::string& file) = nullptr;
    // Reads one clip: `part` is what follows '#' (empty: the reader's default). `options.fps`
    // is already checked; the reader applies it.
    Clip (*read)(const std::string& file, const std::string& part, const LoadOptions& options)
        = nullptr;
};

// Every reader, in the order the open dialogs list them.
const std::vector<ClipReader>& clipReaders();

// The reader of `path` by its extension (case ignored, "#part" ignored for readers with parts);
// nullptr when none reads it.
const ClipReader* readerFor(const std::string& path);

// The reader of a file by its own extension (case ignored; a '#' is part of the name): what a
// folder scan asks of each file name. nullptr when none reads it.
const ClipReader* readerForFile(const std::string& file);

// "walk.fbx#Take 001" → {"walk.fbx", "Take 001"}; a '#' that does not follow the extension of a
// reader with parts is part of the file name ({path, ""}).
std::pair<std::string, std::string> splitClipReference(const std::string& path);

// The files `path`'s reader reads besides the clip's own (empty when none or no reader); throws
// ParseError when a required one is missing (an .amc without its .asf).
std::vector<std::string> companionFiles(const std::string& path);

// "*.bvh *.amc *.c3d *.gltf *.glb *.fbx": every clip extension, for an open dialog's filter.
std::string clipFilePatterns();

// True when some reader reads files with this extension (lower case, with the dot).
bool isClipExtension(const std::string& ext);

}  // namespace keypose
