// File ▸ Export Keyposes: where and how to write the keypose thumbnails (PNG, optional contact
// sheet) and the keypose list (JSON, CSV). The window does the writing.
#pragma once

#include <QColor>
#include <QDialog>
#include <QSize>
#include <QString>

class QLineEdit;
class QSpinBox;
class QRadioButton;
class QCheckBox;
class QPushButton;

namespace keypose::ui {

struct ExportSettings {
    QString dir;
    QSize size{320, 320};
    bool transparent = false;
    QColor background{245, 245, 242};
    bool sideView = true;  // false: the 3-D view's camera
    bool thumbnails = true;
    bool sheet = true;
    bool json = true;
    bool csv = true;
};

class ExportDialog : public QDialog {
    Q_OBJECT
public:
    // `viewCameraAvailable`: whether "same camera as the view" can be offered.
    ExportDialog(const ExportSettings& initial, int keyposeCount, bool viewCameraAvailable,
                 QWidget* parent = nullptr);
    ExportSettings settings() const;

private:
    void chooseColour();
    void updateState();

    QLineEdit* m_dir;
    QSpinBox* m_width;
    QSpinBox* m_height;
    QRadioButton* m_solid;
    QRadioButton* m_transparent;
    QPushButton* m_colour;
    QColor m_background;
    QRadioButton* m_side;
    QRadioButton* m_viewCamera;
    QCheckBox* m_thumbnails;
    QCheckBox* m_sheet;
    QCheckBox* m_json;
    QCheckBox* m_csv;
    QPushButton* m_ok;
};

}  // namespace keypose::ui
