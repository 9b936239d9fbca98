// Waiting for a library window to be fully drawn: indexed, and its visible tiles' thumbnails
// delivered (for --screenshot and tests).
#pragma once

#include <functional>

namespace keypose::ui {

class LibraryWindow;

// Calls `done` once, on the UI thread, when `window` has finished indexing and no thumbnail has
// arrived for 1 s (at most 20 s after indexing finished).
void whenLibraryDrawn(LibraryWindow* window, std::function<void()> done);

} // namespace keypose::ui
