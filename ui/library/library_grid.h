// The library grid: a QListView in icon mode with uniform tiles (Qt's recipe for thousands of
// items) drawn by TileDelegate — the clip's name, its keypose strip (as many thumbnails as fit,
// in time order), duration, keypose count and edited / problem marks. Moving the mouse across a
// tile steps through its keyposes. The grid asks the ThumbnailScheduler for the visible tiles'
// thumbnails first, then the next pages, whenever it scrolls, resizes or its rows change.
#pragma once

#include "core/library/library.h"
#include "ui/library/thumbnail_scheduler.h"

#include <QListView>
#include <QStyledItemDelegate>
#include <QTimer>
#include <algorithm>
#include <functional>
#include <iterator>
#include <vector>

class QMenu;

namespace keypose::ui {

// Tile geometry (logical pixels), shared by the delegate, the grid and the scheduler. The user
// picks the thumbnail size (kThumbSizes, issue 17); the grid then fits as many columns as tiles
// of at least minWidth() allow and widens them to fill the row, so a wider tile shows more
// keyposes. The default is the size of the fixed tiles before: 320 × 124 with 4 thumbnails.
struct TileLayout {
    static constexpr int kSpacing = 8;
    static constexpr int kPadding = 4;
    static constexpr int kGap = 2;
    static constexpr int kTextHeight = 48;  // the name and info lines under the strip
    static constexpr int kDefaultThumb = 76;  // rendered at 160 px (2× screens stay sharp)
    static constexpr int kThumbSizes[] = {48, 64, 76, 96, 128, 160, 200};
    static constexpr int kSizeCount = int(std::size(kThumbSizes));
    // Three thumbnails and the tile's padding, and never narrower than the fixed tiles were
    // (their name line): 320 px, 4 thumbnails of 76 px.
    static constexpr int minWidth(int thumb)
    {
        return std::max(3 * (thumb + kGap) - kGap + 2 * kPadding + 2, 320);
    }

    int thumb = kDefaultThumb;
    int width = minWidth(kDefaultThumb);

    int height() const { return thumb + kTextHeight; }
    QSize cell() const { return {width + kSpacing, height() + kSpacing}; }  // the grid's cell
    int stripCount() const { return std::max(1, (width - 2 * kPadding + kGap) / (thumb + kGap)); }
    // The layout for `thumb` in a grid `availableWidth` wide (its viewport, scroll bar excluded).
    static TileLayout fit(int thumb, int availableWidth);
    // The index into kThumbSizes nearest to `thumb`.
    static int sizeIndex(int thumb);
    // The keyposes a tile shows: stripCount() of them in time order, the window moved so that
    // keypose `hover` (index into keyposes; -1: none) is among them.
    std::vector<int> stripFrames(const std::vector<int>& keyposes, int hover) const;
    // The pointer `fraction` (0–1) across a tile of `count` keyposes: the keypose under it and
    // the strip's first shown keypose, chosen so that the highlighted keypose is the one drawn
    // under the pointer (issue 15). Across the tile the pointer still steps through every
    // keypose once, in time order; with more than stripCount() the strip scrolls along.
    struct Hover {
        int keypose = -1;
        int first = 0;
    };
    Hover hoverAt(int count, double fraction) const;
};

class HoverPlayer;

class LibraryGridView : public QListView {
    Q_OBJECT
public:
    explicit LibraryGridView(QWidget* parent = nullptr);

    void setScheduler(ThumbnailScheduler* scheduler);  // borrowed
    void setModel(QAbstractItemModel* model) override;

    // The thumbnail size (one of TileLayout::kThumbSizes; others snap to the nearest) and the
    // layout it gives at the grid's width now.
    void setThumbSize(int thumb);
    int thumbSize() const { return m_layout.thumb; }
    const TileLayout& tileLayout() const { return m_layout; }
    // Steps through kThumbSizes (Ctrl+wheel, Ctrl+= / Ctrl+−); clamped at both ends.
    void zoomBy(int steps);
    // The keyposes the tile at `row` cannot show (its "+N" badge), 0 when all fit.
    int hiddenKeyposes(int row) const;

