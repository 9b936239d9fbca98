// SIGINT / SIGTERM for the library commands: the first asks for a clean stop at the next clip
// (what is done is committed), a second one kills at once (SA_RESETHAND). Exit 128 + signal:
// 130 for SIGINT, 143 for SIGTERM.
#pragma once

#include <atomic>
#include <csignal>

namespace keypose::cli {

inline std::atomic<bool> g_stopRequested { false };
inline std::atomic<int> g_stopSignal { 0 };

inline void onStopSignal(int sig)
{
    g_stopSignal = sig;
    g_stopRequested = true;
}

inline void installStopHandlers()
{
    struct sigaction sa { };
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
}

inline bool stopRequested()
{
    return g_stopRequested.load();
}

inline int stopExitCode()
{
    const int sig = g_stopSignal.load();
    return 128 + (sig ? sig : SIGINT);
}

} // namespace keypose::cli
