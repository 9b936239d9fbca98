#include "ui/library/index_progress.h"

#include <QHBoxLayout>
#include <QLabel>
#include <QLocale>
#include <QProgressBar>
#include <QPushButton>
#include <cmath>

namespace keypose::ui {

ProgressStrip::ProgressStrip(const QString& name, const QString& cancelName, QWidget* parent)
    : QWidget(parent)
    , m_bar(new QProgressBar(this))
    , m_label(new QLabel(this))
    , m_cancel(new QPushButton(tr("Cancel"), this))
{
    setObjectName(name);
    m_cancel->setObjectName(cancelName);
    auto* layout = new QHBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    m_bar->setMaximumWidth(200);
    m_bar->setTextVisible(false);
    m_label->setMinimumWidth(320);
    layout->addWidget(m_label, 1);
    layout->addWidget(m_bar);
    layout->addWidget(m_cancel);
    connect(m_cancel, &QPushButton::clicked, this, &ProgressStrip::cancelRequested);
}

void ProgressStrip::setState(int done, int total, const QString& text)
{
    m_bar->setRange(0, std::max(1, total));
    m_bar->setValue(done);
    m_label->setText(text);
}

QString ProgressStrip::text() const { return m_label->text(); }

IndexProgressWidget::IndexProgressWidget(QWidget* parent)
    : ProgressStrip(QStringLiteral("indexProgress"), QStringLiteral("cancelIndexing"), parent)
{
}

QString IndexProgressWidget::formatTimeLeft(double seconds)
{
    if (!(seconds >= 0) || !std::isfinite(seconds))
        return {};
    const long s = std::lround(seconds);
    if (s >= 3600)
        return QStringLiteral("%1:%2:%3").arg(s / 3600).arg(s / 60 % 60, 2, 10, QLatin1Char('0'))
            .arg(s % 60, 2, 10, QLatin1Char('0'));
    return QStringLiteral("%1:%2").arg(s / 60).arg(s % 60, 2, 10, QLatin1Char('0'));
}

void IndexProgressWidget::setProgress(const library::IndexProgress& p)
{
    const QLocale locale;
    QString text = tr("Indexing %1 / %2").arg(locale.toString(p.done), locale.toString(p.total));
    if (!p.current.empty())
        text += QStringLiteral(" · ") + QString::fromStdString(p.current);
    const QString left = formatTimeLeft(p.secondsLeft);
    if (!left.isEmpty())
        text += tr(" · %1 left").arg(left);
    setState(p.done, p.total, text);
}

}  // namespace keypose::ui