    // The tile under the mouse and its keypose (index into the clip's keyposes), else -1.
    int hoveredRow() const { return m_hoverRow; }
    int hoveredKeypose() const { return m_hoverKeypose; }
    // Moves the hover as the mouse would (tests, keyboard): `fraction` 0–1 across tile `row`.
    void hoverAt(int row, double fraction);
    // The keypose frame the tile at `row` highlights (its hovered one), else -1.
    int highlightedFrame(int row) const;
    // The keypose frames the tile at `row` draws in its strip now, left to right.
    std::vector<int> stripFramesAt(int row) const;
    // The proxy rows whose tiles are (at least partly) inside the viewport, in order.
    std::vector<int> visibleRows() const;
    // The frames asked of the scheduler the last time, most urgent first (tests).
    const std::vector<ThumbnailKey>& lastRequest() const { return m_lastRequest; }
    // Coalesced: asks the scheduler after the event loop's current round.
    void scheduleThumbnails();
    void requestThumbnailsNow();
    // Hover playback (issue 17): with `plays`, the hovered tile plays its clip's motion
    // through `player` (borrowed) in its first strip cell instead of stepping keyposes;
    // `pathOf` gives a clip's file. Leaving the tile (or the grid) stops it at once.
    void setHoverPlayer(HoverPlayer* player, std::function<QString(qint64 clip)> pathOf);
    void setHoverPlays(bool plays);
    bool hoverPlays() const { return m_hoverPlays; }
    HoverPlayer* hoverPlayer() const { return m_player; }
    // Appends the window's entries (Rating ▸, Label ▸, Tags…) to a tile's context menu.
    void setMenuExtender(std::function<void(QMenu&, qint64 clip)> extender)
    {
        m_menuExtender = std::move(extender);
    }

signals:
    void openRequested(qint64 clip, int frame);                   // frame -1: the start
    void similarRequested(qint64 clip, int frame, bool mirrored);
    void thumbSizeChanged(int thumb);

protected:
    void mouseMoveEvent(QMouseEvent* event) override;
    void leaveEvent(QEvent* event) override;
    void resizeEvent(QResizeEvent* event) override;
    void scrollContentsBy(int dx, int dy) override;
    void wheelEvent(QWheelEvent* event) override;
    void contextMenuEvent(QContextMenuEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    void keyPressEvent(QKeyEvent* event) override;

private:
    void onThumbnailReady(qint64 clip, int frame);
    const library::ClipRow* clipAtRow(int row) const;
    void updateTileLayout();  // refits the tiles to the width; a new cell size relayouts
    // Selects m_anchor..index in row order; `add`: to `before`, else instead of it.
    void selectRangeTo(const QModelIndex& index, bool add, const QItemSelection& before);

    ThumbnailScheduler* m_scheduler = nullptr;
    QTimer m_requestTimer;
    int m_hoverRow = -1;
    int m_hoverKeypose = -1;
    int m_hoverFirst = 0; // the hovered tile's first keypose in its strip
    std::vector<ThumbnailKey> m_lastRequest;
    TileLayout m_layout;
    int m_wheelDelta = 0;  // Ctrl+wheel, in eighths of a degree not yet turned into a step
    std::function<void(QMenu&, qint64)> m_menuExtender;
    HoverPlayer* m_player = nullptr;
    std::function<QString(qint64)> m_pathOf;
    bool m_hoverPlays = false;
    void updateHoverPlayback();
    QPersistentModelIndex m_anchor; // Shift-selections run from here
    bool m_extending = false;       // a Shift press or key is moving the current tile
};

class TileDelegate : public QStyledItemDelegate {
    Q_OBJECT
public:
    TileDelegate(LibraryGridView* grid, ThumbnailScheduler* scheduler, QObject* parent = nullptr);
    void paint(QPainter* painter, const QStyleOptionViewItem& option,
               const QModelIndex& index) const override;
    QSize sizeHint(const QStyleOptionViewItem& option, const QModelIndex& index) const override;

private:
    LibraryGridView* m_grid;
    ThumbnailScheduler* m_scheduler;
};

}  // namespace keypose::ui
