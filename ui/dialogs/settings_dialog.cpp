#include "ui/dialogs/settings_dialog.h"

#include <QCheckBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>
#include <cmath>

namespace keypose::ui {

namespace {
QDoubleSpinBox* spin(double lo, double hi, double step, int decimals, const QString& suffix)
{
    auto* s = new QDoubleSpinBox;
    s->setRange(lo, hi);
    s->setSingleStep(step);
    s->setDecimals(decimals);
    s->setSuffix(suffix);
    return s;
}
}  // namespace

SettingsDialog::SettingsDialog(const Params& params, QWidget* parent)
    : QDialog(parent), m_base(params)
{
    setWindowTitle(tr("Method Parameters"));
    auto* form = new QFormLayout;
    m_fc = spin(0.5, 60, 0.5, 2, tr(" Hz"));
    m_fmax = spin(0.05, 30, 0.1, 2, tr(" Hz"));
    m_fmin = spin(0.01, 30, 0.05, 3, tr(" Hz"));
    m_rf = spin(0.5, 0.995, 0.005, 3, QString());
    m_k = spin(0.5, 10, 0.05, 2, QString());
    m_leadIn = new QSpinBox;
    m_leadOut = new QSpinBox;
    for (QSpinBox* s : {m_leadIn, m_leadOut}) {
        s->setRange(-1, 100000);
        s->setSpecialValueText(tr("detect"));
        s->setSuffix(tr(" frames"));
    }
    m_heightNorm = new QCheckBox(tr("Speeds in body heights per second"));
    m_scales = new QLabel;
    form->addRow(tr("Position low-pass &fc:"), m_fc);
    form->addRow(tr("Finest scale f&max:"), m_fmax);
    form->addRow(tr("Coarsest scale f&min:"), m_fmin);
    form->addRow(tr("Scale &ratio rf:"), m_rf);
    form->addRow(QString(), m_scales);
    form->addRow(tr("Mojena's &k:"), m_k);
    form->addRow(tr("Lead-&in to drop:"), m_leadIn);
    form->addRow(tr("Lead-&out to drop:"), m_leadOut);
    form->addRow(QString(), m_heightNorm);

    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel |
                                         QDialogButtonBox::RestoreDefaults);
    connect(buttons, &QDialogButtonBox::accepted, this, &SettingsDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &SettingsDialog::reject);
    connect(buttons->button(QDialogButtonBox::RestoreDefaults), &QPushButton::clicked, this,
            [this] { setValues(Params{}); });
    auto* note = new QLabel(tr("The clip is re-analysed with these values; your keypose edits "
                               "are kept. Defaults are the paper's (§3.2)."));
    note->setWordWrap(true);
    auto* layout = new QVBoxLayout(this);
    layout->addLayout(form);
    layout->addWidget(note);
    layout->addWidget(buttons);
    for (QDoubleSpinBox* s : {m_fmax, m_fmin, m_rf})
        connect(s, &QDoubleSpinBox::valueChanged, this, &SettingsDialog::updateScaleCount);
    setValues(params);
}

void SettingsDialog::setValues(const Params& p)
{
    m_fc->setValue(p.fc);
    m_fmax->setValue(p.fmax);
    m_fmin->setValue(p.fmin);
    m_rf->setValue(p.rf);
    m_k->setValue(p.k);
    m_leadIn->setValue(p.leadIn);
    m_leadOut->setValue(p.leadOut);
    m_heightNorm->setChecked(p.heightNormalise);
    updateScaleCount();
}

void SettingsDialog::updateScaleCount()
{
    const double fmax = m_fmax->value(), fmin = m_fmin->value(), rf = m_rf->value();
    if (fmin < fmax && rf > 0 && rf < 1) {
        const int n = int(std::floor(std::log(fmin / fmax) / std::log(rf) + 1e-9)) + 1;
        m_scales->setText(tr("%1 scales from %2 Hz down to %3 Hz").arg(n).arg(fmax).arg(fmin));
    } else {
        m_scales->setText(tr("fmin must be below fmax and 0 < rf < 1"));
    }
}

Params SettingsDialog::params() const
{
    Params p = m_base;
    p.fc = m_fc->value();
    p.fmax = m_fmax->value();
    p.fmin = m_fmin->value();
    p.rf = m_rf->value();
    p.k = m_k->value();
    p.leadIn = m_leadIn->value();
    p.leadOut = m_leadOut->value();
    p.heightNormalise = m_heightNorm->isChecked();
    return p;
}

void SettingsDialog::accept()
{
    try {
        params().validate();
    } catch (const std::exception& e) {
        QMessageBox::warning(this, windowTitle(), QString::fromStdString(e.what()));
        return;
    }
    QDialog::accept();
}

}  // namespace keypose::ui
