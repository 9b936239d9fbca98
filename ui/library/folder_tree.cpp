#include "ui/library/folder_tree.h"

#include "ui/library/library_model.h"

#include <map>

namespace keypose::ui {

FolderTreeModel::FolderTreeModel(LibraryModel* clips, const QString& rootName, QObject* parent)
    : QStandardItemModel(parent)
    , m_clips(clips)
    , m_rootName(rootName)
{
    m_pending.setSingleShot(true);
    m_pending.setInterval(0);
    connect(&m_pending, &QTimer::timeout, this, &FolderTreeModel::rebuild);
    auto later = [this] { m_pending.start(); };
    connect(clips, &QAbstractItemModel::modelReset, this, later);
    connect(clips, &QAbstractItemModel::rowsInserted, this, later);
    connect(clips, &QAbstractItemModel::rowsRemoved, this, later);
    rebuild();
}

void FolderTreeModel::rebuild()
{
    m_pending.stop();
    // Clips per folder, counted into every ancestor ("a/b" counts in "a" and the root).
    std::map<QString, int> counts;
    for (const library::ClipRow& c : m_clips->clips()) {
        QString folder = LibraryModel::folderOf(c);
        while (true) {
            ++counts[folder];
            if (folder.isEmpty())
                break;
            const int slash = folder.lastIndexOf(QLatin1Char('/'));
            folder = slash < 0 ? QString() : folder.left(slash);
        }
    }
    auto label = [this](const QString& folder, int count) {
        const QString name = folder.isEmpty() ? m_rootName : folder.mid(folder.lastIndexOf('/') + 1);
        return QStringLiteral("%1 (%2)").arg(name).arg(count);
    };
    // The same folders (the usual case while indexing): only the counts change, the tree keeps
    // its expansion and selection.
    bool sameFolders = counts.size() == m_counts.size();
    for (auto a = counts.begin(), b = m_counts.begin(); sameFolders && a != counts.end(); ++a, ++b)
        sameFolders = a->first == b->first;
    if (sameFolders && !m_items.empty()) {
        for (const auto& [folder, count] : counts)
            if (m_counts[folder] != count) {
                m_items[folder]->setText(label(folder, count));
                m_items[folder]->setData(count, ClipCountRole);
            }
        m_counts = std::move(counts);
        return;
    }
    clear();
    setHorizontalHeaderLabels({tr("Folders")});
    std::map<QString, QStandardItem*>& items = m_items;
    items.clear();
    auto* root = new QStandardItem(label(QString(), counts[QString()]));
    root->setData(QString(), FolderRole);
    root->setData(counts[QString()], ClipCountRole);
    root->setEditable(false);
    appendRow(root);
    items[QString()] = root;
    // std::map orders "a" before "a/b": every parent exists before its children.
    for (const auto& [folder, count] : counts) {
        if (folder.isEmpty())
            continue;
        const int slash = folder.lastIndexOf(QLatin1Char('/'));
        QStandardItem* parent = items[slash < 0 ? QString() : folder.left(slash)];
        auto* item = new QStandardItem(label(folder, count));
        item->setData(folder, FolderRole);
        item->setData(count, ClipCountRole);
        item->setEditable(false);
        parent->appendRow(item);
        items[folder] = item;
    }
    m_counts = std::move(counts);
    emit rebuilt();
}

QModelIndex FolderTreeModel::indexOfFolder(const QString& folder) const
{
    const QModelIndexList found = match(index(0, 0), FolderRole, folder, 1,
                                        Qt::MatchExactly | Qt::MatchRecursive);
    return found.isEmpty() ? QModelIndex() : found.first();
}

}  // namespace keypose::ui
