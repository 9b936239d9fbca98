// Clip ▸ Info: what Keypose made of a clip — the naming scheme or "by structure", the joint
// used for each role and which are stand-ins, rotation orders and channel layout, up axis,
// unit, body height, frame rate, excluded lead-in/out, every warning — and a role mapping the
// user can change from the skeleton's joints (emitted; the window re-analyses and remembers it).
#pragma once

#include "core/keypose/analysis.h"
#include "core/model/clip.h"

#include <QDialog>
#include <QList>
#include <QPair>
#include <functional>
#include <map>
#include <string>

class QComboBox;
class QLabel;
class QListWidget;
class QPushButton;
class QTableWidget;

namespace keypose::ui {

using RoleMapping = std::map<std::string, std::string>;  // role name -> joint name
// Rows the window adds above the clip's health (file, frames, keyposes, where edits live).
using ClipFacts = QList<QPair<QString, QString>>;

// What the reader found about the file (Clip::facts: FBX version, takes, declared unit and up
// axis), as rows for the dialog.
ClipFacts clipFileFacts(const Clip& clip);

// The facts the dialog shows, as plain text lines (also what a test or the badge tooltip reads).
struct ClipHealthFacts {
    QString scheme, upAxis, unit, bodyHeight, frameRate, leadInOut, rotationOrders, channelLayout;
    bool attention = false;  // something was guessed: stand-ins, by structure, generic, sides
};
ClipHealthFacts clipHealthFacts(const Clip& clip, const Analysis& analysis);
// True when the window should show a badge: a role stand-in, roles by structure, generic mode,
// guessed sides, an up axis that had to be assumed, or joint names that contradict the roles
// (issue 18: role-name-conflict, role-head-below-hips).
bool clipHealthNeedsAttention(const Analysis& analysis);
// The warnings that say a role may be wrong (the list marks them): role-stand-in,
// sides-guessed, role-name-conflict, role-head-below-hips. Names that overrode the shape
// (role-name-override) are a decision taken on the names' word, not a doubt.
bool warningNeedsAttention(const Warning& warning);

class ClipHealthDialog : public QDialog {
    Q_OBJECT
public:
    ClipHealthDialog(const Clip& clip, const Analysis& analysis, QWidget* parent = nullptr,
                     const ClipFacts& facts = {});

    // The mapping as chosen in the dialog: every role set by the user before or in the dialog.
    RoleMapping mapping() const;
    QComboBox* jointChooser(int role) const;  // for tests and keyboard users: one per role
    QPushButton* applyButton() const { return m_apply; }

signals:
    // The user applied a changed mapping: re-analyse the clip with it and remember it for the
    // skeleton (RoleMappingStore::remember(skeletonSignature(...), mapping)).
    void mappingChosen(const keypose::ui::RoleMapping& mapping);

private:
    void updateApply();

    RoleMapping m_initial;
    std::vector<std::string> m_current;  // joint per role as analysed ("" = none)
    QTableWidget* m_roles = nullptr;
    QListWidget* m_warnings = nullptr;
    QPushButton* m_apply = nullptr;
};

// Shows the dialog (modal); `onMapping` is called with a mapping the user applied.
void showClipHealth(QWidget* parent, const Clip& clip, const Analysis& analysis,
                    const std::function<void(const RoleMapping&)>& onMapping,
                    const ClipFacts& facts = {});

}  // namespace keypose::ui
