// Per-category settings of the comparison methods, named after the paper's Table 4 (walk, punch,
// charleston, nishimonai, tsugaru-jinku). The paper tuned every earlier method per motion
// category by trial and error; its own method ("adaptive") uses one fixed setting. Every value
// says where it came from: read from Table 4, tuned by a sweep against our ground truth
// (script/sweep-presets), or carried over (docs/method.md, "Presets").
#pragma once

#include "core/evaluation/methods.h"

#include <string>
#include <string_view>
#include <vector>

namespace keypose {

struct PresetValue {
    std::string parameter; // a parameter name of the method ("de", "tmin", …)
    double value = 0;
    std::string source; // "Table 4", "sweep on 12 walks, mean F 0.963", …
};

struct MethodPreset {
    std::string method; // a name of keyposeMethods()
    std::vector<PresetValue> values;
};

struct Preset {
    std::string category; // "walk", "punch", "charleston", "nishimonai", "tsugaru-jinku"
    std::string title; // Table 4's column: "Walk", "Punch Sequence", …
    std::vector<MethodPreset> methods; // methods without parameters have no entry
};

// Every preset, in Table 4's column order.
const std::vector<Preset>& presets();
// Throws std::invalid_argument naming the known categories.
const Preset& preset(std::string_view category);
// The preset's values for `method` as overrides for resolveSettings(); empty when the preset has
// no entry for it (a method without parameters, or one the preset does not know: its defaults).
MethodSettings presetSettings(const Preset& preset, std::string_view method);
// What `method` runs with: its defaults, then `preset`'s values (none when null), then
// `overrides` (e.g. --set). Unknown parameter names throw std::invalid_argument.
MethodSettings presetMethodSettings(
    const KeyposeMethod& method, const Preset* preset, const MethodSettings& overrides = {});
// Where presetSettings()'s value of `parameter` came from; "" when the preset does not set it.
std::string presetSource(const Preset& preset, std::string_view method, std::string_view parameter);

// The preset `option` names for a clip of `category` (`keypose-cli eval` and `compare
// --preset`): null for "", the category's preset for "auto" (null, with `warning` set, when the
// category has none), else presets()'s `option` (std::invalid_argument when unknown).
const Preset* choosePreset(
    const std::string& option, const std::string& category, std::string* warning = nullptr);

} // namespace keypose
