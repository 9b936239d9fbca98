#include "core/keypose/params.h"

#include "core/formats/limits.h"
#include "core/model/error.h"

#include <charconv>
#include <cmath>
#include <sstream>

namespace keypose {
namespace {

double parseNumber(const std::string& name, const std::string& value)
{
    double v = 0.0;
    const char* end = value.data() + value.size();
    const auto [ptr, ec] = std::from_chars(value.data(), end, v);
    if (ec != std::errc() || ptr != end || !std::isfinite(v))
        throw AnalysisError("parameter " + name + ": expected a number, found '" + value + "'");
    return v;
}

// "auto" = detect (-1), "off" = keep all (0), or a frame count.
int parseTrim(const std::string& name, const std::string& value)
{
    if (value == "auto")
        return -1;
    if (value == "off" || value == "none")
        return 0;
    const double v = parseNumber(name, value);
    if (v < 0 || v != std::floor(v) || v > 1e9)
        throw AnalysisError("parameter " + name + ": expected auto, off or a frame count, found '" +
                            value + "'");
    return static_cast<int>(v);
}

bool parseBool(const std::string& name, const std::string& value)
{
    if (value == "1" || value == "true" || value == "on" || value == "yes")
        return true;
    if (value == "0" || value == "false" || value == "off" || value == "no")
        return false;
    throw AnalysisError("parameter " + name + ": expected true or false, found '" + value + "'");
}

std::string number(double v)
{
    std::ostringstream s;
    s.precision(15);
    s << v;
    return s.str();
}

std::string trimText(int v)
{
    return v < 0 ? "auto" : v == 0 ? "off" : std::to_string(v);
}

}  // namespace

void Params::set(const std::string& name, const std::string& value)
{
    if (name == "fc")
        fc = parseNumber(name, value);
    else if (name == "fmax")
        fmax = parseNumber(name, value);
    else if (name == "fmin")
        fmin = parseNumber(name, value);
    else if (name == "rf")
        rf = parseNumber(name, value);
    else if (name == "k")
        k = parseNumber(name, value);
    else if (name == "leadin")
        leadIn = parseTrim(name, value);
    else if (name == "leadout")
        leadOut = parseTrim(name, value);
    else if (name == "height_norm")
        heightNormalise = parseBool(name, value);
    else if (name == "fps")
        fps = parseNumber(name, value);
    else if (name.rfind("map.", 0) == 0 && name.size() > 4)
        roleMap[name.substr(4)] = value;
    else
        throw AnalysisError("unknown parameter '" + name +
                            "' (known: fc fmax fmin rf k leadin leadout height_norm fps map.ROLE)");
    validate();
}

void Params::validate() const
{
    auto require = [](bool ok, const std::string& what) {
        if (!ok)
            throw AnalysisError("parameter " + what);
    };
    require(fc > 0, "fc must be > 0 Hz");
    require(fmax > 0, "fmax must be > 0 Hz");
    require(fmin > 0, "fmin must be > 0 Hz");
    require(fmin <= fmax, "fmin must not exceed fmax");
    require(rf > 0 && rf < 1, "rf must lie in (0, 1)");
    require(std::log(fmin / fmax) / std::log(rf) < 10000, "rf too close to 1 (over 10,000 scales)");
    require(k > 0, "k must be > 0");
    require(fps == 0 || (fps >= 1.0 / kMaxFrameTime && fps <= 1.0 / kMinFrameTime),
            "fps must be 0 (the clip's own) or a rate from 0.1 to 10,000");
}

std::vector<std::pair<std::string, std::string>> Params::list() const
{
    return {{"fc", number(fc)},
            {"fmax", number(fmax)},
            {"fmin", number(fmin)},
            {"rf", number(rf)},
            {"k", number(k)},
            {"leadin", trimText(leadIn)},
            {"leadout", trimText(leadOut)},
            {"height_norm", heightNormalise ? "true" : "false"},
            {"fps", fps > 0 ? number(fps) : "clip"}};
}

}  // namespace keypose
