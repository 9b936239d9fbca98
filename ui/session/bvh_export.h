// Clips out as BVH from a window (issue 16; docs/formats.md "Export", docs/ui.md): File ▸
// Export ▸ Clip as BVH… / Keyposes as Keyframes…. BvhExporter writes one file on a worker thread
// (core/io/clip_export: atomic, the input refused) with progress and Cancel; BvhExportMenu is the
// submenu, its dialog, and the status-bar progress + Cancel of a main window.
#pragma once

#include "core/io/clip_export.h"
#include "core/model/clip.h"

#include <QFuture>
#include <QObject>
#include <QPointer>
#include <QString>

#include <atomic>
#include <functional>
#include <memory>
#include <vector>

class QAction;
class QMainWindow;
class QMenu;
class QMessageBox;
class QProgressBar;
class QToolButton;

namespace keypose::ui {

class BvhExporter : public QObject {
    Q_OBJECT
public:
    explicit BvhExporter(QObject* parent = nullptr);
    ~BvhExporter() override; // cancels a running export and waits for it

    // Starts writing `clip` to `path`; false (nothing started) while another export runs.
    // `options.progress` is set here.
    bool start(std::shared_ptr<const Clip> clip, const QString& path, ExportOptions options);
    bool isRunning() const { return m_running; }
    void cancel(); // finished(…, cancelled = true) follows; nothing is written
    void wait();

signals:
    void progress(int done, int total);
    // `error` empty on success (the file is written), else why not (the target is untouched).
    void finished(const QString& path, const QString& error, bool cancelled);

private:
    QFuture<QString> m_future;
    std::shared_ptr<std::atomic<bool>> m_cancel;
    bool m_running = false;
};

// What a window exports: its clip, the clip's file, and the keyposes the user sees (edits in).
struct BvhExportSource {
    std::shared_ptr<const Clip> clip;
    QString path;
    std::vector<int> keyposes;
};

class BvhExportMenu : public QObject {
    Q_OBJECT
public:
    // Adds the "Export" submenu to `file` and a progress bar + Cancel to `window`'s status bar.
    BvhExportMenu(QMainWindow* window, QMenu* file, std::function<BvhExportSource()> source);

    QAction* clipAction() const { return m_clipAction; }
    QAction* keyframesAction() const { return m_keyframesAction; }
    BvhExporter* exporter() const { return m_exporter; }
    QMessageBox* notice() const { return m_notice; }
    // Starts an export without the dialog (tests, scripts); false when it cannot start.
    bool startExport(const QString& path, const ExportOptions& options, QString* error = nullptr);
    void updateEnabled();

private:
    void showDialog(bool keyframes);

    QMainWindow* m_window;
    std::function<BvhExportSource()> m_source;
    QAction* m_clipAction;
    QAction* m_keyframesAction;
    BvhExporter* m_exporter;
    QProgressBar* m_progress;
    QToolButton* m_cancel;
    QPointer<QMessageBox> m_notice;
    bool m_hold = false;
};

} // namespace keypose::ui
