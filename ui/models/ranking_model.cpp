#include "ui/models/ranking_model.h"

#include "ui/commands/keypose_commands.h"
#include "ui/models/keypose_document.h"

#include <QFont>
#include <algorithm>

namespace keypose::ui {

RankingModel::RankingModel(KeyposeDocument* document, QObject* parent)
    : QAbstractTableModel(parent), m_document(document)
{
    connect(document, &KeyposeDocument::analysisChanged, this, &RankingModel::rebuildAll);
    connect(document, &KeyposeDocument::editsChanged, this, &RankingModel::onEditsChanged);
    rebuildAll();
}

int RankingModel::rowCount(const QModelIndex& parent) const
{
    return parent.isValid() ? 0 : int(m_rows.size());
}

int RankingModel::columnCount(const QModelIndex& parent) const
{
    return parent.isValid() ? 0 : ColumnCount;
}

QVariant RankingModel::data(const QModelIndex& index, int role) const
{
    if (!index.isValid() || index.row() >= int(m_rows.size()) || !m_document->analysis())
        return {};
    const Analysis& analysis = *m_document->analysis();
    const Row& row = m_rows[index.row()];
    const Candidate* candidate = row.candidate >= 0 ? &analysis.candidates[row.candidate] : nullptr;
    const bool keypose = m_document->isKeypose(row.frame);

    switch (role) {
    case FrameRole: return row.frame;
    case CandidateRole: return row.candidate;
    case ManualRole: return candidate == nullptr;
    case Qt::DisplayRole:
        switch (index.column()) {
        case RankColumn: return candidate ? QVariant(candidate->rank) : QVariant(tr("manual"));
        case FrameColumn: return row.frame;
        case TimeColumn: return QString::number(analysis.timeOf(row.frame), 'f', 2);
        case IntensityColumn:
            return candidate ? QVariant(QString::number(candidate->intensity, 'f', 2)) : QVariant();
        case ClusterColumn: return candidate ? QVariant(candidate->cluster) : QVariant();
        case KeyposeColumn: {
            // Say why a row differs from the automatic result, so an edit is visible in the table.
            const bool automatic = candidate && candidate->keypose;
            if (!candidate)
                return tr("manual");
            if (keypose != automatic)
                return keypose ? tr("added") : tr("removed");
            return {};
        }
        }
        return {};
    case Qt::CheckStateRole:
        if (index.column() == KeyposeColumn)
            return keypose ? Qt::Checked : Qt::Unchecked;
        return {};
    case Qt::TextAlignmentRole:
        if (index.column() == KeyposeColumn)
            return int(Qt::AlignLeft | Qt::AlignVCenter);
        return int(Qt::AlignRight | Qt::AlignVCenter);
    case Qt::FontRole:
        if (keypose) {
            QFont font;
            font.setBold(true);
            return font;
        }
        return {};
    case Qt::ToolTipRole:
        if (!candidate)
            return tr("Keypose added by hand at frame %1 (not a candidate)").arg(row.frame);
        return tr("Candidate at frame %1: intensity U = %2 over %3 scales, cluster %4%5")
            .arg(row.frame)
            .arg(candidate->intensity, 0, 'f', 3)
            .arg(candidate->chain.size())
            .arg(candidate->cluster)
            .arg(candidate->keypose ? tr(", automatic keypose") : QString());
    }
    return {};
}

bool RankingModel::setData(const QModelIndex& index, const QVariant& value, int role)
{
    if (!index.isValid() || index.column() != KeyposeColumn || role != Qt::CheckStateRole)
        return false;
    const int frame = m_rows[index.row()].frame;
    const bool on = value.value<Qt::CheckState>() == Qt::Checked;
    if (on == m_document->isKeypose(frame))
        return true;
    // The command changes the document; the table follows through editsChanged.
    m_document->undoStack()->push(new SetKeyposeCommand(m_document, frame, on));
    return true;
}

QVariant RankingModel::headerData(int section, Qt::Orientation orientation, int role) const
{
    if (orientation != Qt::Horizontal)
        return {};
    if (role == Qt::DisplayRole) {
        switch (section) {
        case RankColumn: return tr("#");
        case FrameColumn: return tr("Frame");
        case TimeColumn: return tr("Time");
        case IntensityColumn: return tr("U");
        case ClusterColumn: return tr("Cl.");
        case KeyposeColumn: return tr("Keypose");
        }
    } else if (role == Qt::ToolTipRole) {
        switch (section) {
        case RankColumn: return tr("Rank by intensity (1 = strongest)");
        case FrameColumn: return tr("File frame (0-based)");
        case TimeColumn: return tr("Time in seconds (frame / fps)");
        case IntensityColumn: return tr("Intensity U: the sum of the speed descent u(f) over the "
                                        "candidate's chain of minima");
        case ClusterColumn: return tr("Ward cluster (Mojena's rule)");
        case KeyposeColumn: return tr("Keypose (K toggles the selected row)");
        }
    }
    return {};
}

Qt::ItemFlags RankingModel::flags(const QModelIndex& index) const
{
    if (!index.isValid())
        return Qt::NoItemFlags;
    Qt::ItemFlags f = Qt::ItemIsEnabled | Qt::ItemIsSelectable | Qt::ItemNeverHasChildren;
    if (index.column() == KeyposeColumn)
        f |= Qt::ItemIsUserCheckable;
    return f;
}

int RankingModel::frameAt(int row) const
{
    return row >= 0 && row < int(m_rows.size()) ? m_rows[row].frame : -1;
}

int RankingModel::rowOfFrame(int frame) const
{
    for (int i = 0; i < int(m_rows.size()); ++i)
        if (m_rows[i].frame == frame)
            return i;
    return -1;
}

int RankingModel::rowOfCandidate(int candidate) const
{
    for (int i = 0; i < m_candidateRows; ++i)
        if (m_rows[i].candidate == candidate)
            return i;
    return -1;
}

void RankingModel::rebuildAll()
{
    beginResetModel();
    m_rows.clear();
    m_candidateRows = 0;
    if (const Analysis* analysis = m_document->analysis()) {
        for (int i : analysis->ranking())
            m_rows.push_back({analysis->candidates[i].frame, i});
        m_candidateRows = int(m_rows.size());
        for (int frame : m_document->manualKeyposes())
            m_rows.push_back({frame, -1});
    }
    endResetModel();
}

void RankingModel::onEditsChanged()
{
    // Candidate rows never move on an edit; manual rows (kept sorted by frame after them) are
    // removed and inserted one by one so views keep their selection and scroll position.
    const std::vector<int> wanted = m_document->manualKeyposes();
    for (int i = int(m_rows.size()) - 1; i >= m_candidateRows; --i) {
        if (!std::binary_search(wanted.begin(), wanted.end(), m_rows[i].frame)) {
            beginRemoveRows({}, i, i);
            m_rows.erase(m_rows.begin() + i);
            endRemoveRows();
        }
    }
    for (int frame : wanted) {
        int at = m_candidateRows;
        while (at < int(m_rows.size()) && m_rows[at].frame < frame)
            ++at;
        if (at < int(m_rows.size()) && m_rows[at].frame == frame)
            continue;
        beginInsertRows({}, at, at);
        m_rows.insert(m_rows.begin() + at, Row{frame, -1});
        endInsertRows();
    }
    if (!m_rows.empty())
        emit dataChanged(index(0, 0), index(int(m_rows.size()) - 1, ColumnCount - 1),
                         {Qt::CheckStateRole, Qt::DisplayRole, Qt::FontRole});
}

}  // namespace keypose::ui
