// Library rows for the library window's tests, made from the real clips without the library
// index: each clip read and analysed directly (loadClip + analyze), so a test can check what
// the models show against the clips themselves. Bad files (made at test time) carry the
// reader's own error text.
#pragma once

#include "core/formats/clip_loader.h"
#include "core/keypose/extractor.h"
#include "core/library/library.h"

#include <QDir>
#include <QDirIterator>
#include <QString>
#include <vector>

namespace keypose::test {

// Every .bvh and .amc under `root`, as relative paths in sorted order.
inline QStringList clipsOnDisk(const QString& root)
{
    QStringList files;
    QDirIterator it(root, {QStringLiteral("*.bvh"), QStringLiteral("*.amc")}, QDir::Files,
                    QDirIterator::Subdirectories);
    while (it.hasNext())
        files << QDir(root).relativeFilePath(it.next());
    files.sort();
    return files;
}

// Every .bvh and .amc under `root` (sorted by relative path), ids 1, 2, …
inline std::vector<library::ClipRow> rowsFromFolder(const QString& root, bool analyse = true)
{
    const QStringList files = clipsOnDisk(root);
    std::vector<library::ClipRow> rows;
    for (const QString& rel : files) {
        library::ClipRow r;
        r.id = std::int64_t(rows.size()) + 1;
        r.relPath = rel.toStdString();
        r.format = rel.endsWith(QLatin1String(".amc")) ? "asf-amc" : "bvh";
        r.size = QFileInfo(QDir(root).filePath(rel)).size();
        try {
            const Clip clip = loadClip(QDir(root).filePath(rel).toStdString());
            r.frames = clip.motion.frameCount();
            r.fps = clip.motion.fps();
            r.duration = clip.motion.duration();
            r.joints = clip.skeleton.jointCount();
            if (analyse) {
                r.keyposes = analyze(clip).keyposes;
                r.automaticKeyposes = int(r.keyposes.size());
                r.analysed = true;
            }
        } catch (const std::exception& e) {
            r.problem = e.what();
        }
        rows.push_back(std::move(r));
    }
    return rows;
}

}  // namespace keypose::test
