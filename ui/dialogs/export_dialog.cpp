#include "ui/dialogs/export_dialog.h"

#include <QButtonGroup>
#include <QCheckBox>
#include <QColorDialog>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRadioButton>
#include <QSpinBox>
#include <QVBoxLayout>

namespace keypose::ui {

ExportDialog::ExportDialog(const ExportSettings& initial, int keyposeCount,
                           bool viewCameraAvailable, QWidget* parent)
    : QDialog(parent), m_background(initial.background)
{
    setWindowTitle(tr("Export Keyposes"));
    auto* layout = new QVBoxLayout(this);
    layout->addWidget(new QLabel(tr("%n keypose(s) will be exported.", nullptr, keyposeCount)));

    auto* where = new QHBoxLayout;
    m_dir = new QLineEdit(initial.dir);
    auto* browse = new QPushButton(tr("&Browse…"));
    where->addWidget(new QLabel(tr("&Folder:")));
    where->addWidget(m_dir, 1);
    where->addWidget(browse);
    qobject_cast<QLabel*>(where->itemAt(0)->widget())->setBuddy(m_dir);
    layout->addLayout(where);
    connect(browse, &QPushButton::clicked, this, [this] {
        const QString d = QFileDialog::getExistingDirectory(this, tr("Export to"), m_dir->text());
        if (!d.isEmpty())
            m_dir->setText(d);
    });

    auto* images = new QGroupBox(tr("Thumbnails (PNG)"));
    m_thumbnails = new QCheckBox(tr("Write one PNG per keypose"));
    m_thumbnails->setChecked(initial.thumbnails);
    auto* form = new QFormLayout;
    auto* sizeRow = new QHBoxLayout;
    m_width = new QSpinBox;
    m_height = new QSpinBox;
    for (QSpinBox* s : {m_width, m_height}) {
        s->setRange(32, 4096);
        s->setSuffix(tr(" px"));
    }
    m_width->setValue(initial.size.width());
    m_height->setValue(initial.size.height());
    sizeRow->addWidget(m_width);
    sizeRow->addWidget(new QLabel(QStringLiteral("×")));
    sizeRow->addWidget(m_height);
    sizeRow->addStretch();
    form->addRow(m_thumbnails);
    form->addRow(tr("Size:"), sizeRow);

    auto* bgRow = new QHBoxLayout;
    m_solid = new QRadioButton(tr("Solid"));
    m_transparent = new QRadioButton(tr("Transparent"));
    m_colour = new QPushButton;
    m_colour->setToolTip(tr("Background colour"));
    (initial.transparent ? m_transparent : m_solid)->setChecked(true);
    bgRow->addWidget(m_solid);
    bgRow->addWidget(m_colour);
    bgRow->addWidget(m_transparent);
    bgRow->addStretch();
    form->addRow(tr("Background:"), bgRow);
    connect(m_colour, &QPushButton::clicked, this, &ExportDialog::chooseColour);

    auto* camRow = new QHBoxLayout;
    m_side = new QRadioButton(tr("Automatic side view"));
    m_viewCamera = new QRadioButton(tr("Same camera as the 3-D view"));
    m_viewCamera->setEnabled(viewCameraAvailable);
    if (!viewCameraAvailable)
        m_viewCamera->setToolTip(tr("The 3-D view does not expose its camera in this build"));
    (initial.sideView || !viewCameraAvailable ? m_side : m_viewCamera)->setChecked(true);
    auto* camGroup = new QButtonGroup(this);
    camGroup->addButton(m_side);
    camGroup->addButton(m_viewCamera);
    camRow->addWidget(m_side);
    camRow->addWidget(m_viewCamera);
    camRow->addStretch();
    form->addRow(tr("Camera:"), camRow);
    m_sheet = new QCheckBox(tr("Also a contact sheet (sheet.png)"));
    m_sheet->setChecked(initial.sheet);
    form->addRow(QString(), m_sheet);
    images->setLayout(form);
    layout->addWidget(images);

    auto* lists = new QGroupBox(tr("Keypose list"));
    auto* listLayout = new QVBoxLayout(lists);
    m_json = new QCheckBox(tr("keyposes.json"));
    m_csv = new QCheckBox(tr("keyposes.csv (frame, time, intensity, rank, origin)"));
    m_json->setChecked(initial.json);
    m_csv->setChecked(initial.csv);
    listLayout->addWidget(m_json);
    listLayout->addWidget(m_csv);
    layout->addWidget(lists);

    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
    m_ok = buttons->button(QDialogButtonBox::Ok);
    m_ok->setText(tr("Export"));
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    layout->addWidget(buttons);

    for (QAbstractButton* b : std::initializer_list<QAbstractButton*>{
             m_thumbnails, m_solid, m_transparent, m_json, m_csv})
        connect(b, &QAbstractButton::toggled, this, &ExportDialog::updateState);
    connect(m_dir, &QLineEdit::textChanged, this, &ExportDialog::updateState);
    updateState();
}

void ExportDialog::chooseColour()
{
    const QColor c = QColorDialog::getColor(m_background, this, tr("Background"));
    if (c.isValid()) {
        m_background = c;
        updateState();
    }
}

void ExportDialog::updateState()
{
    m_colour->setStyleSheet(QStringLiteral("background-color: %1; min-width: 2.5em;")
                                .arg(m_background.name()));
    const bool images = m_thumbnails->isChecked();
    for (QWidget* w : std::initializer_list<QWidget*>{m_width, m_height, m_solid, m_transparent,
                                                      m_side, m_sheet})
        w->setEnabled(images);
    m_colour->setEnabled(images && m_solid->isChecked());
    m_ok->setEnabled(!m_dir->text().trimmed().isEmpty() &&
                     (images || m_json->isChecked() || m_csv->isChecked()));
}

ExportSettings ExportDialog::settings() const
{
    ExportSettings s;
    s.dir = m_dir->text().trimmed();
    s.size = QSize(m_width->value(), m_height->value());
    s.transparent = m_transparent->isChecked();
    s.background = m_background;
    s.sideView = !m_viewCamera->isChecked();
    s.thumbnails = m_thumbnails->isChecked();
    s.sheet = m_sheet->isChecked();
    s.json = m_json->isChecked();
    s.csv = m_csv->isChecked();
    return s;
}

}  // namespace keypose::ui
