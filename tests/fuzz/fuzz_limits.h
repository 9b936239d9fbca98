// Limits for the fuzz harnesses: the defaults allow 2e9 values (8 GB of floats), above
// libFuzzer's -rss_limit_mb; an AMC has no declared count so a few bytes per frame line can
// each add a full row. 20 M values (80 MB) keeps every input under the RSS limit.
#pragma once

#include "core/formats/limits.h"

namespace keypose::fuzz {

inline ParseLimits limits()
{
    ParseLimits l;
    l.maxValues = 20'000'000;
    return l;
}

} // namespace keypose::fuzz
