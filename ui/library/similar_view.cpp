#include "ui/library/similar_view.h"

#include <QHBoxLayout>
#include <QLabel>
#include <QPainter>
#include <QSettings>

namespace keypose::ui {

namespace {

constexpr int kThumb = 76;  // drawn at this size whatever the grid's tile size
constexpr int kCellW = 132;
constexpr int kCellH = kThumb + 44;

class SimilarDelegate : public QStyledItemDelegate {
public:
    SimilarDelegate(ThumbnailScheduler** scheduler, QObject* parent)
        : QStyledItemDelegate(parent)
        , m_scheduler(scheduler)
    {
    }
    QSize sizeHint(const QStyleOptionViewItem&, const QModelIndex&) const override
    {
        return {kCellW, kCellH};
    }
    void paint(QPainter* p, const QStyleOptionViewItem& option,
               const QModelIndex& index) const override
    {
        const QRect cell = option.rect.adjusted(4, 4, -4, -4);
        const QPalette& pal = option.palette;
        const bool selected = option.state & QStyle::State_Selected;
        p->save();
        p->fillRect(cell, selected ? pal.highlight().color().lighter(160) : pal.base().color());
        const QRect thumb(cell.left() + (cell.width() - kThumb) / 2, cell.top() + 2, kThumb, kThumb);
        const qint64 clip = index.data(SimilarModel::ClipIdRole).toLongLong();
        const int frame = index.data(SimilarModel::FrameRole).toInt();
        const QPixmap* pixmap = *m_scheduler ? (*m_scheduler)->findNearest({clip, frame}) : nullptr;
        if (pixmap)
            p->drawPixmap(thumb, *pixmap);
        else
            p->fillRect(thumb, pal.window().color().darker(104));
        p->setPen(pal.text().color());
        const QRect text(cell.left() + 2, thumb.bottom() + 2, cell.width() - 4,
                         cell.bottom() - thumb.bottom() - 2);
        const QString name = index.data(Qt::DisplayRole).toString();
        const QString line2 = QStringLiteral("%1 · d %2%3")
                                  .arg(frame)
                                  .arg(index.data(SimilarModel::DistanceRole).toDouble(), 0, 'f', 3)
                                  .arg(index.data(SimilarModel::MirroredRole).toBool()
                                           ? QStringLiteral(" ⇋") : QString());
        const QFontMetrics fm(option.font);
        p->drawText(text, Qt::AlignHCenter | Qt::AlignTop,
                    fm.elidedText(name, Qt::ElideMiddle, text.width()) + QLatin1Char('\n') + line2);
        p->restore();
    }

private:
    ThumbnailScheduler** m_scheduler;
};

const char* const kExcludeKey = "library/similarExcludeClip";
const char* const kBestKey = "library/similarBestPerClip";
const char* const kCountKey = "library/similarCount";
constexpr int kDefaultCount = 60;

}  // namespace

SimilarOptionsBar::SimilarOptionsBar(QWidget* parent)
    : QWidget(parent)
    , m_exclude(new QCheckBox(tr("Exclude this clip"), this))
    , m_best(new QCheckBox(tr("Best per clip"), this))
    , m_count(new QSpinBox(this))
{
    setObjectName(QStringLiteral("similarOptions"));
    m_exclude->setObjectName(QStringLiteral("similarExcludeClip"));
    m_exclude->setToolTip(tr("Leave out the poses of the clip searched from"));
    m_best->setObjectName(QStringLiteral("similarBestPerClip"));
    m_best->setToolTip(tr("Show only each clip's nearest keypose"));
    m_count->setObjectName(QStringLiteral("similarCount"));
    m_count->setRange(1, 1000);
    m_count->setToolTip(tr("How many results"));
    const QSettings settings;
    m_exclude->setChecked(settings.value(QLatin1String(kExcludeKey), false).toBool());
    m_best->setChecked(settings.value(QLatin1String(kBestKey), false).toBool());
    m_count->setValue(settings.value(QLatin1String(kCountKey), kDefaultCount).toInt());
    auto* layout = new QHBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(m_exclude);
    layout->addWidget(m_best);
    auto* label = new QLabel(tr("Results"), this);
    label->setBuddy(m_count);
    layout->addWidget(label);
    layout->addWidget(m_count);
    connect(m_exclude, &QCheckBox::toggled, this, [this](bool on) {
        QSettings().setValue(QLatin1String(kExcludeKey), on);
        emit changed();
    });
    connect(m_best, &QCheckBox::toggled, this, [this](bool on) {
        QSettings().setValue(QLatin1String(kBestKey), on);
        emit changed();
    });
    connect(m_count, &QSpinBox::valueChanged, this, [this](int n) {
        QSettings().setValue(QLatin1String(kCountKey), n);
        emit changed();
    });
}

library::Library::SimilarOptions SimilarOptionsBar::options() const
{
    library::Library::SimilarOptions o;
    o.top = m_count->value();
    o.excludeQueryClip = m_exclude->isChecked();
    o.bestPerClip = m_best->isChecked();
    return o;
}

void SimilarModel::setResults(std::vector<Result> results)
{
    beginResetModel();
    m_results = std::move(results);
    endResetModel();
}

int SimilarModel::rowCount(const QModelIndex& parent) const
{
    return parent.isValid() ? 0 : int(m_results.size());
}

QVariant SimilarModel::data(const QModelIndex& index, int role) const
{
    if (!index.isValid() || index.row() >= int(m_results.size()))
        return {};
    const Result& r = m_results[index.row()];
    switch (role) {
    case Qt::DisplayRole: return r.name.mid(r.name.lastIndexOf(QLatin1Char('/')) + 1);
    case Qt::ToolTipRole:
        return tr("%1, frame %2, distance %3").arg(r.name).arg(r.match.frame).arg(r.match.distance);
    case ClipIdRole: return QVariant::fromValue<qint64>(r.match.clip);
    case FrameRole: return r.match.frame;
    case DistanceRole: return r.match.distance;
    case MirroredRole: return r.match.mirrored;
    default: return {};
    }
}

SimilarView::SimilarView(QWidget* parent)
    : QListView(parent)
{
    setObjectName(QStringLiteral("similarPoses"));
    setViewMode(IconMode);
    setUniformItemSizes(true);
    setMovement(Static);
    setResizeMode(Adjust);
    setGridSize(QSize(kCellW, kCellH));
    setModel(&m_model);
    setItemDelegate(new SimilarDelegate(&m_scheduler, this));
    connect(this, &QAbstractItemView::clicked, this, [this](const QModelIndex& index) {
        emit openRequested(index.data(SimilarModel::ClipIdRole).toLongLong(),
                           index.data(SimilarModel::FrameRole).toInt());
    });
}

void SimilarView::setScheduler(ThumbnailScheduler* scheduler)
{
    m_scheduler = scheduler;
    connect(scheduler, &ThumbnailScheduler::ready, viewport(), [this] { viewport()->update(); });
}

void SimilarView::showResults(std::vector<SimilarModel::Result> results)
{
    m_model.setResults(std::move(results));
    requestThumbnails();
}

void SimilarView::requestThumbnails()
{
    if (!m_scheduler)
        return;
    std::vector<ThumbnailKey> wanted;
    for (const auto& r : m_model.results())
        wanted.push_back({r.match.clip, r.match.frame});
    m_scheduler->request(wanted);
}

}  // namespace keypose::ui
