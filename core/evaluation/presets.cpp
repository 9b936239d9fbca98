#include "core/evaluation/presets.h"

#include <cstdio>
#include <stdexcept>

namespace keypose {
namespace {

constexpr int kCategories = 5;
constexpr const char* kCategory[kCategories]
    = { "walk", "punch", "charleston", "nishimonai", "tsugaru-jinku" };
constexpr const char* kTitle[kCategories]
    = { "Walk", "Punch Sequence", "Charleston", "Nishimonai Bon Odori", "Tsugaru Jinku" };

// Table 4 as read from the seed's text, columns in kCategory's order. The methods' units are
// documented with the methods (docs/method.md).
struct Table4Row {
    const char* method;
    const char* parameter;
    double value[kCategories];
    // A distance on the pose curve in a unit the paper does not state (ours: body heights on
    // the 48-D principal-joint curve): not comparable to ours, so categories that could not be
    // tuned carry the paper's ratio to the walk over to our tuned walk value.
    bool paperUnit;
    const char* reading = ""; // how the seed's text was read, when it is doubtful
};
constexpr const char* kPairs = " read as (max, min): the text's literal order gives min > max";
constexpr Table4Row kTable4[] = {
    { "curve-simplification", "de", { 2.8, 2.0, 2.3, 3.1, 3.4 }, true },
    { "clustering", "dc", { 1.0, 1.2, 0.9, 1.8, 2.8 }, true },
    // The text lists "vCMmin vCMmax vHmin vHmax" as 2.0 0.0 0.5 0.0 (walk) …: every pair read
    // literally is an empty interval, so they read as upper bound first (docs/method.md, CM-EE).
    { "cm-ee", "vCMmin", { 0.0, 0.0, 0.05, 0.05, 0.0 }, false, kPairs },
    { "cm-ee", "vCMmax", { 2.0, 0.5, 0.5, 0.3, 0.5 }, false, kPairs },
    { "cm-ee", "vHmin", { 0.0, 0.0, 0.0, 0.2, 0.0 }, false, kPairs },
    { "cm-ee", "vHmax", { 0.5, 1.3, 1.5, 0.4, 1.6 }, false, kPairs },
    { "cm-ee", "dF", { 0.05, 0.1, 0.1, 0.1, 0.1 }, false },
    { "cm-ee", "fc", { 10, 10, 10, 6, 5 }, false },
    { "cm-ee", "tmin", { 0.2, 0.1, 0.08, 0.3, 0.2 }, false },
    { "mutual-information", "Imax", { 0.885, 0.93, 0.89, 0.82, 0.86 }, false },
    { "mutual-information", "tmin", { 0.1, 0.1, 0.1, 0.3, 0.3 }, false },
};

// Values tuned against our ground truth by script/sweep-presets (docs/method.md, "Presets"):
// the categories with truth here (walk, punch). Each replaces its Table 4 value; the values the
// sweep did not change are Table 4's. Tuned on the same truth they are then scored on.
constexpr bool kTunedCategory[kCategories] = { true, true, false, false, false };
struct Tuned {
    const char* category;
    const char* method;
    const char* parameter;
    double value;
    const char* source;
};
constexpr Tuned kTuned[] = {
    { "walk", "curve-simplification", "de", 0.5, "sweep on 12 walk clips, mean F 0.963" },
    // I_max ≥ 1 keeps every minimum (the measure is ≤ 1): the sweep's 1.195 written as 1.
    { "walk", "clustering", "dc", 0.3866, "sweep on 12 walk clips, mean F 0.814" },
    { "walk", "mutual-information", "Imax", 1.0, "sweep on 12 walk clips, mean F 0.988" },
    { "walk", "mutual-information", "tmin", 0.4, "sweep on 12 walk clips, mean F 0.988" },
    { "walk", "cm-ee", "fc", 3.0, "sweep on 12 walk clips, mean F 0.994" },
    { "walk", "cm-ee", "tmin", 0.36, "sweep on 12 walk clips, mean F 0.994" },
    { "punch", "curve-simplification", "de", 0.2947, "sweep on 2 punch clips, mean F 0.681" },
    { "punch", "clustering", "dc", 0.243, "sweep on 2 punch clips, mean F 0.638" },
    { "punch", "mutual-information", "Imax", 0.6696, "sweep on 2 punch clips, mean F 0.770" },
    { "punch", "mutual-information", "tmin", 0.2, "sweep on 2 punch clips, mean F 0.770" },
    { "punch", "cm-ee", "fc", 15.0, "sweep on 2 punch clips, mean F 0.798" },
    { "punch", "cm-ee", "tmin", 0.15, "sweep on 2 punch clips, mean F 0.798" },
    { "punch", "cm-ee", "vCMmin", 0.05, "sweep on 2 punch clips, mean F 0.798" },
    { "punch", "cm-ee", "vHmax", 0.975, "sweep on 2 punch clips, mean F 0.798" },
    { "punch", "cm-ee", "vHmin", 0.1, "sweep on 2 punch clips, mean F 0.798" },
};

const Tuned* tuned(const char* category, const char* method, const char* parameter)
{
    for (const Tuned& t : kTuned)
        if (std::string_view(t.category) == category && std::string_view(t.method) == method
            && std::string_view(t.parameter) == parameter)
            return &t;
    return nullptr;
}

std::string number(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

PresetValue valueFor(int c, const Table4Row& row)
{
    const std::string table = "Table 4 (" + number(row.value[c]) + row.reading + ")";
    if (const Tuned* t = tuned(kCategory[c], row.method, row.parameter))
        return { row.parameter, t->value,
            std::string(t->source) + " (script/sweep-presets from " + table + ")" };
    if (kTunedCategory[c]) // a value the sweep left as it was
        return { row.parameter, row.value[c],
            table + "; kept by the sweep on this category's ground truth (script/sweep-presets)" };
    if (row.paperUnit) {
        // Carry the paper's category-to-walk ratio over to our tuned walk value.
        if (const Tuned* walk = tuned("walk", row.method, row.parameter); walk && row.value[0] > 0)
            return { row.parameter, row.value[c] * walk->value / row.value[0],
                table + " × " + number(walk->value) + "/" + number(row.value[0])
                    + " (the walk's tuned value over Table 4's: our unit differs); not tuned: "
                      "no ground truth for this category here" };
        return { row.parameter, row.value[c],
            table + ", in the paper's unit (ours differs); not tuned" };
    }
    return { row.parameter, row.value[c],
        table + "; not tuned: no ground truth for this category here" };
}

// Methods whose parameters are fixed constants, the same for every category like the paper's own
// method: the directional variant (docs/method.md) must stay free of per-category tuning.
constexpr const char* kFixed[] = { "adaptive-directional" };

bool known(std::string_view method)
{
    for (const KeyposeMethod& m : keyposeMethods())
        if (m.name == method)
            return true;
    return false;
}

std::vector<Preset> makePresets()
{
    std::vector<Preset> out;
    for (int c = 0; c < kCategories; ++c) {
        Preset p { kCategory[c], kTitle[c], {} };
        for (const Table4Row& row : kTable4) {
            if (!known(row.method))
                continue; // a method this build lacks; test_presets checks none goes missing
            if (p.methods.empty() || p.methods.back().method != row.method)
                p.methods.push_back({ row.method, {} });
            p.methods.back().values.push_back(valueFor(c, row));
        }
        for (const char* name : kFixed) {
            if (!known(name))
                continue;
            MethodPreset fixed { name, {} };
            for (const MethodParameter& param : keyposeMethod(name).parameters)
                fixed.values.push_back({ param.name, param.value,
                    "fixed: the method's constant, the same for every category (not tuned)" });
            p.methods.push_back(std::move(fixed));
        }
        out.push_back(std::move(p));
    }
    return out;
}

const MethodPreset* entry(const Preset& preset, std::string_view method)
{
    for (const MethodPreset& m : preset.methods)
        if (m.method == method)
            return &m;
    return nullptr;
}

} // namespace

const std::vector<Preset>& presets()
{
    static const std::vector<Preset> all = makePresets();
    return all;
}

const Preset& preset(std::string_view category)
{
    std::string known;
    for (const Preset& p : presets()) {
        if (p.category == category)
            return p;
        known += (known.empty() ? "" : ", ") + p.category;
    }
    throw std::invalid_argument(
        "no preset for category '" + std::string(category) + "' (known: " + known + ")");
}

MethodSettings presetSettings(const Preset& preset, std::string_view method)
{
    MethodSettings s;
    if (const MethodPreset* m = entry(preset, method))
        for (const PresetValue& v : m->values)
            s[v.parameter] = v.value;
    return s;
}

MethodSettings presetMethodSettings(
    const KeyposeMethod& method, const Preset* preset, const MethodSettings& overrides)
{
    MethodSettings s = preset ? presetSettings(*preset, method.name) : MethodSettings {};
    for (const auto& [name, value] : overrides)
        s[name] = value;
    return resolveSettings(method, s);
}

std::string presetSource(const Preset& preset, std::string_view method, std::string_view parameter)
{
    if (const MethodPreset* m = entry(preset, method))
        for (const PresetValue& v : m->values)
            if (v.parameter == parameter)
                return v.source;
    return {};
}

const Preset* choosePreset(
    const std::string& option, const std::string& category, std::string* warning)
{
    if (option.empty())
        return nullptr;
    if (option != "auto")
        return &preset(option);
    for (const Preset& p : presets())
        if (p.category == category)
            return &p;
    if (warning)
        *warning = "no preset for category '" + category + "': the methods' defaults";
    return nullptr;
}

} // namespace keypose
