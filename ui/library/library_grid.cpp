#include "ui/library/library_grid.h"
#include "ui/library/hover_player.h"

#include "ui/library/curating.h"
#include "ui/library/library_filter.h"
#include "ui/library/library_model.h"

#include <QContextMenuEvent>
#include <QMenu>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QScrollBar>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>

namespace keypose::ui {

TileLayout TileLayout::fit(int thumb, int availableWidth)
{
    TileLayout l;
    l.thumb = kThumbSizes[sizeIndex(thumb)];
    const int least = minWidth(l.thumb);
    const int columns = std::max(1, availableWidth / (least + kSpacing));
    l.width = std::max(least, availableWidth / columns - kSpacing);
    return l;
}

int TileLayout::sizeIndex(int thumb)
{
    int best = 0;
    for (int i = 1; i < kSizeCount; ++i)
        if (std::abs(kThumbSizes[i] - thumb) < std::abs(kThumbSizes[best] - thumb))
            best = i;
    return best;
}

std::vector<int> TileLayout::stripFrames(const std::vector<int>& keyposes, int hover) const
{
    const int n = int(keyposes.size());
    const int shown = std::min(n, stripCount());
    int first = 0;
    if (hover >= 0 && n > shown)
        first = std::clamp(hover - shown / 2, 0, n - shown);
    return std::vector<int>(keyposes.begin() + first, keyposes.begin() + first + shown);
}

TileLayout::Hover TileLayout::hoverAt(int count, double fraction) const
{
    if (count <= 0)
        return {};
    const int shown = std::min(count, stripCount());
    // The strip cell under the pointer (a gap goes with the cell on its left) ...
    const double x = fraction * double(width + kSpacing) - double(kSpacing / 2 + kPadding);
    const int cell = std::clamp(int(std::floor(x / double(thumb + kGap))), 0, shown - 1);
    // ... and the keypose a scrub across the whole tile reaches there, kept among those the
    // strip can show in that cell. Both grow by at most one per step of the pointer, so the
    // result does too: no keypose is skipped.
    const int scrub = std::clamp(int(fraction * double(count)), 0, count - 1);
    const int keypose = std::clamp(scrub, cell, cell + count - shown);
    return {keypose, keypose - cell};
}

// ---- grid ----

LibraryGridView::LibraryGridView(QWidget* parent)
    : QListView(parent)
{
    setViewMode(IconMode);
    setUniformItemSizes(true);
    setMovement(Static);
    setResizeMode(Adjust);
    setWrapping(true);
    setFlow(LeftToRight);
    setSpacing(0);
    setGridSize(m_layout.cell());
    // One selection with the table (issue 17): Ctrl/Shift-click, Shift+arrows, Ctrl+A and a
    // rubber band from an empty spot.
    setSelectionMode(ExtendedSelection);
    setSelectionRectVisible(true);
    setMouseTracking(true);
    setVerticalScrollMode(ScrollPerPixel);
    verticalScrollBar()->setSingleStep(24);
    setContextMenuPolicy(Qt::DefaultContextMenu);
    setObjectName(QStringLiteral("libraryGrid"));
    m_requestTimer.setSingleShot(true);
    m_requestTimer.setInterval(0);
    connect(&m_requestTimer, &QTimer::timeout, this, &LibraryGridView::requestThumbnailsNow);
    connect(this, &QAbstractItemView::activated, this, [this](const QModelIndex& index) {
        if (const library::ClipRow* c = clipAtRow(index.row()))
            emit openRequested(c->id, highlightedFrame(index.row()));
    });
}

void LibraryGridView::setScheduler(ThumbnailScheduler* scheduler)
{
    m_scheduler = scheduler;
    connect(scheduler, &ThumbnailScheduler::ready, this, &LibraryGridView::onThumbnailReady);
    scheduleThumbnails();
}

void LibraryGridView::setModel(QAbstractItemModel* model)
{
    QListView::setModel(model);
    connect(model, &QAbstractItemModel::modelReset, this, &LibraryGridView::scheduleThumbnails);
    connect(model, &QAbstractItemModel::layoutChanged, this, &LibraryGridView::scheduleThumbnails);
    connect(model, &QAbstractItemModel::rowsInserted, this, &LibraryGridView::scheduleThumbnails);
    connect(model, &QAbstractItemModel::rowsRemoved, this, &LibraryGridView::scheduleThumbnails);
    connect(model, &QAbstractItemModel::dataChanged, this, &LibraryGridView::scheduleThumbnails);
    // The anchor of Shift-selections: where the current tile was last put without Shift.
    connect(selectionModel(), &QItemSelectionModel::currentChanged, this,
            [this](const QModelIndex& current) {
                if (!m_extending)
                    m_anchor = current;
            });
}

void LibraryGridView::selectRangeTo(
    const QModelIndex& index, bool add, const QItemSelection& before)
{
    if (!index.isValid() || !selectionModel())
        return;
    const int from = m_anchor.isValid() ? m_anchor.row() : index.row();
    QItemSelection s = add ? before : QItemSelection();
    s.merge(QItemSelection(model()->index(std::min(from, index.row()), modelColumn()),
                           model()->index(std::max(from, index.row()), modelColumn())),
            QItemSelectionModel::Select);
    // Replaces what Qt's own Shift handling selected (and its pending "current" range).
    selectionModel()->select(s, QItemSelectionModel::ClearAndSelect);
}

// Shift+click and Shift+arrows select the tiles from the anchor to the current one in the shown
// (reading) order, as file managers do; Qt's icon mode would take the rectangle between the two
// tiles' centres. Ctrl+Shift adds the range to the selection.
void LibraryGridView::mousePressEvent(QMouseEvent* event)
{
    const bool shift = event->modifiers() & Qt::ShiftModifier;
    const QItemSelection before
        = selectionModel() ? selectionModel()->selection() : QItemSelection();
    const QModelIndex index = indexAt(event->position().toPoint());
    m_extending = shift;
    QListView::mousePressEvent(event);
    m_extending = false;
    if (event->button() != Qt::LeftButton || !index.isValid())
        return;
    if (shift)
        selectRangeTo(index, event->modifiers() & Qt::ControlModifier, before);
    else
        m_anchor = index;
}

void LibraryGridView::keyPressEvent(QKeyEvent* event)
{
    const bool shift = event->modifiers() & Qt::ShiftModifier;
    const QModelIndex current = currentIndex();
    const QItemSelection before
        = selectionModel() ? selectionModel()->selection() : QItemSelection();
    m_extending = shift;
    QListView::keyPressEvent(event);
    m_extending = false;
    if (currentIndex() == current)
        return;
    if (shift)
        selectRangeTo(currentIndex(), event->modifiers() & Qt::ControlModifier, before);
    else
        m_anchor = currentIndex();
}

const library::ClipRow* LibraryGridView::clipAtRow(int row) const
{
    const auto* proxy = qobject_cast<const LibraryFilterModel*>(model());
    return proxy ? proxy->clipAt(row) : nullptr;
}

std::vector<int> LibraryGridView::visibleRows() const
{
    std::vector<int> rows;
    if (!model() || model()->rowCount() == 0)
        return rows;
    // Uniform tiles: the first visible tile is the one at the viewport's top-left grid cell;
    // rows follow in order until a tile starts below the viewport.
    const QRect view = viewport()->rect();
    QModelIndex first = indexAt(QPoint(gridSize().width() / 2, 1));
    if (!first.isValid())
        first = indexAt(QPoint(gridSize().width() / 2, gridSize().height() / 2));
    int row = first.isValid() ? first.row() : 0;
    for (const int n = model()->rowCount(); row < n; ++row) {
        const QRect r = visualRect(model()->index(row, 0));
        if (r.top() > view.bottom())
            break;
        if (r.intersects(view))
            rows.push_back(row);
    }
    return rows;
}

int LibraryGridView::highlightedFrame(int row) const
{
    const library::ClipRow* c = clipAtRow(row);
    if (!c || row != m_hoverRow || m_hoverKeypose < 0 || m_hoverKeypose >= int(c->keyposes.size()))
        return -1;
    return c->keyposes[m_hoverKeypose];
}

std::vector<int> LibraryGridView::stripFramesAt(int row) const
{
    const library::ClipRow* c = clipAtRow(row);
    if (!c)
        return {};
    if (row != m_hoverRow || m_hoverKeypose < 0)
        return m_layout.stripFrames(c->keyposes, -1);
    const int n = int(c->keyposes.size());
    const int first = std::clamp(m_hoverFirst, 0, std::max(0, n - m_layout.stripCount()));
    return std::vector<int>(c->keyposes.begin() + first,
                            c->keyposes.begin() + std::min(n, first + m_layout.stripCount()));
}

int LibraryGridView::hiddenKeyposes(int row) const
{
    const library::ClipRow* c = clipAtRow(row);
    return c ? std::max(0, int(c->keyposes.size()) - m_layout.stripCount()) : 0;
}

void LibraryGridView::setThumbSize(int thumb)
{
    const int snapped = TileLayout::kThumbSizes[TileLayout::sizeIndex(thumb)];
    if (snapped == m_layout.thumb)
        return;
    m_layout.thumb = snapped;
    updateTileLayout();
    emit thumbSizeChanged(snapped);
}

void LibraryGridView::zoomBy(int steps)
{
    const int i = std::clamp(TileLayout::sizeIndex(m_layout.thumb) + steps, 0,
                             TileLayout::kSizeCount - 1);
    setThumbSize(TileLayout::kThumbSizes[i]);
}

void LibraryGridView::updateTileLayout()
{
    // The width a vertical scroll bar leaves, whether or not it shows now: a layout that
    // depended on it would flip between column counts as the bar comes and goes.
    // QListView wraps a row once a cell would reach the viewport's last pixel: one pixel less.
    const int bar = verticalScrollBar()->sizeHint().width();
    const int available = width() - 2 * frameWidth() - bar - 1;
    const TileLayout fitted = TileLayout::fit(m_layout.thumb, available);
    if (fitted.width == m_layout.width && fitted.thumb == m_layout.thumb
        && gridSize() == fitted.cell())
        return;
    m_layout = fitted;
    setGridSize(m_layout.cell());  // relayouts the items
    viewport()->update();
    scheduleThumbnails();
}

void LibraryGridView::scheduleThumbnails()
{
    if (!m_requestTimer.isActive())
        m_requestTimer.start();
}

void LibraryGridView::requestThumbnailsNow()
{
    if (!m_scheduler || !model())
        return;
    std::vector<ThumbnailKey> wanted;
    const std::vector<int> visible = visibleRows();
    auto add = [&](int row, bool hovered) {
        const library::ClipRow* c = clipAtRow(row);
        if (!c || c->missing)
            return;
        const std::vector<int> frames = hovered
            ? c->keyposes  // the hovered tile: every keypose, the mouse is stepping through them
            : m_layout.stripFrames(c->keyposes, -1);
        for (int f : frames)
            wanted.push_back({c->id, f});
    };
    if (m_hoverRow >= 0)
        add(m_hoverRow, true);
    for (int row : visible)
        add(row, false);
    // Then the next two pages, then the page before (Dolphin reads ahead the same way).
    const int page = std::max<int>(int(visible.size()), 1);
    const int last = visible.empty() ? -1 : visible.back();
    const int first = visible.empty() ? 0 : visible.front();
    for (int row = last + 1; row <= last + 2 * page && row < model()->rowCount(); ++row)
        add(row, false);
    for (int row = first - 1; row >= 0 && row >= first - page; --row)
        add(row, false);
    m_lastRequest = wanted;
    m_scheduler->request(wanted);
}

void LibraryGridView::onThumbnailReady(qint64 clip, int frame)
{
    const auto* proxy = qobject_cast<const LibraryFilterModel*>(model());
    if (!proxy)
        return;
    const QModelIndex index = proxy->indexOfId(clip);
    if (!index.isValid())
        return;
    const QRect r = visualRect(index);
    if (r.intersects(viewport()->rect()))
        viewport()->update(r);
}

void LibraryGridView::setHoverPlayer(HoverPlayer* player, std::function<QString(qint64)> pathOf)
{
    m_player = player;
    m_pathOf = std::move(pathOf);
    connect(player, &HoverPlayer::frameReady, viewport(), [this](qint64 clip) {
        const auto* proxy = qobject_cast<const LibraryFilterModel*>(model());
        if (const QModelIndex index = proxy ? proxy->indexOfId(clip) : QModelIndex();
            index.isValid())
            viewport()->update(visualRect(index));
    });
}

void LibraryGridView::setHoverPlays(bool plays)
{
    if (plays == m_hoverPlays)
        return;
    m_hoverPlays = plays;
    const int row = m_hoverRow;
    hoverAt(-1, 0); // the hover starts again in the new mode at the next mouse move
    if (row >= 0)
        hoverAt(row, 0);
}

void LibraryGridView::updateHoverPlayback()
{
    if (!m_player)
        return;
    const library::ClipRow* c = m_hoverPlays ? clipAtRow(m_hoverRow) : nullptr;
    if (!c || c->missing || !c->problem.empty() || !m_pathOf) {
        m_player->stop();
        return;
    }
    const qreal dpr = devicePixelRatioF();
    m_player->play(c->id, m_pathOf(c->id), QSize(m_layout.thumb, m_layout.thumb) * dpr);
}

void LibraryGridView::hoverAt(int row, double fraction)
{
    const library::ClipRow* c = clipAtRow(row);
    TileLayout::Hover hover
        = c ? m_layout.hoverAt(int(c->keyposes.size()), fraction) : TileLayout::Hover {};
    if (m_hoverPlays)
        hover = {}; // playing: the strip stays as it is, no keypose stepped to
    if (row == m_hoverRow && hover.keypose == m_hoverKeypose && hover.first == m_hoverFirst)
        return;
    const int oldRow = m_hoverRow;
    m_hoverRow = c ? row : -1;
    m_hoverKeypose = c ? hover.keypose : -1;
    m_hoverFirst = c ? hover.first : 0;
    if (oldRow != m_hoverRow)
        updateHoverPlayback(); // stops at once when the pointer left the tile
    if (oldRow >= 0 && model() && oldRow < model()->rowCount())
        viewport()->update(visualRect(model()->index(oldRow, 0)));
    if (m_hoverRow >= 0) {
        viewport()->update(visualRect(model()->index(m_hoverRow, 0)));
        if (oldRow != m_hoverRow)
            scheduleThumbnails();  // the hovered tile's other keyposes come first
    }
}

void LibraryGridView::mouseMoveEvent(QMouseEvent* event)
{
    QListView::mouseMoveEvent(event);
    const QPoint pos = event->position().toPoint();
    const QModelIndex index = indexAt(pos);
    if (!index.isValid()) {
        hoverAt(-1, 0);
        return;
    }
    const QRect r = visualRect(index);
    hoverAt(index.row(), double(pos.x() - r.left()) / std::max(1, r.width()));
}

void LibraryGridView::leaveEvent(QEvent* event)
{
    QListView::leaveEvent(event);
    hoverAt(-1, 0);
}

void LibraryGridView::resizeEvent(QResizeEvent* event)
{
    QListView::resizeEvent(event);
    updateTileLayout();
    scheduleThumbnails();
}

void LibraryGridView::wheelEvent(QWheelEvent* event)
{
    if (!(event->modifiers() & Qt::ControlModifier)) {
        m_wheelDelta = 0;
        QListView::wheelEvent(event);
        return;
    }
    // Ctrl+wheel: one size per notch (120 eighths of a degree); touchpads send less at a time.
    m_wheelDelta += event->angleDelta().y();
    const int steps = m_wheelDelta / 120;
    m_wheelDelta -= steps * 120;
    if (steps != 0)
        zoomBy(steps);
    event->accept();
}

void LibraryGridView::scrollContentsBy(int dx, int dy)
{
    QListView::scrollContentsBy(dx, dy);
    scheduleThumbnails();
}

void LibraryGridView::contextMenuEvent(QContextMenuEvent* event)
{
    const QModelIndex index = indexAt(event->pos());
    const library::ClipRow* c = clipAtRow(index.row());
    if (!c)
        return;
    const QRect r = visualRect(index);
    hoverAt(index.row(), double(event->pos().x() - r.left()) / std::max(1, r.width()));
    const qint64 id = c->id;
    const int frame = highlightedFrame(index.row());
    QMenu menu(this);
    menu.addAction(tr("Open"), this, [this, id, frame] { emit openRequested(id, frame); });
    QAction* similar = menu.addAction(
        frame >= 0 ? tr("Find Similar Poses to Frame %1").arg(frame) : tr("Find Similar Poses"),
        this, [this, id, frame] { emit similarRequested(id, frame, false); });
    QAction* mirrored = menu.addAction(tr("Find Similar Poses, Mirrored Too"), this,
                                       [this, id, frame] { emit similarRequested(id, frame, true); });
    similar->setEnabled(frame >= 0);
    mirrored->setEnabled(frame >= 0);
    if (m_menuExtender) {
        menu.addSeparator();
        m_menuExtender(menu, id);
    }
    menu.exec(event->globalPos());
}

// ---- delegate ----

TileDelegate::TileDelegate(LibraryGridView* grid, ThumbnailScheduler* scheduler, QObject* parent)
    : QStyledItemDelegate(parent)
    , m_grid(grid)
    , m_scheduler(scheduler)
{
}

QSize TileDelegate::sizeHint(const QStyleOptionViewItem&, const QModelIndex&) const
{
    return m_grid->tileLayout().cell();
}

void TileDelegate::paint(QPainter* p, const QStyleOptionViewItem& option,
                         const QModelIndex& index) const
{
    const auto* proxy = qobject_cast<const LibraryFilterModel*>(index.model());
    const library::ClipRow* c = proxy ? proxy->clipAt(index.row()) : nullptr;
    if (!c)
        return;
    using L = TileLayout;
    const TileLayout& layout = m_grid->tileLayout();
    p->save();
    p->setRenderHint(QPainter::Antialiasing, true);
    const QRect tile = QRect(option.rect.topLeft() + QPoint(L::kSpacing / 2, L::kSpacing / 2),
                             QSize(layout.width, layout.height()));
    const QPalette& pal = option.palette;
    const bool selected = option.state & QStyle::State_Selected;
    const bool hovered = index.row() == m_grid->hoveredRow();
    QPainterPath frame;
    frame.addRoundedRect(QRectF(tile).adjusted(0.5, 0.5, -0.5, -0.5), 6, 6);
    p->fillPath(frame, selected ? pal.highlight().color().lighter(160) : pal.base().color());
    p->setPen(QPen(selected ? pal.highlight().color() : hovered ? pal.mid().color()
                                                                 : pal.midlight().color(), 1));
    p->drawPath(frame);

    // The strip: as many keyposes as fit, in time order; the hovered one outlined.
    const QRect strip(tile.left() + L::kPadding, tile.top() + L::kPadding,
                      tile.width() - 2 * L::kPadding, layout.thumb);
    const int hover = hovered ? m_grid->hoveredKeypose() : -1;
    const int hoverFrame = hover >= 0 && hover < int(c->keyposes.size()) ? c->keyposes[hover] : -1;
    const std::vector<int> frames = m_grid->stripFramesAt(index.row());
    const QColor placeholder = pal.window().color().darker(104);
    if (!c->problem.empty() || c->missing || !c->analysed || frames.empty()) {
        p->fillRect(strip, placeholder);
        QString text = c->missing ? tr("⚠ file missing") : !c->problem.empty()
            ? QStringLiteral("⚠ ") + QString::fromStdString(c->problem)
            : !c->analysed ? tr("not indexed yet…") : tr("no keyposes");
        p->setPen(c->problem.empty() && !c->missing ? pal.placeholderText().color()
                                                    : QColor(180, 40, 30));
        p->drawText(strip.adjusted(6, 4, -6, -4), Qt::AlignCenter | Qt::TextWordWrap, text);
    } else {
        for (int i = 0; i < int(frames.size()); ++i) {
            const QRect cell(strip.left() + i * (layout.thumb + L::kGap), strip.top(),
                             layout.thumb, layout.thumb);
            // The size shown before a resize, scaled, until this size's thumbnail arrives.
            const QPixmap* pixmap
                = m_scheduler ? m_scheduler->findNearest({c->id, frames[i]}) : nullptr;
            if (pixmap)
                p->drawPixmap(cell, *pixmap);
            else
                p->fillRect(cell, placeholder);  // until the thumbnail is ready
            if (frames[i] == hoverFrame) {
                p->setPen(QPen(pal.highlight().color(), 2));
                p->drawRect(QRectF(cell).adjusted(1, 1, -1, -1));
            }
        }
        // Hover playback: the motion at real speed over the first cell, while it plays.
        if (HoverPlayer* player = m_grid->hoverPlayer();
            hovered && player && player->clip() == c->id && !player->image().isNull()) {
            const QRect cell(strip.topLeft(), QSize(layout.thumb, layout.thumb));
            p->drawImage(cell, player->image());
            p->setPen(QPen(pal.highlight().color(), 2));
            p->drawRect(QRectF(cell).adjusted(1, 1, -1, -1));
        }
        // "+N": the keyposes the strip has no room for (the pointer scrolls to them).
        if (const int hidden = int(c->keyposes.size()) - int(frames.size()); hidden > 0) {
            QFont small = option.font;
            small.setBold(true);
            small.setPointSizeF(small.pointSizeF() * 0.85);
            const QString text = QStringLiteral("+%1").arg(hidden);
            const QFontMetrics fm(small);
            const int last = int(frames.size()) - 1;
            const QRect cell(strip.left() + last * (layout.thumb + L::kGap), strip.top(),
                             layout.thumb, layout.thumb);
            const QRect badge(cell.right() - fm.horizontalAdvance(text) - 10,
                              cell.bottom() - fm.height() - 4, fm.horizontalAdvance(text) + 8,
                              fm.height() + 2);
            QPainterPath pill;
            pill.addRoundedRect(QRectF(badge), badge.height() / 2.0, badge.height() / 2.0);
            p->fillPath(pill, QColor(30, 30, 30, 190));
            p->setFont(small);
            p->setPen(Qt::white);
            p->drawText(badge, Qt::AlignCenter, text);
            p->setFont(option.font);
        }
    }

    // Name, then duration · keyposes (· frame of the hovered keypose) and the marks.
    QFont bold = option.font;
    bold.setBold(true);
    const int textTop = strip.bottom() + 4;
    const QRect nameRect(tile.left() + L::kPadding + 2, textTop, tile.width() - 2 * L::kPadding - 4,
                         QFontMetrics(bold).height());
    QString marks;
    if (c->edited)
        marks += QStringLiteral(" ✎");
    if (!c->problem.empty() || c->missing)
        marks += QStringLiteral(" ⚠");
    p->setFont(bold);
    p->setPen(pal.text().color());
    const QString name = LibraryModel::nameOf(*c);
    p->drawText(nameRect, Qt::AlignLeft | Qt::AlignVCenter,
                QFontMetrics(bold).elidedText(name, Qt::ElideMiddle,
                                              nameRect.width() - QFontMetrics(bold).horizontalAdvance(marks)) + marks);
    p->setFont(option.font);
    p->setPen(pal.placeholderText().color());
    const QRect infoRect(nameRect.left(), nameRect.bottom() + 1, nameRect.width(),
                         QFontMetrics(option.font).height());
    QString info = QStringLiteral("%1 s · %2").arg(c->duration, 0, 'f', 1)
                       .arg(!c->analysed ? tr("– keyposes")
                                : c->keyposes.size() == 1 ? tr("1 keypose")
                                : tr("%1 keyposes").arg(c->keyposes.size()));
    if (hoverFrame >= 0)
        info += tr(" · frame %1").arg(hoverFrame);
    else if (HoverPlayer* player = m_grid->hoverPlayer();
             hovered && player && player->clip() == c->id && player->frame() >= 0)
        info += tr(" · ▶ %1").arg(player->frame());
    p->drawText(infoRect, Qt::AlignLeft | Qt::AlignVCenter, info);
    paintCurationMarks(p, tile, infoRect, *c, pal);
    p->restore();
}

}  // namespace keypose::ui
