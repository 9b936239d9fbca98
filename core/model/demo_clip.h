// A procedurally generated walking clip, so the app shows something with no file at hand.
#pragma once

#include "core/model/clip.h"

namespace keypose {

// A CMU MotionBuilder-named skeleton (31 joints) walking for `seconds` at 120 fps.
Clip makeDemoClip(double seconds = 6.0);

}  // namespace keypose
