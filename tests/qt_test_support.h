// QtTest counterparts of tests/core/test_support.h, for tests/ui and tests/gl: where the real
// clips are, how to fail (CI=true) or skip (locally) without them, and waiting for a 3-D view
// to rest.
#pragma once

#include <QDir>
#include <QFileInfo>
#include <QSignalSpy>
#include <QString>
#include <QtTest>

namespace keypose::test {

inline QString mocapDir()
{
    const QByteArray env = qgetenv("KEYPOSE_MOCAP_DIR");
    return env.isEmpty() ? QStringLiteral(KEYPOSE_DEFAULT_MOCAP_DIR) : QString::fromLocal8Bit(env);
}

inline bool inCi() { return qgetenv("CI") == "true"; }

// `frames` spies on SkeletonView::frameDrawn: returns once no frame came for 300 ms, i.e. the
// view drew its antialiased still frame and rests (at most 20 rounds; slow under sanitizers).
inline void waitUntilViewRests(const QSignalSpy& frames)
{
    for (int round = 0, seen = -1; round < 20 && seen != frames.count(); ++round) {
        seen = frames.count();
        QTest::qWait(300);
    }
}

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
