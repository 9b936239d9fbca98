#include "ui/library/library_drawn.h"

#include "ui/library/library_window.h"
#include "ui/library/thumbnail_scheduler.h"

#include <QTimer>
#include <memory>

namespace keypose::ui {

void whenLibraryDrawn(LibraryWindow* window, std::function<void()> done)
{
    auto quiet = new QTimer(window);
    quiet->setSingleShot(true);
    quiet->setInterval(1000);
    auto cap = new QTimer(window);
    cap->setSingleShot(true);
    cap->setInterval(20000);
    auto fired = std::make_shared<bool>(false);
    auto finish = [quiet, cap, fired, done] {
        if (*fired)
            return;
        *fired = true;
        quiet->stop();
        cap->stop();
        done();
    };
    QObject::connect(quiet, &QTimer::timeout, window, finish);
    QObject::connect(cap, &QTimer::timeout, window, finish);
    QObject::connect(window, &LibraryWindow::indexingFinished, window, [quiet, cap, fired] {
        if (*fired)
            return;
        quiet->start();
        cap->start();
    });
    // Every thumbnail that lands (and the queue running empty) restarts the quiet period.
    auto restart = [quiet] {
        if (quiet->isActive())
            quiet->start();
    };
    QObject::connect(window->thumbnails(), &ThumbnailScheduler::ready, window, restart);
    QObject::connect(window->thumbnails(), &ThumbnailScheduler::idle, window, restart);
}

} // namespace keypose::ui
