// The clip window's chrome around one ClipDocument and its ClipView, shared by every window that
// shows a clip (issue 15, "one window shell"): the standalone clip window (MainWindow) and the
// library window's clip page build their clip menus, toolbar controls and status indicators
// here, from the view's one ClipActions. It holds: File ▸ Save / Save As / Export Keyposes /
// Export ▸ BVH, the speed / loop / follow / ghosts controls and the clip readout, the warnings
// badge, the job and export progress with Cancel, the frame / time readout, the Clip ▸ Info and
// export dialogs and the failed-save and failed-export notices. The host adds its own actions
// (open, recent, quit; Back, Previous/Next Clip, Find Similar Poses) and its title.
// docs/ui.md, "Document and view".
#pragma once

#include "ui/dialogs/export_dialog.h"

#include <QObject>
#include <QPointer>
#include <functional>
#include <map>
#include <string>

class QComboBox;
class QLabel;
class QMainWindow;
class QMenu;
class QMessageBox;
class QProgressBar;
class QSettings;
class QToolBar;
class QToolButton;

namespace keypose::ui {

class BvhExportMenu;
class ClipDocument;
class ClipView;

class ClipShell : public QObject {
    Q_OBJECT
public:
    using RoleMapping = std::map<std::string, std::string>;
    // Puts the status indicators into `host`'s status bar and connects the file and Clip ▸ Info
    // actions of `view`'s ClipActions.
    ClipShell(QMainWindow* host, ClipDocument* document, ClipView* view);
    ~ClipShell() override;

    // File: Save, Save As, Export Keyposes, Export ▸ Clip as BVH / Keyposes as Keyframes.
    void fillFileMenu(QMenu* file);
    // The transport, the speed, loop, follow and ghosts controls, then (right-aligned) the clip
    // readout ("name · fps · frames · kp").
    void fillToolBar(QToolBar* bar);
    // What Clip ▸ Info does with a mapping chosen there (after the dialog has closed).
    void setRoleMappingHandler(std::function<void(const RoleMapping&)> handler)
    {
        m_applyMapping = std::move(handler);
    }
    // Tests and benchmarks: no modal message boxes; messages go to lastMessage() and the bar.
    void setInteractive(bool on) { m_interactive = on; }
    void showMessage(const QString& title, const QString& text, bool error);
    QString lastMessage() const { return m_lastMessage; }
    // The clip's name as the title shows it; and whether edits wait to be stored ("[*]").
    QString clipTitle() const;
    bool hasUnsavedEdits() const;

    // A window showing something else (the library page) hides the frame readout and badge.
    void setIndicatorsShown(bool on);

    BvhExportMenu* bvhExport() const { return m_bvhExport; }
    QMessageBox* saveNotice() const { return m_saveNotice; } // the non-modal failed-save notice
    QMessageBox* exportNotice() const { return m_exportNotice; }
    // The export dialog's last settings (QSettings "export/…").
    void restoreSettings(QSettings& settings);
    void saveSettings(QSettings& settings) const;

public slots:
    bool saveEdits(); // to the edits store; false (and says why) if it cannot be written
    bool saveEditsAs();
    void showExportDialog();
    // In the background (what Export Keyposes does): progress and Cancel in the status bar; the
    // result, or why it failed, in the status bar and a notice that does not block.
    void startExport(const ExportSettings& settings);
    void showClipInfo();

signals:
    void titleChanged(); // clipTitle() or hasUnsavedEdits() may have changed
    void exportSettingsChanged();

private:
    void buildStatusBar();
    void connectDocument();
    void onClipReady();
    void onSaveFailed(const QString& error);
    void updateEnabled();
    void updateClipInfo();
    void updateFrameLabel();

    QMainWindow* m_host;
    QPointer<ClipDocument> m_doc; // borrowed, like the view
    ClipView* m_view;
    bool m_shown = true;
    std::function<void(const RoleMapping&)> m_applyMapping;
    bool m_interactive = true;
    QString m_lastMessage;
    ExportSettings m_exportSettings;
    bool m_saveFailureShown = false; // the notice comes once per clip, the status bar each time
    QPointer<QMessageBox> m_saveNotice;
    QPointer<QMessageBox> m_exportNotice;
    BvhExportMenu* m_bvhExport = nullptr;

    QLabel* m_clipInfo = nullptr;
    QLabel* m_frameLabel = nullptr;
    QProgressBar* m_progress = nullptr;
    QToolButton* m_cancelButton = nullptr;
    QProgressBar* m_exportProgress = nullptr;
    QToolButton* m_exportCancel = nullptr;
    QToolButton* m_warningsButton = nullptr;
    QComboBox* m_speedCombo = nullptr;
};

} // namespace keypose::ui
