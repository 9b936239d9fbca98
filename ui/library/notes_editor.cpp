#include "ui/library/notes_editor.h"

#include <QDialogButtonBox>
#include <QLabel>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QVBoxLayout>

namespace keypose::ui {

NotesEditor::NotesEditor(Saver saver, QWidget* parent)
    : QDialog(parent)
    , m_saver(std::move(saver))
    , m_editor(new QPlainTextEdit(this))
    , m_heading(new QLabel(this))
    , m_status(new QLabel(this))
    , m_buttons(new QDialogButtonBox(QDialogButtonBox::Save | QDialogButtonBox::Cancel, this))
{
    setObjectName(QStringLiteral("notesEditor"));
    setModal(false);
    m_editor->setObjectName(QStringLiteral("notesText"));
    m_editor->setPlaceholderText(tr("What this clip is, what to fix, where it is used…"));
    m_editor->setTabChangesFocus(true);
    m_status->setObjectName(QStringLiteral("notesStatus"));
    m_status->setWordWrap(true);
    m_status->hide();
    auto* layout = new QVBoxLayout(this);
    m_heading->setObjectName(QStringLiteral("notesHeading"));
    m_heading->setTextFormat(Qt::PlainText);
    layout->addWidget(m_heading);
    layout->addWidget(m_editor, 1);
    layout->addWidget(m_status);
    layout->addWidget(m_buttons);
    m_buttons->button(QDialogButtonBox::Save)->setToolTip(tr("Store the note in the library (Ctrl+S)"));
    m_buttons->button(QDialogButtonBox::Save)->setShortcut(QKeySequence::Save);
    connect(m_buttons, &QDialogButtonBox::accepted, this, [this] {
        if (save())
            hide();
    });
    connect(m_buttons, &QDialogButtonBox::rejected, this, &NotesEditor::reject);
    connect(m_editor, &QPlainTextEdit::textChanged, this, &NotesEditor::updateTitle);
    resize(460, 300);
}

void NotesEditor::edit(qint64 clip, const QString& clipName, const QString& stored)
{
    m_clip = clip;
    m_name = clipName;
    m_base = stored;
    m_status->hide();
    m_editor->setPlainText(stored);
    m_editor->moveCursor(QTextCursor::End);
    updateTitle();
}

bool NotesEditor::isModified() const { return m_clip >= 0 && m_editor->toPlainText() != m_base; }

void NotesEditor::mergeOutside(const QString& stored)
{
    if (m_clip < 0 || stored == m_base)
        return;
    if (!isModified()) {
        m_base = stored;
        m_editor->setPlainText(stored);
        m_status->setText(tr("The note was changed by another Keypose or a script: shown here."));
    } else {
        m_base = stored; // Save replaces it: the last writer wins for the whole note
        m_status->setText(tr("The note was changed by another Keypose or a script meanwhile; "
                             "Save stores yours over it. Theirs: “%1”")
                              .arg(stored.left(200)));
    }
    m_status->show();
    updateTitle();
}

bool NotesEditor::save()
{
    if (m_clip < 0)
        return false;
    const QString text = m_editor->toPlainText();
    const QString error = m_saver(m_clip, text);
    if (!error.isEmpty()) {
        m_status->setText(tr("Not saved (your text is kept): %1").arg(error));
        m_status->show();
        return false;
    }
    m_base = text;
    m_status->hide();
    updateTitle();
    emit saved(m_clip);
    return true;
}

bool NotesEditor::confirmLeave()
{
    if (!isVisible() || !isModified())
        return true;
    if (!m_interactive)
        return save(); // tests and scripts: never dropped without a word
    const auto answer = QMessageBox::question(this, tr("Unsaved note"),
        tr("The note of %1 was changed. Save it?").arg(m_name),
        QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
    if (answer == QMessageBox::Cancel)
        return false;
    if (answer == QMessageBox::Save)
        return save();
    m_editor->setPlainText(m_base);
    return true;
}

void NotesEditor::reject()
{
    if (isModified() && m_interactive) {
        const auto answer = QMessageBox::question(this, tr("Unsaved note"),
            tr("Forget the changes to the note of %1?").arg(m_name),
            QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Cancel);
        if (answer != QMessageBox::Discard)
            return;
    }
    m_editor->setPlainText(m_base);
    QDialog::reject();
}

void NotesEditor::updateTitle()
{
    const QString changed = isModified() ? QStringLiteral(" *") : QString();
    setWindowTitle(tr("Notes — %1%2").arg(m_name, changed));
    m_heading->setText(tr("Note of %1%2 — stored in the library when you press Save")
                           .arg(m_name, isModified() ? tr(" (changed)") : QString()));
}

} // namespace keypose::ui
