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
#include <functional>
#include <vector>

class QMenu;

namespace keypose::ui {

// Tile geometry (logical pixels), shared by the delegate, the grid and the scheduler.
struct TileLayout {
    static constexpr int kWidth = 320;
    static constexpr int kHeight = 124;
    static constexpr int kSpacing = 8;
    static constexpr int kPadding = 4;
    static constexpr int kThumb = 76;  // shown size; rendered at 160 px (2× screens stay sharp)
    static constexpr int kGap = 2;
    static constexpr int kStripCount = (kWidth - 2 * kPadding + kGap) / (kThumb + kGap);
    // The keyposes a tile shows: kStripCount of them in time order, the window moved so that
    // keypose `hover` (index into keyposes; -1: none) is among them.
    static std::vector<int> stripFrames(const std::vector<int>& keyposes, int hover);
    // The pointer `fraction` (0–1) across a tile of `count` keyposes: the keypose under it and
    // the strip's first shown keypose, chosen so that the highlighted keypose is the one drawn
    // under the pointer (issue 15). Across the tile the pointer still steps through every
    // keypose once, in time order; with more than kStripCount the strip scrolls along.
    struct Hover {
        int keypose = -1;
        int first = 0;
    };
    static Hover hoverAt(int count, double fraction);
};

class LibraryGridView : public QListView {
    Q_OBJECT
public:
    explicit LibraryGridView(QWidget* parent = nullptr);

    void setScheduler(ThumbnailScheduler* scheduler);  // borrowed
    void setModel(QAbstractItemModel* model) override;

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
    // Appends the window's entries (Rating ▸, Label ▸, Tags…) to a tile's context menu.
    void setMenuExtender(std::function<void(QMenu&, qint64 clip)> extender)
    {
        m_menuExtender = std::move(extender);
    }

signals:
    void openRequested(qint64 clip, int frame);                   // frame -1: the start
    void similarRequested(qint64 clip, int frame, bool mirrored);

protected:
    void mouseMoveEvent(QMouseEvent* event) override;
    void leaveEvent(QEvent* event) override;
    void resizeEvent(QResizeEvent* event) override;
    void scrollContentsBy(int dx, int dy) override;
    void contextMenuEvent(QContextMenuEvent* event) override;

private:
    void onThumbnailReady(qint64 clip, int frame);
    const library::ClipRow* clipAtRow(int row) const;

    ThumbnailScheduler* m_scheduler = nullptr;
    QTimer m_requestTimer;
    int m_hoverRow = -1;
    int m_hoverKeypose = -1;
    int m_hoverFirst = 0; // the hovered tile's first keypose in its strip
    std::vector<ThumbnailKey> m_lastRequest;
    std::function<void(QMenu&, qint64)> m_menuExtender;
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
