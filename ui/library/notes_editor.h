// Clip ▸ Notes… (issue 17): a library clip's note, edited in a window of its own beside the clip
// view (not modal, so the clip plays and the window's poll goes on while it is open).
//
// Save model: the note is stored when Save is pressed — one Library::setNote, one transaction —
// never while typing and never from an undo command; Cancel, Esc or closing the window forgets
// what was typed (asked first when there is any). A failed save keeps the window and its text
// and says why. Another writer's note comes in through mergeOutside (the library window's
// checkOutsideChanges): an editor nobody typed in takes it; typed text is kept (Save stores it:
// the last writer wins, for the whole note) and the window says the note changed elsewhere.
#pragma once

#include <QDialog>
#include <functional>

class QDialogButtonBox;
class QLabel;
class QPlainTextEdit;

namespace keypose::ui {

class NotesEditor : public QDialog {
    Q_OBJECT
public:
    // Stores `note` for `clip`; returns an error for a person, empty when stored.
    using Saver = std::function<QString(qint64 clip, const QString& note)>;
    NotesEditor(Saver saver, QWidget* parent = nullptr);

    // Shows `stored`, the note read now, for `clip` (the caller asks about the clip edited
    // before first: confirmLeave).
    void edit(qint64 clip, const QString& clipName, const QString& stored);
    qint64 clip() const { return m_clip; }
    bool isModified() const; // the text differs from the note last read or stored
    // The stored note read again: taken when nothing was typed, else noted beside Save.
    void mergeOutside(const QString& stored);
    // Saves; false (the window stays, the text kept) when the saver failed.
    bool save();
    // Before the clip goes (another clip opened, Back, the window closed) with typed text:
    // Save / Discard / Cancel when interactive, else saved (never dropped without a word).
    // False: stay (Cancel, or the save failed).
    bool confirmLeave();
    void setInteractive(bool on) { m_interactive = on; }

    QPlainTextEdit* editor() const { return m_editor; }
    QLabel* statusLabel() const { return m_status; }
    QString storedNote() const { return m_base; }

signals:
    void saved(qint64 clip);

protected:
    void reject() override; // Cancel, Esc, the close button

private:
    void updateTitle();

    Saver m_saver;
    qint64 m_clip = -1;
    QString m_name;
    QString m_base; // the stored note as last read or written
    bool m_interactive = true;
    QPlainTextEdit* m_editor;
    QLabel* m_heading; // "Note of CLIP" (no window manager shows the title: Xvfb, some kiosks)
    QLabel* m_status;
    QDialogButtonBox* m_buttons;
};

} // namespace keypose::ui
