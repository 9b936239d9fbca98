// The small parts of the library reached from the façade (library.h): curating (ratings,
// labels, tags), settings (parameters, following links), the thumbnail cache, and the clips as
// files (look-up by path, sidecar import and export, forgetting a missing clip). Each call is
// one transaction on the callers' connection (docs/library.md "Guarantees").
#pragma once

#include "core/keypose/edits.h"
#include "core/keypose/params.h"
#include "core/library/curation.h"
#include "core/library/library_types.h"

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace keypose::library {

struct LibraryState;

class Curating {
public:
    explicit Curating(LibraryState& state)
        : m_state(state)
    {
    }
    // Curating (issue 17): each call is one transaction over the clips given (a multi-selection,
    // the CLI's CLIP…), one row written per clip — an UPDATE of its rating or label column, a
    // tag row inserted or deleted — never a clip's whole set replaced, so writers of other
    // clips, columns or tags never lose theirs. Each bumps userDataStamp(). LibraryError for a
    // rating outside 0–5, an unknown clip id (nothing stored), or a tag normaliseTag refuses.
    void setRating(const std::vector<std::int64_t>& ids, int rating);
    void setLabel(const std::vector<std::int64_t>& ids, ColourLabel label);
    // The tag as normaliseTag makes it; a clip that has it in another case keeps its spelling.
    void addTag(const std::vector<std::int64_t>& ids, const std::string& tag);
    void removeTag(const std::vector<std::int64_t>& ids, const std::string& tag);
    // The clip's rating, label and tags (a clip that does not exist: LibraryError).
    Curation curation(std::int64_t id) const;
    // Every tag used in the library, once (the first spelling, sorted without regard to case).
    std::vector<std::string> allTags() const;

private:
    LibraryState& m_state;
};

// Parameters per library and per clip (the clip's view: Library::clipParams), and whether
// links to outside the library are followed.
class LibrarySettings {
public:
    explicit LibrarySettings(LibraryState& state)
        : m_state(state)
    {
    }
    // Whether symlinks to outside the library are indexed and read (library.db meta
    // "follow_links"; `keypose-cli index --follow-links` / `--no-follow-links`). Default false.
    bool followLinks() const;
    void setFollowLinks(bool follow);
    // Parameters per library and per clip (override), stored with each result.
    Params libraryParams() const;
    // Replaces every stored parameter with `p`'s: a concurrent change of another parameter is
    // lost; setLibraryParam changes one.
    void setLibraryParams(const Params& p);
    // One NAME=VALUE (Params::set names) stored as that row alone; AnalysisError when invalid.
    void setLibraryParam(const std::string& name, const std::string& value);
    // Several NAME=VALUE rows in one transaction, validated together (`index --param …`).
    void changeLibraryParams(const std::vector<std::pair<std::string, std::string>>& changes);
    // The clip's overrides as NAME=VALUE pairs (Params::set names); empty = none. Replaces the
    // clip's whole set; setClipParam changes one.
    void setClipOverrides(
        std::int64_t id, const std::vector<std::pair<std::string, std::string>>& o);
    // One override of a clip stored as that row alone (nullopt: back to the library's value);
    // AnalysisError when invalid.
    void setClipParam(
        std::int64_t id, const std::string& name, const std::optional<std::string>& value);
    // Several of the clip's overrides, one row each, in one transaction, validated together
    // with the clip's other parameters (the library window's Re-analyse with Parameters…);
    // the clip's other overrides are kept. AnalysisError when invalid, LibraryError for an
    // unknown clip; nothing stored then.
    void changeClipParams(
        std::int64_t id, const std::vector<std::pair<std::string, std::string>>& changes);

private:
    LibraryState& m_state;
};

class Thumbnails {
public:
    explicit Thumbnails(LibraryState& state)
        : m_state(state)
    {
    }
    // Thumbnails cache (PNG bytes), keyed by clip, frame, size; the GUI renders them.
    std::optional<std::vector<unsigned char>> thumbnail(std::int64_t id, int frame, int size) const;
    void storeThumbnail(
        std::int64_t id, int frame, int size, const std::vector<unsigned char>& png);

private:
    LibraryState& m_state;
};

// The clips as files: the row of a path, the edits brought in from a sidecar and written out
// to one, and a clip whose file is gone forgotten.
class ClipFiles {
public:
    explicit ClipFiles(LibraryState& state)
        : m_state(state)
    {
    }
    std::optional<ClipRow> clipByPath(const std::string& relPath) const;
    // Replaces the clip's whole set: a second writer's edits in between are lost. Only for
    // importing a sidecar into a new clip (and the library window until it saves per frame);
    // every other edit goes through setOverride / changeOverrides / resetEdits.
    void setEdits(std::int64_t id, const KeyposeEdits& edits);
    // Writes the clip's edits to a sidecar (default: "<clip>.keypose.json" beside it).
    void exportEdits(std::int64_t id, const std::string& sidecar = {}) const;
    // Drops a missing clip and its edits for good (`keypose-cli forget`). False if not missing.
    bool forget(std::int64_t id);

private:
    LibraryState& m_state;
};

} // namespace keypose::library
