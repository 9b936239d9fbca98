// The edited keypose list as JSON and CSV text (File ▸ Export keyposes): one entry per keypose,
// time order, with frame, time, intensity, rank and whether it is automatic or manual.
#pragma once

#include <QString>

namespace keypose::ui {

class KeyposeDocument;

QString keyposeListJson(const KeyposeDocument& document);
QString keyposeListCsv(const KeyposeDocument& document);

}  // namespace keypose::ui
