// File ▸ Export ▸ Clip as BVH… / Keyposes as Keyframes…: the output file, the frames (0-based,
// both included, as `keypose-cli export --range`) and, for keyframes, slerp or hold
// (docs/formats.md, "Export"). The export itself runs in the background (BvhExporter).
#pragma once

#include <QDialog>
#include <QString>

class QCheckBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QSpinBox;

namespace keypose::ui {

struct BvhExportRequest {
    QString path; // the output .bvh
    int first = 0;
    int last = 0;
    bool keyframes = false;
    bool hold = false;
};

class BvhExportDialog : public QDialog {
    Q_OBJECT
public:
    // `frames`: the clip's frame count; `keyposes`: how many (keyframes mode), `inputPath`: the
    // clip's own file, refused as output.
    BvhExportDialog(const BvhExportRequest& initial, int frames, int keyposes,
        const QString& inputPath, QWidget* parent = nullptr);
    BvhExportRequest request() const;

private:
    void browse();
    void updateState();

    BvhExportRequest m_initial;
    QString m_input;
    QLineEdit* m_path;
    QSpinBox* m_first;
    QSpinBox* m_last;
    QCheckBox* m_hold = nullptr;
    QLabel* m_problem;
    QPushButton* m_ok;
};

} // namespace keypose::ui
