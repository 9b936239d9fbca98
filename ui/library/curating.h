// Curating in the library window (issue 17): the filter row (rating ≥ N, colour label, tag, has
// ground truth, has a note, one button that clears every filter), the Rating ▸ / Label ▸ /
// Tags… menus, the tag edits a "Tags…" dialog asks for, and the marks a tile draws (stars, a
// coloured corner). The window stores what they ask through library::Library.
#pragma once

#include "core/library/library.h"
#include "ui/library/library_filter.h"

#include <QStringList>
#include <QWidget>
#include <functional>
#include <vector>

class QCheckBox;
class QComboBox;
class QMenu;
class QPainter;
class QPushButton;

namespace keypose::ui {

class CurationFilterBar : public QWidget {
    Q_OBJECT
public:
    explicit CurationFilterBar(QWidget* parent = nullptr);

    // The curating fields of `f` from the widgets (the others are left as they are).
    void readInto(LibraryFilter& f) const;
    // The widgets follow `f`'s curating fields, without emitting changed().
    void showFilter(const LibraryFilter& f);
    // The tags offered (every tag of the library); the chosen one stays chosen.
    void setTags(const QStringList& tags);

    QComboBox* ratingBox() const { return m_rating; }
    QComboBox* labelBox() const { return m_label; }
    QComboBox* tagBox() const { return m_tag; }
    QCheckBox* truthBox() const { return m_truth; }
    QCheckBox* notesBox() const { return m_notes; }
    QPushButton* clearButton() const { return m_clear; }

signals:
    void changed();
    void clearRequested();

private:
    QComboBox* m_rating;
    QComboBox* m_label;
    QComboBox* m_tag;
    QCheckBox* m_truth;
    QCheckBox* m_notes;
    QPushButton* m_clear;
};

struct CurationActions {
    std::function<void(int)> rate; // 0–5
    std::function<void(library::ColourLabel)> label;
    std::function<void()> editTags; // opens "Tags…"
};
// Rating ▸ (0–5 stars), Label ▸ (none and the five colours) and Tags… appended to `menu`;
// `current` (may be null) has its rating and label checked.
void addCurationMenus(QMenu& menu, const library::ClipRow* current, const CurationActions& actions);

// What turns the tags `current` into the comma-separated `text`: the tags to add and to remove,
// compared without regard to case (so "walk" → "Walk" changes nothing). Each is one row.
struct TagChanges {
    QStringList add, remove;
};
TagChanges tagChanges(const std::vector<std::string>& current, const QString& text);

// On a tile: the colour label as a coloured corner (top right of `tile`) and the stars at the
// right end of `infoRect`. Nothing for a clip with neither.
void paintCurationMarks(QPainter* p, const QRect& tile, const QRect& infoRect,
    const library::ClipRow& clip, const QPalette& palette);

} // namespace keypose::ui
