// Progress in the library window's status bar: a label, a bar and Cancel (ProgressStrip), for
// indexing (done / total, the current file, the time left) and for the batch actions
// (ui/library/batch_actions).
#pragma once

#include "core/library/library.h"

#include <QWidget>

class QLabel;
class QProgressBar;
class QPushButton;

namespace keypose::ui {

class ProgressStrip : public QWidget {
    Q_OBJECT
public:
    // `name` and `cancelName`: the object names of the strip and its Cancel button (tests).
    ProgressStrip(const QString& name, const QString& cancelName, QWidget* parent = nullptr);
    QString text() const;  // the label as shown (tests)

signals:
    void cancelRequested();

protected:
    void setState(int done, int total, const QString& text);

private:
    QProgressBar* m_bar;
    QLabel* m_label;
    QPushButton* m_cancel;
};

class IndexProgressWidget : public ProgressStrip {
    Q_OBJECT
public:
    explicit IndexProgressWidget(QWidget* parent = nullptr);
    void setProgress(const library::IndexProgress& progress);

    static QString formatTimeLeft(double seconds);  // "0:41", "1:02:03"; empty when unknown
};

}  // namespace keypose::ui
