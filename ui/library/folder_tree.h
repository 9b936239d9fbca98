// The library's folders as a tree beside the grid: the root, then every folder that holds clips
// (and their parents), each with the number of clips under it. Selecting one filters the grid.
#pragma once

#include <QStandardItemModel>
#include <QTimer>
#include <map>

namespace keypose::ui {

class LibraryModel;

class FolderTreeModel : public QStandardItemModel {
    Q_OBJECT
public:
    enum Role { FolderRole = Qt::UserRole + 1, ClipCountRole };  // QString ('/'; "" = root), int

    // Follows `clips`: rebuilt (once per event-loop round) when its rows are reset, inserted or
    // removed — the indexer inserts thousands one by one.
    explicit FolderTreeModel(LibraryModel* clips, const QString& rootName, QObject* parent = nullptr);

    QModelIndex indexOfFolder(const QString& folder) const;  // invalid when unknown
    void rebuild();  // now, without waiting for the event loop

signals:
    void rebuilt();  // the folders changed (items were recreated)

private:
    QTimer m_pending;

    LibraryModel* m_clips;
    QString m_rootName;
    std::map<QString, int> m_counts;           // clips per folder, ancestors included
    std::map<QString, QStandardItem*> m_items;
};

}  // namespace keypose::ui
