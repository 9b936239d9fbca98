// QtTest counterparts of tests/core/test_support.h: where the real clips are, and how to fail
// (CI=true) or skip (locally) without them.
#pragma once

#include <QDir>
#include <QFileInfo>
#include <QString>
#include <QtTest>

namespace keypose::test {

inline QString mocapDir()
{
    const QByteArray env = qgetenv("KEYPOSE_MOCAP_DIR");
    return env.isEmpty() ? QStringLiteral(KEYPOSE_DEFAULT_MOCAP_DIR) : QString::fromLocal8Bit(env);
}

inline bool inCi() { return qgetenv("CI") == "true"; }

}  // namespace keypose::test

// Declares `var` as the absolute path of a real clip; skips locally and fails under CI=true when
// the data folder is missing.
#define KEYPOSE_QREQUIRE_MOCAP(relative, var)                                                  \
    const QString var = QDir(::keypose::test::mocapDir()).filePath(QStringLiteral(relative));  \
    if (!QFileInfo::exists(var)) {                                                             \
        if (::keypose::test::inCi())                                                           \
            QFAIL(qPrintable(QStringLiteral("missing real clip %1 (CI=true: the data folder "  \
                                            "is required)").arg(var)));                        \
        QSKIP(qPrintable(QStringLiteral("missing real clip %1").arg(var)));                    \
    }
