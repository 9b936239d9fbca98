// The aligned contact sheet (issue 19; `keypose-cli thumbnails --align`): one row per clip, one
// column per row of an alignment (core/keypose/alignment.h) — its matched keyposes side by side,
// an empty cell where a clip has no partner.
#pragma once

#include "core/keypose/alignment.h"
#include "core/model/clip.h"
#include "ui/export/thumbnail_renderer.h"

#include <QImage>
#include <QStringList>
#include <vector>

namespace keypose::ui {

// `clips` as drawn (upright), in the alignment's clip order; `names` label the rows. Cells are
// `options.size` scaled to at most 256 px, smaller (≥ 64 px) when the page would pass ~64
// megapixels. Throws std::invalid_argument when the clips and the alignment disagree.
QImage alignedSheet(ThumbnailRenderer& renderer, const std::vector<const Clip*>& clips,
    const QStringList& names, const Alignment& alignment, const ThumbnailOptions& options);

// Layout of alignedSheet's page, for tests: where cell (clip, column) is.
struct AlignedSheetLayout {
    QSize cell;
    int left = 0; // x of the first column
    int top = 0;  // y of the first row
    int columnStep = 0, rowStep = 0;
    QRect cellRect(int clip, int column) const
    {
        return QRect(left + column * columnStep, top + clip * rowStep, cell.width(),
            cell.height());
    }
};
AlignedSheetLayout alignedSheetLayout(
    int clips, int columns, const QStringList& names, const ThumbnailOptions& options);

}  // namespace keypose::ui
