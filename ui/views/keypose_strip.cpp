#include "ui/views/keypose_strip.h"

#include "ui/export/thumbnail_renderer.h"

#include <QMouseEvent>
#include <QPainter>
#include <QWheelEvent>
#include <algorithm>
#include <map>

namespace keypose::ui {

namespace {
constexpr int kThumb = 84; // thumbnail side, logical pixels
constexpr int kLabel = 18;
constexpr int kGap = 6;
constexpr int kMargin = 4;
} // namespace

struct KeyposeStrip::Impl {
    const Clip* clip = nullptr;
    std::vector<int> frames;
    std::map<int, QImage> cache; // frame -> rendered thumbnail, kept while the clip stays
    std::unique_ptr<ThumbnailRenderer> renderer;
    bool rendererFailed = false;
    int current = -1; // index into frames of the highlighted keypose
    int scroll = 0; // pixels scrolled to the right

    int contentWidth() const { return kMargin + int(frames.size()) * (kThumb + kGap); }
    QRect cellRect(int i) const
    {
        return QRect(kMargin + i * (kThumb + kGap) - scroll, kMargin, kThumb, kThumb);
    }
};

KeyposeStrip::KeyposeStrip(QWidget* parent)
    : QWidget(parent)
    , m_impl(std::make_unique<Impl>())
{
    setMinimumHeight(kThumb + kLabel + 2 * kMargin);
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
}

KeyposeStrip::~KeyposeStrip() = default;

QSize KeyposeStrip::sizeHint() const
{
    return QSize(600, kThumb + kLabel + 2 * kMargin);
}

bool KeyposeStrip::thumbnailsAvailable() const
{
    return !m_impl->rendererFailed;
}

void KeyposeStrip::setClip(const Clip* clip)
{
    Impl& d = *m_impl;
    if (d.clip != clip)
        d.cache.clear();
    d.clip = clip;
    d.frames.clear();
    d.current = -1;
    d.scroll = 0;
    update();
}

void KeyposeStrip::setKeyposes(const std::vector<int>& frames)
{
    Impl& d = *m_impl;
    d.frames = frames;
    std::sort(d.frames.begin(), d.frames.end());
    d.frames.erase(std::unique(d.frames.begin(), d.frames.end()), d.frames.end());
    if (d.clip && !d.rendererFailed) {
        const qreal dpr = devicePixelRatioF();
        ThumbnailOptions options;
        options.size = QSize(int(kThumb * dpr), int(kThumb * dpr));
        options.background = palette().color(QPalette::Base);
        try {
            for (int f : d.frames) {
                if (d.cache.count(f))
                    continue; // rendered before: only new frames cost a render
                if (!d.renderer)
                    d.renderer = std::make_unique<ThumbnailRenderer>();
                QImage image = d.renderer->render(*d.clip, f, options);
                image.setDevicePixelRatio(dpr);
                d.cache[f] = image;
            }
        } catch (const std::exception& e) {
            qWarning("KeyposeStrip: thumbnails unavailable: %s", e.what());
            d.rendererFailed = true;
            d.renderer.reset();
        }
    }
    d.scroll = std::clamp(d.scroll, 0, std::max(0, d.contentWidth() - width()));
    update();
}

void KeyposeStrip::setCurrentFrame(int frame)
{
    Impl& d = *m_impl;
    int best = -1;
    for (int i = 0; i < int(d.frames.size()); ++i)
        if (d.frames[i] <= frame)
            best = i;
    if (best == d.current)
        return;
    d.current = best;
    if (best >= 0) { // keep the highlighted thumbnail in view
        const QRect r = d.cellRect(best);
        if (r.left() < 0)
            d.scroll += r.left() - kMargin;
        else if (r.right() > width())
            d.scroll += r.right() - width() + kMargin;
        d.scroll = std::clamp(d.scroll, 0, std::max(0, d.contentWidth() - width()));
    }
    update();
}

void KeyposeStrip::paintEvent(QPaintEvent*)
{
    Impl& d = *m_impl;
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    const QPalette pal = palette();
    p.fillRect(rect(), pal.color(QPalette::Window));
    if (d.frames.empty()) {
        p.setPen(pal.color(QPalette::PlaceholderText));
        p.drawText(rect(), Qt::AlignCenter, d.clip ? tr("No keyposes") : tr("No clip"));
        return;
    }
    const QColor highlight = pal.color(QPalette::Highlight);
    for (int i = 0; i < int(d.frames.size()); ++i) {
        const QRect r = d.cellRect(i);
        if (r.right() < 0 || r.left() > width())
            continue;
        const auto it = d.cache.find(d.frames[i]);
        if (it != d.cache.end()) {
            p.drawImage(r, it->second);
        } else {
            // No GL offscreen (or not rendered yet): a labelled placeholder, never a crash.
            p.fillRect(r, pal.color(QPalette::AlternateBase));
            p.setPen(pal.color(QPalette::PlaceholderText));
            p.drawText(r, Qt::AlignCenter | Qt::TextWordWrap,
                d.rendererFailed ? tr("no GL\npreview") : tr("…"));
        }
        const bool current = i == d.current;
        p.setPen(QPen(current ? highlight : pal.color(QPalette::Mid), current ? 3 : 1));
        p.setBrush(Qt::NoBrush);
        p.drawRoundedRect(QRectF(r).adjusted(0.5, 0.5, -0.5, -0.5), 3, 3);
        p.setPen(current ? highlight : pal.color(QPalette::WindowText));
        QFont f = font();
        f.setBold(current);
        p.setFont(f);
        p.drawText(QRect(r.left(), r.bottom() + 1, r.width(), kLabel), Qt::AlignCenter,
            QString::number(d.frames[i]));
    }
}

void KeyposeStrip::mousePressEvent(QMouseEvent* event)
{
    Impl& d = *m_impl;
    const QPoint pos = event->position().toPoint();
    for (int i = 0; i < int(d.frames.size()); ++i) {
        const QRect r = d.cellRect(i).adjusted(0, 0, 0, kLabel);
        if (r.contains(pos)) {
            emit frameClicked(d.frames[i]);
            return;
        }
    }
}

void KeyposeStrip::wheelEvent(QWheelEvent* event)
{
    Impl& d = *m_impl;
    const QPoint delta = event->angleDelta();
    const int step = delta.x() != 0 ? delta.x() : delta.y();
    d.scroll = std::clamp(d.scroll - step / 2, 0, std::max(0, d.contentWidth() - width()));
    update();
    event->accept();
}

} // namespace keypose::ui
