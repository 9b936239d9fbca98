// The indexing progress in the library window's status bar: done / total, the current file,
// the time left, and Cancel.
#pragma once

#include "core/library/library.h"

#include <QWidget>

class QLabel;
class QProgressBar;
class QPushButton;

namespace keypose::ui {

class IndexProgressWidget : public QWidget {
    Q_OBJECT
public:
    explicit IndexProgressWidget(QWidget* parent = nullptr);
    void setProgress(const library::IndexProgress& progress);
    QString text() const;  // the label as shown (tests)

    static QString formatTimeLeft(double seconds);  // "0:41", "1:02:03"; empty when unknown

signals:
    void cancelRequested();

private:
    QProgressBar* m_bar;
    QLabel* m_label;
    QPushButton* m_cancel;
};

}  // namespace keypose::ui
