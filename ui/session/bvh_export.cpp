#include "ui/session/bvh_export.h"

#include "ui/dialogs/bvh_export_dialog.h"

#include <QAction>
#include <QDir>
#include <QFileInfo>
#include <QMainWindow>
#include <QMenu>
#include <QMessageBox>
#include <QProgressBar>
#include <QStatusBar>
#include <QToolButton>
#include <QtConcurrent/QtConcurrentRun>
#include <QFutureWatcher>

namespace keypose::ui {

BvhExporter::BvhExporter(QObject* parent) : QObject(parent) {}

BvhExporter::~BvhExporter()
{
    cancel();
    wait();
}

bool BvhExporter::start(std::shared_ptr<const Clip> clip, const QString& path, ExportOptions options)
{
    if (m_running || !clip)
        return false;
    m_running = true;
    m_cancel = std::make_shared<std::atomic<bool>>(false);
    auto cancelled = m_cancel;
    QPointer<BvhExporter> self(this);
    options.progress = [self, cancelled](int done, int total) {
        // Queued to this object; it outlives the work (the destructor waits).
        if (self)
            QMetaObject::invokeMethod(
                self.data(), [self, done, total] { if (self) emit self->progress(done, total); },
                Qt::QueuedConnection);
        return !cancelled->load();
    };
    const std::string out = QFile::encodeName(path).toStdString();
    m_future = QtConcurrent::run([clip, out, options]() -> QString {
        try {
            exportBvh(*clip, out, options);
            return {};
        } catch (const ExportCancelled&) {
            return QStringLiteral("cancelled");
        } catch (const std::exception& e) {
            return QString::fromStdString(e.what());
        }
    });
    auto* watcher = new QFutureWatcher<QString>(this);
    connect(watcher, &QFutureWatcher<QString>::finished, this, [this, watcher, path, cancelled] {
        watcher->deleteLater();
        const QString error = m_future.result();
        m_running = false;
        const bool wasCancelled = cancelled->load() && error == QLatin1String("cancelled");
        emit finished(path, wasCancelled ? QString() : error, wasCancelled);
    });
    watcher->setFuture(m_future);
    return true;
}

void BvhExporter::cancel()
{
    if (m_cancel)
        m_cancel->store(true);
}

void BvhExporter::wait()
{
    if (m_future.isValid())
        m_future.waitForFinished();
}

// ---------------------------------------------------------------------------------------------

BvhExportMenu::BvhExportMenu(
    QMainWindow* window, QMenu* file, std::function<BvhExportSource()> source)
    : QObject(window), m_window(window), m_source(std::move(source))
{
    QMenu* menu = file->addMenu(tr("E&xport"));
    menu->setObjectName("exportBvhMenu");
    m_clipAction = menu->addAction(tr("Clip as &BVH…"), this, [this] { showDialog(false); });
    m_clipAction->setObjectName("actionExportClipBvh");
    m_clipAction->setToolTip(tr("Write the clip, or a range of its frames, as BVH"));
    m_keyframesAction
        = menu->addAction(tr("Keyposes as &Keyframes…"), this, [this] { showDialog(true); });
    m_keyframesAction->setObjectName("actionExportKeyframes");
    m_keyframesAction->setToolTip(tr("Write the clip rebuilt from its keyposes alone as BVH: a "
                                     "blocking pass for Blender, Maya or MotionBuilder"));
    connect(menu, &QMenu::aboutToShow, this, &BvhExportMenu::updateEnabled);

    m_exporter = new BvhExporter(this);
    m_progress = new QProgressBar;
    m_progress->setObjectName("bvhExportProgress");
    m_progress->setMaximumWidth(160);
    m_progress->setFormat(tr("BVH %p%"));
    m_progress->hide();
    m_cancel = new QToolButton;
    m_cancel->setObjectName("cancelBvhExport");
    m_cancel->setText(tr("Cancel BVH Export"));
    m_cancel->hide();
    connect(m_cancel, &QToolButton::clicked, m_exporter, &BvhExporter::cancel);
    window->statusBar()->addPermanentWidget(m_progress);
    window->statusBar()->addPermanentWidget(m_cancel);
    connect(m_exporter, &BvhExporter::progress, this, [this](int done, int total) {
        m_progress->setRange(0, total);
        m_progress->setValue(done);
    });
    connect(m_exporter, &BvhExporter::finished, this,
        [this](const QString& path, const QString& error, bool cancelled) {
            m_progress->hide();
            m_cancel->hide();
            updateEnabled();
            const QString name = QDir::toNativeSeparators(path);
            if (cancelled) {
                m_window->statusBar()->showMessage(tr("BVH export cancelled: nothing written"), 6000);
            } else if (error.isEmpty()) {
                m_window->statusBar()->showMessage(tr("Exported %1").arg(name), 6000);
            } else {
                m_window->statusBar()->showMessage(tr("BVH export failed: %1").arg(error));
                // Not modal: the window stays usable; the message says what was not written.
                if (!m_notice) {
                    m_notice = new QMessageBox(QMessageBox::Warning, tr("Export failed"), {},
                        QMessageBox::Ok, m_window);
                    m_notice->setObjectName("bvhExportNotice");
                    m_notice->setModal(false);
                    m_notice->setAttribute(Qt::WA_DeleteOnClose);
                }
                m_notice->setText(tr("%1 was not written.").arg(name));
                m_notice->setInformativeText(error);
                m_notice->show();
            }
        });
    updateEnabled();
}

void BvhExportMenu::updateEnabled()
{
    const BvhExportSource s = m_source();
    const bool idle = !m_exporter->isRunning();
    m_clipAction->setEnabled(idle && s.clip && s.clip->motion.frameCount() > 0);
    m_keyframesAction->setEnabled(idle && s.clip && !s.keyposes.empty());
}

bool BvhExportMenu::startExport(const QString& path, const ExportOptions& options, QString* error)
{
    const BvhExportSource s = m_source();
    if (!s.clip) {
        if (error)
            *error = tr("No clip is open");
        return false;
    }
    if (!m_exporter->start(s.clip, path, options)) {
        if (error)
            *error = tr("A BVH export is already running");
        return false;
    }
    m_progress->setRange(0, 0);
    m_progress->show();
    m_cancel->show();
    updateEnabled();
    m_window->statusBar()->showMessage(tr("Exporting %1…").arg(QDir::toNativeSeparators(path)));
    return true;
}

void BvhExportMenu::showDialog(bool keyframes)
{
    const BvhExportSource s = m_source();
    if (!s.clip || m_exporter->isRunning())
        return;
    const int frames = s.clip->motion.frameCount();
    BvhExportRequest initial;
    const QFileInfo in(s.path);
    const QString base = s.path.isEmpty() ? QStringLiteral("clip") : in.completeBaseName();
    const QString dir = s.path.isEmpty() ? QDir::homePath() : in.absolutePath();
    initial.path = dir + "/" + base + (keyframes ? "_keyframes.bvh" : "_export.bvh");
    initial.first = 0;
    initial.last = frames - 1;
    initial.keyframes = keyframes;
    initial.hold = m_hold;
    BvhExportDialog dialog(initial, frames, int(s.keyposes.size()), s.path, m_window);
    if (dialog.exec() != QDialog::Accepted)
        return;
    const BvhExportRequest r = dialog.request();
    ExportOptions options;
    options.first = r.first;
    options.last = r.last;
    if (keyframes) {
        m_hold = r.hold;
        options.motion = r.hold ? ExportMotion::Hold : ExportMotion::Keyframes;
        options.keyposes = s.keyposes;
    }
    QString error;
    if (!startExport(r.path, options, &error))
        m_window->statusBar()->showMessage(tr("BVH export: %1").arg(error), 6000);
}

} // namespace keypose::ui
