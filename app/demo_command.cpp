#include "app/demo_command.h"

#include "core/demo/demo_library.h"

#include <chrono>
#include <cstdio>
#include <exception>

namespace keypose::cli {

int runDemoLibrary(const std::string& dir, bool onlyIfStale)
{
    try {
        const auto start = std::chrono::steady_clock::now();
        if (onlyIfStale && demo::isCurrentDemoLibrary(dir)) {
            std::printf("%s: the demo library is current (generator version %d)\n", dir.c_str(),
                demo::kGeneratorVersion);
            return 0;
        }
        const int clips = demo::writeDemoLibrary(dir);
        const double ms
            = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                  .count();
        std::printf("wrote %d demo clips with their ground truth to %s (%.0f ms)\n", clips,
            dir.c_str(), ms);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "keypose-cli: error: %s\n", e.what());
        return 1;
    }
}

} // namespace keypose::cli
