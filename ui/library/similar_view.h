// "Find similar poses" results: a grid of (clip, frame, thumbnail, distance) from
// Library::similar, best first; clicking one opens that clip at that frame.
#pragma once

#include "core/library/library.h"
#include "ui/library/thumbnail_scheduler.h"

#include <QAbstractListModel>
#include <QCheckBox>
#include <QListView>
#include <QSpinBox>
#include <QStyledItemDelegate>
#include <functional>
#include <vector>

namespace keypose::ui {

class SimilarModel : public QAbstractListModel {
    Q_OBJECT
public:
    enum Role { ClipIdRole = Qt::UserRole + 1, FrameRole, DistanceRole, MirroredRole };
    struct Result {
        library::Library::Match match;
        QString name;  // the clip's relative path
    };
    using QAbstractListModel::QAbstractListModel;
    void setResults(std::vector<Result> results);
    const std::vector<Result>& results() const { return m_results; }
    int rowCount(const QModelIndex& parent = {}) const override;
    QVariant data(const QModelIndex& index, int role = Qt::DisplayRole) const override;

private:
    std::vector<Result> m_results;
};

// The results page's options (issue 17): "Exclude this clip", "Best per clip" and the number
// of results, remembered in QSettings ("library/similar…"); changed() re-runs the search.
class SimilarOptionsBar : public QWidget {
    Q_OBJECT
public:
    explicit SimilarOptionsBar(QWidget* parent = nullptr);
    // top, excludeQueryClip, bestPerClip as shown (mirror and accept are the caller's).
    library::Library::SimilarOptions options() const;
    QCheckBox* excludeBox() const { return m_exclude; }
    QCheckBox* bestBox() const { return m_best; }
    QSpinBox* countBox() const { return m_count; }

signals:
    void changed();

private:
    QCheckBox* m_exclude;
    QCheckBox* m_best;
    QSpinBox* m_count;
};

class SimilarView : public QListView {
    Q_OBJECT
public:
    explicit SimilarView(QWidget* parent = nullptr);
    void setScheduler(ThumbnailScheduler* scheduler);  // borrowed
    SimilarModel* resultModel() { return &m_model; }
    void showResults(std::vector<SimilarModel::Result> results);
    void requestThumbnails();  // every result's thumbnail, best first

signals:
    void openRequested(qint64 clip, int frame);

private:
    SimilarModel m_model;
    ThumbnailScheduler* m_scheduler = nullptr;
};

}  // namespace keypose::ui
