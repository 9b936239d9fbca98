#include "ui/library/curating.h"

#include "ui/library/library_model.h"

#include <QActionGroup>
#include <QCheckBox>
#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QMenu>
#include <QPainter>
#include <QPainterPath>
#include <QPushButton>

namespace keypose::ui {

using library::ColourLabel;

CurationFilterBar::CurationFilterBar(QWidget* parent)
    : QWidget(parent)
    , m_rating(new QComboBox(this))
    , m_label(new QComboBox(this))
    , m_tag(new QComboBox(this))
    , m_truth(new QCheckBox(tr("Ground truth"), this))
    , m_notes(new QCheckBox(tr("Notes"), this))
    , m_clear(new QPushButton(tr("Clear Filters"), this))
{
    setObjectName(QStringLiteral("libraryCurationFilters"));
    m_rating->setObjectName(QStringLiteral("libraryFilterRating"));
    m_label->setObjectName(QStringLiteral("libraryFilterLabel"));
    m_tag->setObjectName(QStringLiteral("libraryFilterTag"));
    m_truth->setObjectName(QStringLiteral("libraryFilterTruth"));
    m_notes->setObjectName(QStringLiteral("libraryFilterNotes"));
    m_clear->setObjectName(QStringLiteral("libraryClearFilters"));
    m_rating->addItem(tr("Any rating"), 0);
    for (int n = 1; n <= library::kMaxRating; ++n)
        m_rating->addItem(tr("≥ %1").arg(LibraryModel::starsText(n)), n);
    m_label->addItem(tr("Any label"), -1);
    for (int l = 0; l <= int(ColourLabel::Purple); ++l) {
        const auto label = ColourLabel(l);
        const QColor colour = LibraryModel::labelColour(label);
        m_label->addItem(
            label == ColourLabel::None ? tr("No label") : LibraryModel::labelText(label), l);
        if (colour.isValid())
            m_label->setItemData(m_label->count() - 1, colour, Qt::DecorationRole);
    }
    setTags({});
    m_truth->setToolTip(tr("Only clips with ground truth"));
    m_notes->setToolTip(tr("Only clips with a note"));
    m_clear->setToolTip(tr("Clear every filter: text, ranges, format, folder and these"));
    auto* row = new QHBoxLayout(this);
    row->setContentsMargins(0, 0, 0, 0);
    row->addWidget(new QLabel(tr("Rating"), this));
    row->addWidget(m_rating);
    row->addWidget(m_label);
    row->addWidget(new QLabel(tr("Tag"), this));
    row->addWidget(m_tag);
    row->addWidget(m_truth);
    row->addWidget(m_notes);
    row->addStretch(1);
    row->addWidget(m_clear);
    for (QComboBox* box : { m_rating, m_label, m_tag })
        connect(box, &QComboBox::currentIndexChanged, this, &CurationFilterBar::changed);
    for (QCheckBox* box : { m_truth, m_notes })
        connect(box, &QCheckBox::toggled, this, &CurationFilterBar::changed);
    connect(m_clear, &QPushButton::clicked, this, &CurationFilterBar::clearRequested);
}

void CurationFilterBar::readInto(LibraryFilter& f) const
{
    f.minRating = m_rating->currentData().toInt();
    f.label = m_label->currentData().toInt();
    f.tag = m_tag->currentIndex() > 0 ? m_tag->currentText() : QString();
    f.truthOnly = m_truth->isChecked();
    f.notesOnly = m_notes->isChecked();
}

void CurationFilterBar::showFilter(const LibraryFilter& f)
{
    const QSignalBlocker a(m_rating), b(m_label), c(m_tag), d(m_truth), e(m_notes);
    m_rating->setCurrentIndex(std::max(0, m_rating->findData(f.minRating)));
    m_label->setCurrentIndex(std::max(0, m_label->findData(f.label)));
    if (!f.tag.isEmpty() && m_tag->findText(f.tag, Qt::MatchFixedString) < 0)
        m_tag->addItem(f.tag); // a filter set before its tag is known (tests, a later index)
    m_tag->setCurrentIndex(
        f.tag.isEmpty() ? 0 : std::max(0, m_tag->findText(f.tag, Qt::MatchFixedString)));
    m_truth->setChecked(f.truthOnly);
    m_notes->setChecked(f.notesOnly);
}

void CurationFilterBar::setTags(const QStringList& tags)
{
    const QString chosen = m_tag->currentIndex() > 0 ? m_tag->currentText() : QString();
    QStringList items = tags;
    if (!chosen.isEmpty() && !items.contains(chosen, Qt::CaseInsensitive))
        items << chosen;
    QStringList now;
    for (int i = 1; i < m_tag->count(); ++i)
        now << m_tag->itemText(i);
    if (now == items && m_tag->count() > 0)
        return;
    const QSignalBlocker block(m_tag);
    m_tag->clear();
    m_tag->addItem(tr("Any tag"));
    m_tag->addItems(items);
    m_tag->setCurrentIndex(
        chosen.isEmpty() ? 0 : std::max(0, m_tag->findText(chosen, Qt::MatchFixedString)));
}

void addCurationMenus(QMenu& menu, const library::ClipRow* current, const CurationActions& actions)
{
    QMenu* rating = menu.addMenu(QObject::tr("Rating"));
    rating->setObjectName(QStringLiteral("menuRating"));
    auto* ratings = new QActionGroup(rating);
    for (int n = 0; n <= library::kMaxRating; ++n) {
        QAction* a
            = rating->addAction(n == 0 ? QObject::tr("No Stars") : LibraryModel::starsText(n),
                [rate = actions.rate, n] { rate(n); });
        a->setObjectName(QStringLiteral("actionRate%1").arg(n));
        a->setShortcut(QKeySequence(Qt::Key_0 + n));
        a->setCheckable(true);
        a->setChecked(current && current->rating == n);
        ratings->addAction(a);
    }
    QMenu* label = menu.addMenu(QObject::tr("Label"));
    label->setObjectName(QStringLiteral("menuLabel"));
    auto* labels = new QActionGroup(label);
    for (int l = 0; l <= int(ColourLabel::Purple); ++l) {
        const auto which = ColourLabel(l);
        const QColor colour = LibraryModel::labelColour(which);
        QPixmap swatch(12, 12);
        swatch.fill(colour.isValid() ? colour : Qt::transparent);
        QAction* a = label->addAction(QIcon(swatch),
            which == ColourLabel::None ? QObject::tr("No Label") : LibraryModel::labelText(which),
            [set = actions.label, which] { set(which); });
        a->setObjectName(QStringLiteral("actionLabel%1").arg(l));
        a->setShortcut(QKeySequence(Qt::ALT | (Qt::Key_0 + l)));
        a->setCheckable(true);
        a->setChecked(current && current->label == which);
        labels->addAction(a);
    }
    QAction* tags = menu.addAction(QObject::tr("Tags…"), actions.editTags);
    tags->setObjectName(QStringLiteral("actionEditTags"));
    tags->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_T));
}

