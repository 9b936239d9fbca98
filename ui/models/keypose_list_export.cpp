#include "ui/models/keypose_list_export.h"

#include "ui/models/keypose_document.h"

#include <nlohmann/json.hpp>

namespace keypose::ui {

namespace {

struct Entry {
    int frame;
    double time;
    const Candidate* candidate;  // null for a keypose added at a non-candidate frame
    const char* origin;          // "auto": the method chose it; "manual": a person added it
};

std::vector<Entry> entries(const KeyposeDocument& document)
{
    std::vector<Entry> out;
    const Analysis* analysis = document.analysis();
    if (!analysis)
        return out;
    for (int frame : document.keyposes()) {
        const int c = document.candidateAt(frame);
        const Candidate* candidate = c >= 0 ? &analysis->candidates[c] : nullptr;
        const bool automatic = candidate && candidate->keypose;
        out.push_back({frame, analysis->timeOf(frame), candidate, automatic ? "auto" : "manual"});
    }
    return out;
}

}  // namespace

QString keyposeListJson(const KeyposeDocument& document)
{
    nlohmann::json list = nlohmann::json::array();
    for (const Entry& e : entries(document)) {
        nlohmann::json item{{"frame", e.frame}, {"time", e.time}, {"origin", e.origin}};
        item["intensity"] = e.candidate ? nlohmann::json(e.candidate->intensity) : nlohmann::json();
        item["rank"] = e.candidate ? nlohmann::json(e.candidate->rank) : nlohmann::json();
        list.push_back(item);
    }
    nlohmann::json root;
    if (const Analysis* analysis = document.analysis()) {
        root["clip"] = analysis->clip;
        root["fps"] = analysis->fps;
        root["frames"] = analysis->frames;
    }
    root["keyposes"] = list;
    return QString::fromStdString(root.dump(2)) + '\n';
}

QString keyposeListCsv(const KeyposeDocument& document)
{
    QString out = QStringLiteral("frame,time,intensity,rank,origin\n");
    for (const Entry& e : entries(document)) {
        out += QStringLiteral("%1,%2,%3,%4,%5\n")
                   .arg(e.frame)
                   .arg(e.time, 0, 'f', 4)
                   .arg(e.candidate ? QString::number(e.candidate->intensity, 'f', 4) : QString())
                   .arg(e.candidate ? QString::number(e.candidate->rank) : QString())
                   .arg(QLatin1String(e.origin));
    }
    return out;
}

}  // namespace keypose::ui
