# ---- keypose_library_ui (owner: libui) ----
# The library window: models of plain ClipRows, filters, the tile grid and table, the folder tree,
# the thumbnail scheduler (off the UI thread through export/thumbnail_renderer), pose search
# results, and the window that hosts the clip view.
add_library(keypose_library_ui STATIC
  library_model.cpp
  library_filter.cpp
  folder_tree.cpp
  thumbnail_scheduler.cpp
  library_grid.cpp
  index_progress.cpp
  similar_view.cpp
  library_window.cpp
  library_window_library_page.cpp
  library_window_clip_page.cpp
  library_window_indexing.cpp
  library_window_curating.cpp
  demo_banner.cpp
  library_drawn.cpp
  curating.cpp
  batch_actions.cpp
  library_window_batch.cpp
  library_window_notes.cpp
  notes_editor.cpp
  hover_player.cpp
)
target_link_libraries(keypose_library_ui PUBLIC keypose_library keypose_ui keypose_render Qt6::Widgets
  Qt6::Concurrent)