TagChanges tagChanges(const std::vector<std::string>& current, const QString& text)
{
    QStringList wanted;
    for (const QString& part : text.split(QLatin1Char(','), Qt::SkipEmptyParts)) {
        const QString t = part.trimmed();
        if (!t.isEmpty() && !wanted.contains(t, Qt::CaseInsensitive))
            wanted << t;
    }
    QStringList have;
    for (const std::string& t : current)
        have << QString::fromStdString(t);
    TagChanges c;
    for (const QString& t : wanted)
        if (!have.contains(t, Qt::CaseInsensitive))
            c.add << t;
    for (const QString& t : have)
        if (!wanted.contains(t, Qt::CaseInsensitive))
            c.remove << t;
    return c;
}

void paintCurationMarks(QPainter* p, const QRect& tile, const QRect& infoRect,
    const library::ClipRow& clip, const QPalette& palette)
{
    const QColor colour = LibraryModel::labelColour(clip.label);
    if (colour.isValid()) {
        // A corner folded over the strip, as darktable marks a thumbnail's label.
        constexpr int kCorner = 18;
        QPainterPath corner;
        corner.moveTo(tile.right() - kCorner, tile.top());
        corner.lineTo(tile.right() - 6, tile.top());
        corner.quadTo(tile.right(), tile.top(), tile.right(), tile.top() + 6);
        corner.lineTo(tile.right(), tile.top() + kCorner);
        corner.closeSubpath();
        p->fillPath(corner, colour);
    }
    if (clip.rating > 0) {
        const QString stars = LibraryModel::starsText(clip.rating);
        p->save();
        // Filled stars first, then the empty ones, the row ending at the tile's right edge.
        const QString empty = stars.mid(clip.rating);
        p->setPen(palette.placeholderText().color());
        p->drawText(infoRect, Qt::AlignRight | Qt::AlignVCenter, empty);
        const int emptyWidth = empty.isEmpty() ? 0 : p->fontMetrics().horizontalAdvance(empty);
        p->setPen(QColor(200, 140, 0));
        p->drawText(infoRect.adjusted(0, 0, -emptyWidth, 0), Qt::AlignRight | Qt::AlignVCenter,
            stars.left(clip.rating));
        p->restore();
    }
}

} // namespace keypose::ui
