#include "ui/library/library_model.h"

#include <QLocale>

namespace keypose::ui {

LibraryModel::LibraryModel(QObject* parent)
    : QAbstractTableModel(parent)
{
}

void LibraryModel::setClips(std::vector<library::ClipRow> clips)
{
    beginResetModel();
    m_clips = std::move(clips);
    rebuildIndex();
    endResetModel();
}

void LibraryModel::rebuildIndex()
{
    m_rowOfId.clear();
    m_rowOfId.reserve(int(m_clips.size()));
    for (int i = 0; i < int(m_clips.size()); ++i)
        m_rowOfId.insert(m_clips[i].id, i);
}

void LibraryModel::upsertClip(const library::ClipRow& clip)
{
    const int row = rowOfId(clip.id);
    if (row >= 0) {
        m_clips[row] = clip;
        emit dataChanged(index(row, 0), index(row, ColumnCount - 1));
        return;
    }
    // New rows go at the end; the proxy sorts them into place.
    const int at = int(m_clips.size());
    beginInsertRows({}, at, at);
    m_clips.push_back(clip);
    m_rowOfId.insert(clip.id, at);
    endInsertRows();
}

void LibraryModel::removeClip(std::int64_t id)
{
    const int row = rowOfId(id);
    if (row < 0)
        return;
    beginRemoveRows({}, row, row);
    m_clips.erase(m_clips.begin() + row);
    rebuildIndex();
    endRemoveRows();
}

void LibraryModel::setKeyposes(std::int64_t id, const std::vector<int>& keyposes, bool edited)
{
    const int row = rowOfId(id);
    if (row < 0)
        return;
    library::ClipRow& c = m_clips[row];
    if (c.keyposes == keyposes && c.edited == edited)
        return;
    c.keyposes = keyposes;
    c.edited = edited;
    emit dataChanged(index(row, 0), index(row, ColumnCount - 1));
}

const library::ClipRow* LibraryModel::clipAt(int row) const
{
    return row >= 0 && row < int(m_clips.size()) ? &m_clips[row] : nullptr;
}

const library::ClipRow* LibraryModel::clipById(std::int64_t id) const
{
    return clipAt(rowOfId(id));
}

int LibraryModel::rowOfId(std::int64_t id) const { return m_rowOfId.value(id, -1); }

int LibraryModel::rowCount(const QModelIndex& parent) const
{
    return parent.isValid() ? 0 : int(m_clips.size());
}

int LibraryModel::columnCount(const QModelIndex& parent) const
{
    return parent.isValid() ? 0 : ColumnCount;
}

QString LibraryModel::nameOf(const library::ClipRow& clip)
{
    const QString path = QString::fromStdString(clip.relPath);
    return path.mid(path.lastIndexOf(QLatin1Char('/')) + 1);
}

QString LibraryModel::folderOf(const library::ClipRow& clip)
{
    const QString path = QString::fromStdString(clip.relPath);
    const int slash = path.lastIndexOf(QLatin1Char('/'));
    return slash < 0 ? QString() : path.left(slash);
}

QString LibraryModel::starsText(int rating)
{
    QString text;
    for (int i = 0; i < library::kMaxRating; ++i)
        text += i < rating ? QChar(0x2605) : QChar(0x2606); // ★ ☆
    return text;
}

QString LibraryModel::labelText(library::ColourLabel label)
{
    switch (label) {
    case library::ColourLabel::None: return tr("none");
    case library::ColourLabel::Red: return tr("red");
    case library::ColourLabel::Yellow: return tr("yellow");
    case library::ColourLabel::Green: return tr("green");
    case library::ColourLabel::Blue: return tr("blue");
    case library::ColourLabel::Purple: return tr("purple");
    }
    return {};
}

// darktable's label colours, a little darker so that they read on a light tile too.
QColor LibraryModel::labelColour(library::ColourLabel label)
{
    switch (label) {
    case library::ColourLabel::None: return {};
    case library::ColourLabel::Red: return QColor(220, 50, 47);
    case library::ColourLabel::Yellow: return QColor(230, 180, 0);
    case library::ColourLabel::Green: return QColor(60, 170, 60);
    case library::ColourLabel::Blue: return QColor(40, 110, 220);
    case library::ColourLabel::Purple: return QColor(160, 60, 200);
    }
    return {};
}

QString LibraryModel::tagsText(const library::ClipRow& clip)
{
    QStringList tags;
    for (const std::string& t : clip.tags)
        tags << QString::fromStdString(t);
    return tags.join(QStringLiteral(", "));
}

namespace {

QString problemText(const library::ClipRow& c)
{
    if (c.missing)
        return c.problem.empty() ? LibraryModel::tr("missing")
                                 : LibraryModel::tr("missing; %1").arg(QString::fromStdString(c.problem));
    return QString::fromStdString(c.problem);
}

}  // namespace

QVariant LibraryModel::data(const QModelIndex& index, int role) const
{
    const library::ClipRow* c = index.isValid() ? clipAt(index.row()) : nullptr;
    if (!c)
        return {};
    switch (role) {
    case ClipIdRole: return QVariant::fromValue<qint64>(c->id);
    case NameRole: return nameOf(*c);
    case FolderRole: return folderOf(*c);
    case KeyposesRole: return QVariant::fromValue(QList<int>(c->keyposes.begin(), c->keyposes.end()));
    case KeyposeCountRole: return int(c->keyposes.size());
    case DurationRole: return c->duration;
    case EditedRole: return c->edited;
    case ProblemRole: return problemText(*c);
    case MissingRole: return c->missing;
    case AnalysedRole: return c->analysed;
    case RatingRole: return c->rating;
    case LabelRole: return int(c->label);
    case TagsRole: {
        QStringList tags;
        for (const std::string& t : c->tags)
            tags << QString::fromStdString(t);
        return tags;
    }
    case Qt::ToolTipRole: {
        QString tip = QString::fromStdString(c->relPath);
        // The tile shows stars and the label's colour; the tooltip says them and the tags.
        if (c->rating > 0 || c->label != library::ColourLabel::None || !c->tags.empty())
            tip += QLatin1Char('\n') + starsText(c->rating) + QLatin1Char(' ')
                + labelText(c->label)
                + (c->tags.empty() ? QString() : tr(" · tags: %1").arg(tagsText(*c)));
        const QString problem = problemText(*c);
        return problem.isEmpty() ? tip : tip + QLatin1Char('\n') + problem;
    }
    default: break;
    }
    const int column = index.column();
    if (role == SortRole) {
        switch (column) {
        case PathColumn: return QString::fromStdString(c->relPath);
        case FormatColumn: return QString::fromStdString(c->format);
        case FramesColumn: return c->frames;
        case FpsColumn: return c->fps;
        case DurationColumn: return c->duration;
        case JointsColumn: return c->joints;
        case LayoutColumn: return QString::fromStdString(c->layout);
        case KeyposesColumn: return int(c->keyposes.size());
        case EditedColumn: return c->edited ? 1 : 0;
        case ProblemsColumn: return problemText(*c);
        case RatingColumn: return c->rating;
        case LabelColumn: return int(c->label);
        case TagsColumn: return tagsText(*c);
        default: return {};
        }
    }
    if (role == Qt::DecorationRole && column == LabelColumn
        && c->label != library::ColourLabel::None)
        return labelColour(c->label);
    if (role == Qt::TextAlignmentRole) {
        const bool number = column == FramesColumn || column == FpsColumn
            || column == DurationColumn || column == JointsColumn || column == KeyposesColumn;
        return int((number ? Qt::AlignRight : Qt::AlignLeft) | Qt::AlignVCenter);
    }
    if (role != Qt::DisplayRole)
        return {};
    const bool known = c->analysed || c->frames > 0;
    switch (column) {
    case PathColumn: return QString::fromStdString(c->relPath);
    case FormatColumn: return QString::fromStdString(c->format);
    case FramesColumn: return known ? QVariant(c->frames) : QVariant();
    case FpsColumn: return known ? QVariant(QString::number(c->fps, 'g', 4)) : QVariant();
    case DurationColumn:
        return known ? QVariant(QString::number(c->duration, 'f', 1) + tr(" s")) : QVariant();
    case JointsColumn: return known ? QVariant(c->joints) : QVariant();
    case LayoutColumn: return QString::fromStdString(c->layout);
    case KeyposesColumn: return c->analysed ? QVariant(int(c->keyposes.size())) : QVariant();
    case EditedColumn: return c->edited ? tr("edited") : QString();
    case ProblemsColumn: return problemText(*c);
    case RatingColumn: return c->rating > 0 ? starsText(c->rating) : QString();
    case LabelColumn:
        return c->label != library::ColourLabel::None ? labelText(c->label) : QString();
    case TagsColumn: return tagsText(*c);
    default: return {};
    }
}

QVariant LibraryModel::headerData(int section, Qt::Orientation orientation, int role) const
{
    if (orientation != Qt::Horizontal || role != Qt::DisplayRole)
        return QAbstractTableModel::headerData(section, orientation, role);
    switch (section) {
    case PathColumn: return tr("Path");
    case FormatColumn: return tr("Format");
    case FramesColumn: return tr("Frames");
    case FpsColumn: return tr("fps");
    case DurationColumn: return tr("Duration");
    case JointsColumn: return tr("Joints");
    case LayoutColumn: return tr("Skeleton layout");
    case KeyposesColumn: return tr("Keyposes");
    case EditedColumn: return tr("Edited");
    case ProblemsColumn: return tr("Problems");
    case RatingColumn: return tr("Rating");
    case LabelColumn: return tr("Label");
    case TagsColumn: return tr("Tags");
    default: return {};
    }
}

Qt::ItemFlags LibraryModel::flags(const QModelIndex& index) const
{
    return index.isValid() ? Qt::ItemIsEnabled | Qt::ItemIsSelectable : Qt::NoItemFlags;
}

}  // namespace keypose::ui
