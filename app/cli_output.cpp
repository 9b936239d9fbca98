#include "app/cli_output.h"

#include "core/keypose/extractor.h"
#include "core/model/error.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

namespace keypose::cli {

nlohmann::json reconstructionJson(const ReconstructionError& e)
{
    auto figure = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
    return { { "mean", figure(e.mean) }, { "max", figure(e.max) },
        { "velocity", figure(e.velocity) } };
}

std::string currentClipError(const std::string& clipPath)
{
    try {
        throw;
    } catch (const ParseError& e) {
        return e.what();
    } catch (const AnalysisError& e) {
        return clipPath + ": error: " + e.what();
    } catch (const std::exception& e) {
        return e.what();
    }
}

int writeJsonOutput(const nlohmann::json& doc, const std::string& path)
{
    std::ofstream file;
    if (path != "-")
        file.open(path, std::ios::binary | std::ios::trunc);
    std::ostream& out = path == "-" ? std::cout : file;
    out << doc.dump(1) << "\n";
    out.flush();
    if (!out) {
        std::fprintf(stderr, "%s: error: cannot write the JSON output\n", path.c_str());
        return 1;
    }
    return 0;
}

} // namespace keypose::cli
