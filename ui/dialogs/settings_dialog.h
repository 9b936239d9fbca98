// Edits the method's parameters (Params: fc, fmax, fmin, rf, k, lead-in/out). The window
// re-analyses with the result; keypose edits are kept (they are per-frame overrides).
#pragma once

#include "core/keypose/params.h"

#include <QDialog>

class QDoubleSpinBox;
class QSpinBox;
class QCheckBox;
class QLabel;

namespace keypose::ui {

class SettingsDialog : public QDialog {
    Q_OBJECT
public:
    explicit SettingsDialog(const Params& params, QWidget* parent = nullptr);
    Params params() const;  // the edited copy (validated when accepted)

    void accept() override;

private:
    void setValues(const Params& params);
    void updateScaleCount();

    Params m_base;
    QDoubleSpinBox* m_fc;
    QDoubleSpinBox* m_fmax;
    QDoubleSpinBox* m_fmin;
    QDoubleSpinBox* m_rf;
    QDoubleSpinBox* m_k;
    QSpinBox* m_leadIn;
    QSpinBox* m_leadOut;
    QCheckBox* m_heightNorm;
    QLabel* m_scales;
};

}  // namespace keypose::ui
