// Qt's floor for a GL view in a 1600x1000 window: frames per second of a surface that only
// clears, as a QOpenGLWidget (composed into the whole window every frame) and as a
// QOpenGLWindow in a window container (presents itself). Why the 3-D view defaults to the
// second (docs/rendering.md). Not a timed test; prints the figures.
//   xvfb-run -a -s "-screen 0 1600x1000x24" build/bench/keypose_bench_surface
#include "ui/render/gl_format.h"

#include <QApplication>
#include <QElapsedTimer>
#include <QHBoxLayout>
#include <QLabel>
#include <QMainWindow>
#include <QOpenGLFunctions>
#include <QOpenGLWidget>
#include <QOpenGLWindow>
#include <cstdio>

namespace {
int g_painted = 0;

void clearAndCount(QOpenGLFunctions* gl)
{
    gl->glClearColor(0.3f, 0.3f, 0.3f, 1.f);
    gl->glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    ++g_painted;
}

class ClearWidget : public QOpenGLWidget, QOpenGLFunctions {
protected:
    void initializeGL() override { initializeOpenGLFunctions(); }
    void paintGL() override
    {
        clearAndCount(this);
        update();
    }
};

class ClearWindow : public QOpenGLWindow, QOpenGLFunctions {
protected:
    void initializeGL() override { initializeOpenGLFunctions(); }
    void paintGL() override
    {
        clearAndCount(this);
        update();
    }
};

double framesPerSecond(bool nativeWindow)
{
    QMainWindow window;
    auto* central = new QWidget;
    auto* layout = new QHBoxLayout(central);
    layout->addWidget(new QLabel(QStringLiteral("a panel of widgets")), 1);
    if (nativeWindow)
        layout->addWidget(QWidget::createWindowContainer(new ClearWindow), 3);
    else
        layout->addWidget(new ClearWidget, 3);
    window.setCentralWidget(central);
    window.resize(1600, 1000);
    window.show();
    QElapsedTimer clock;
    clock.start();
    while (clock.elapsed() < 1000) // warm up: context, first frames
        QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
    g_painted = 0;
    clock.restart();
    while (clock.elapsed() < 3000)
        QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
    return g_painted / (clock.nsecsElapsed() / 1e9);
}
} // namespace

int main(int argc, char** argv)
{
    keypose::ui::setDefaultSurfaceFormat();
    QApplication app(argc, argv);
    const double widget = framesPerSecond(false);
    const double native = framesPerSecond(true);
    std::printf("a GL surface that only clears, in a 1600x1000 window: QOpenGLWidget %.1f frames/s, "
                "QOpenGLWindow in a container %.1f frames/s\n",
        widget, native);
    return 0;
}
