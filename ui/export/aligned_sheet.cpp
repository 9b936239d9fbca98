#include "ui/export/aligned_sheet.h"

#include <QFont>
#include <QFontMetrics>
#include <QPainter>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace keypose::ui {
namespace {

constexpr int kPad = 10, kLabel = 24, kHeader = 30;

QFont nameFont()
{
    QFont f;
    f.setPixelSize(14);
    f.setBold(true);
    return f;
}

} // namespace

AlignedSheetLayout alignedSheetLayout(
    int clips, int columns, const QStringList& names, const ThumbnailOptions& options)
{
    AlignedSheetLayout l;
    QSize cell = options.size.scaled(QSize(256, 256), Qt::KeepAspectRatio).boundedTo(options.size);
    const double area = double(std::max(columns, 1)) * (cell.width() + kPad) * clips
        * (cell.height() + kLabel + kPad);
    if (area > 64e6)
        cell = cell.scaled(QSize(1, 1) * std::max(64, int(cell.width() * std::sqrt(64e6 / area))),
            Qt::KeepAspectRatio);
    l.cell = cell;
    int nameWidth = 0;
    const QFontMetrics fm(nameFont());
    for (const QString& n : names)
        nameWidth = std::max(nameWidth, fm.horizontalAdvance(n));
    l.left = kPad + std::min(nameWidth, 320) + kPad;
    l.top = kHeader + kPad;
    l.columnStep = cell.width() + kPad;
    l.rowStep = cell.height() + kLabel + kPad;
    return l;
}

QImage alignedSheet(ThumbnailRenderer& renderer, const std::vector<const Clip*>& clips,
    const QStringList& names, const Alignment& alignment, const ThumbnailOptions& options)
{
    const int n = int(clips.size());
    const int columns = int(alignment.rows.size());
    if (names.size() != n || int(alignment.maps.size()) != n)
        throw std::invalid_argument("aligned sheet: clips, names and alignment disagree");
    const AlignedSheetLayout l = alignedSheetLayout(n, columns, names, options);
    QImage page(l.left + std::max(columns, 1) * l.columnStep, l.top + n * l.rowStep,
        QImage::Format_RGB32);
    page.fill(QColor(250, 250, 248));
    QPainter p(&page);
    p.setRenderHint(QPainter::Antialiasing);
    p.setRenderHint(QPainter::SmoothPixmapTransform);
    QFont small;
    small.setPixelSize(12);
    // Header: each column's common time (the first clip's time).
    p.setFont(small);
    p.setPen(QColor(90, 94, 102));
    for (int c = 0; c < columns; ++c)
        p.drawText(QRect(l.left + c * l.columnStep, 0, l.cell.width(), kHeader + kPad),
            Qt::AlignCenter, QStringLiteral("%1 s").arg(alignment.rowTimes[size_t(c)], 0, 'f', 2));
    for (int k = 0; k < n; ++k) {
        const QRect nameRect(kPad, l.top + k * l.rowStep, l.left - 2 * kPad, l.cell.height());
        p.setFont(nameFont());
        p.setPen(QColor(40, 44, 52));
        QString name = QFontMetrics(nameFont()).elidedText(names[k], Qt::ElideMiddle, nameRect.width());
        if (alignment.mirrored[size_t(k)])
            name += QStringLiteral("\n(mirrored)");
        p.drawText(nameRect, Qt::AlignVCenter | Qt::AlignLeft, name);
        p.setFont(small);
        for (int c = 0; c < columns; ++c) {
            const QRect r = l.cellRect(k, c);
            const int frame = alignment.rows[size_t(c)][size_t(k)];
            if (frame < 0) {
                // No partner: an empty, dashed cell.
                p.setPen(QPen(QColor(210, 212, 218), 1, Qt::DashLine));
                p.drawRect(r.adjusted(0, 0, -1, -1));
                continue;
            }
            const QImage image = renderer.render(*clips[size_t(k)], frame, options);
            p.fillRect(r, options.background);
            p.drawImage(r, image);
            p.setPen(QColor(200, 202, 208));
            p.drawRect(r.adjusted(0, 0, -1, -1));
            p.setPen(QColor(40, 44, 52));
            p.drawText(QRect(r.left(), r.bottom() + 1, r.width(), kLabel), Qt::AlignCenter,
                QStringLiteral("frame %1 · %2 s")
                    .arg(frame)
                    .arg(frame * clips[size_t(k)]->motion.frameTime, 0, 'f', 2));
        }
    }
    p.end();
    return page;
}

}  // namespace keypose::ui
