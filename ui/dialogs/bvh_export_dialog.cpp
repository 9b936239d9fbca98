#include "ui/dialogs/bvh_export_dialog.h"

#include <QCheckBox>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>

namespace keypose::ui {

BvhExportDialog::BvhExportDialog(const BvhExportRequest& initial, int frames, int keyposes,
    const QString& inputPath, QWidget* parent)
    : QDialog(parent), m_initial(initial), m_input(inputPath)
{
    setObjectName("bvhExportDialog");
    setWindowTitle(initial.keyframes ? tr("Export Keyposes as Keyframes") : tr("Export Clip as BVH"));
    auto* form = new QFormLayout;
    m_path = new QLineEdit(initial.path);
    m_path->setObjectName("bvhPath");
    m_path->setMinimumWidth(380);
    auto* browseButton = new QPushButton(tr("Browse…"));
    connect(browseButton, &QPushButton::clicked, this, &BvhExportDialog::browse);
    auto* fileRow = new QHBoxLayout;
    fileRow->addWidget(m_path, 1);
    fileRow->addWidget(browseButton);
    form->addRow(tr("File:"), fileRow);

    m_first = new QSpinBox;
    m_first->setObjectName("bvhFirst");
    m_last = new QSpinBox;
    m_last->setObjectName("bvhLast");
    for (QSpinBox* s : { m_first, m_last })
        s->setRange(0, std::max(0, frames - 1));
    m_first->setValue(initial.first);
    m_last->setValue(initial.last);
    auto* rangeRow = new QHBoxLayout;
    rangeRow->addWidget(m_first);
    rangeRow->addWidget(new QLabel(tr("to")));
    rangeRow->addWidget(m_last);
    auto* whole = new QPushButton(tr("Whole Clip"));
    connect(whole, &QPushButton::clicked, this, [this, frames] {
        m_first->setValue(0);
        m_last->setValue(frames - 1);
    });
    rangeRow->addWidget(whole);
    rangeRow->addStretch(1);
    form->addRow(tr("Frames:"), rangeRow);
    auto* rangeNote = new QLabel(tr("0-based, both included (%1 frames in the clip)").arg(frames));
    rangeNote->setEnabled(false);
    form->addRow(QString(), rangeNote);

    if (initial.keyframes) {
        m_hold = new QCheckBox(tr("Hold each keypose until the next (stepped)"));
        m_hold->setObjectName("bvhHold");
        m_hold->setChecked(initial.hold);
        m_hold->setToolTip(tr("Off: the frames between two keyposes are rebuilt from them "
                              "(rotations by slerp, positions linearly)"));
        form->addRow(tr("Between keyposes:"), m_hold);
        form->addRow(QString(),
            new QLabel((keyposes == 1 ? tr("1 keypose") : tr("%1 keyposes").arg(keyposes))
                + tr(", with your edits; before the first and after the last the nearest is "
                     "held")));
    }

    m_problem = new QLabel;
    m_problem->setObjectName("bvhProblem");
    m_problem->setStyleSheet("color: #b00020");
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
    m_ok = buttons->button(QDialogButtonBox::Ok);
    m_ok->setText(tr("Export"));
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    auto* layout = new QVBoxLayout(this);
    layout->addLayout(form);
    layout->addWidget(m_problem);
    layout->addWidget(buttons);
    connect(m_path, &QLineEdit::textChanged, this, &BvhExportDialog::updateState);
    connect(m_first, &QSpinBox::valueChanged, this, &BvhExportDialog::updateState);
    connect(m_last, &QSpinBox::valueChanged, this, &BvhExportDialog::updateState);
    updateState();
}

void BvhExportDialog::browse()
{
    const QString path = QFileDialog::getSaveFileName(
        this, windowTitle(), m_path->text(), tr("BVH (*.bvh);;All files (*)"));
    if (!path.isEmpty())
        m_path->setText(path);
}

void BvhExportDialog::updateState()
{
    QString problem;
    const QFileInfo out(m_path->text());
    if (m_path->text().trimmed().isEmpty())
        problem = tr("Choose a file to write.");
    else if (m_first->value() > m_last->value())
        problem = tr("The first frame is after the last.");
    else if (!m_input.isEmpty() && out.absoluteFilePath() == QFileInfo(m_input).absoluteFilePath())
        problem = tr("That is the clip's own file: choose another name.");
    else if (out.isDir())
        problem = tr("That is a folder: give a file name.");
    m_problem->setText(problem);
    m_problem->setVisible(!problem.isEmpty());
    m_ok->setEnabled(problem.isEmpty());
}

BvhExportRequest BvhExportDialog::request() const
{
    BvhExportRequest r = m_initial;
    r.path = m_path->text().trimmed();
    r.first = m_first->value();
    r.last = m_last->value();
    r.hold = m_hold && m_hold->isChecked();
    return r;
}

} // namespace keypose::ui
