// The library window: a folder of clips as a grid of keypose tiles or a table, with filters, the
// folder tree, indexing in the background (progress, Cancel, Rescan F5, a file watcher), pose
// search results, and the clip view for one clip (Back, previous / next clip in the shown
// order). Edits made in the clip view go to the library database, one transaction each.
#pragma once

#include "core/library/library.h"
#include "ui/library/batch_actions.h"
#include "ui/library/library_filter.h"

#include <QFutureWatcher>
#include <QMainWindow>
#include <QTimer>
#include <atomic>
#include <memory>
#include <mutex>

class QAction;
class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QFileSystemWatcher;
class QLabel;
class QLineEdit;
class QMenu;
class QSpinBox;
class QStackedWidget;
class QTableView;
class QToolButton;
class QTreeView;

class QSlider;

namespace keypose::ui {

class FolderTreeModel;
class IndexProgressWidget;
class LibraryGridView;
class LibraryModel;
class ClipDocument;
class ClipShell;
class ClipView;
class CurationFilterBar;
class HoverPlayer;
class NotesEditor;
class SimilarOptionsBar;
class SimilarView;
class ThumbnailScheduler;

class LibraryWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit LibraryWindow(QWidget* parent = nullptr);
    ~LibraryWindow() override;  // cancels indexing and waits for it

    // Opens `dir` in the background: libraryOpened() (the clips known so far are shown) or
    // openFailed() follows, then indexing starts. `dbDir` overrides where the databases live.
    void openLibrary(const QString& dir, const QString& dbDir = {});
    // A new window (deleted when closed) opening `dir`: for File ▸ Open Folder…, a dropped
    // folder and Recent Libraries of any window.
    static LibraryWindow* openInNewWindow(const QString& dir, const QString& dbDir = {});
    // The libraries opened last, newest first (QSettings "library/recent").
    static QStringList recentLibraries();

    // Tests and benchmarks: no modal message boxes, no automatic indexing after open.
    void setInteractive(bool on);
    void setAutoIndex(bool on) { m_autoIndex = on; }

    library::Library* library() const { return m_lib.get(); }
    QString root() const { return m_root; }
    LibraryModel* model() const { return m_model; }
    LibraryFilterModel* filterModel() const { return m_proxy; }
    LibraryGridView* grid() const { return m_grid; }
    QTableView* table() const { return m_table; }
    SimilarView* similarView() const { return m_similar; }
    SimilarOptionsBar* similarOptions() const { return m_similarOptions; }
    ThumbnailScheduler* thumbnails() const { return m_thumbnails.get(); }
    // The open clip: its document (data, undo, playback, export), the view that draws it and the
    // clip window's chrome around it (ClipShell, shared with the standalone window).
    ClipDocument* clipDocument() const { return m_clipDoc; }
    ClipView* clipView() const { return m_clipView; }
    ClipShell* clipShell() const { return m_clipShell; }
    BatchRunner* batch() const { return m_batch; }
    BatchProgressWidget* batchProgress() const { return m_batchProgress; }
    HoverPlayer* hoverPlayer() const { return m_hoverPlayer; }
    // View ▸ Hover: Step Keyposes / Play Motion (QSettings "library/hoverPlays").
    void setHoverPlays(bool plays);
    NotesEditor* notes() const { return m_notes; } // null until Clip ▸ Notes… first opens it
    // Whether an opened clip takes the library's cached analysis (default) or is analysed again
    // (bench/: the figure before issue 15).
    void setReadsCachedAnalysis(bool on) { m_readsCachedAnalysis = on; }
    IndexProgressWidget* indexProgress() const { return m_progress; }
    QSlider* tileSizeSlider() const { return m_tileSlider; }
    bool isIndexing() const { return m_indexing.isRunning(); }
    bool isShowingClip() const;
    qint64 currentClip() const { return m_currentClip; }
    QString lastMessage() const { return m_lastMessage; }

    void setFilter(const LibraryFilter& filter);  // the filter widgets follow
    CurationFilterBar* curationFilters() const { return m_curationBar; }
    // The clips curating acts on: the selected ones, else the current one (proxy order).
    std::vector<qint64> selectedClips() const;
    void setGridMode(bool grid);
    bool isGridMode() const;

public slots:
    void openClip(qint64 clip, int frame = -1);  // in the clip view, with its edits
    void showLibrary();                          // Back: the library at the same place
    void nextClip();
    void previousClip();
    void rescan();
    void cancelIndexing();
    // The results page with the options of its bar and the filters (issue 17); a change of
    // either re-runs the last search (rerunSimilar).
    void findSimilar(qint64 clip, int frame, bool mirror);
    void rerunSimilar();
    void showOpenFolderDialog();
    // Another process (a script, another window) may have changed the library's user data:
    // when Library::userDataStamp() moved, the open clip's edits and ground truth are merged
    // into its document (AnnotationStore::mergeOutside) and the tiles re-read off the UI
    // thread. Runs every second and when the window is activated (issue 14).
    void checkOutsideChanges();
    // Curating (issue 17), stored for `clips` (default: selectedClips()) in one transaction
    // each; the tiles follow at once. Errors go to the status bar.
    void rateClips(int stars, std::vector<qint64> clips = {});
    // Sets `label`, or none when every clip has it already (darktable's toggle).
    void toggleLabel(library::ColourLabel label, std::vector<qint64> clips = {});
    void changeTags(const QStringList& add, const QStringList& remove,
                    std::vector<qint64> clips = {});
    void editTags(std::vector<qint64> clips = {}); // the "Tags…" dialog
    // Batch actions (issue 17) on `clips` (default: selectedClips()), in the background: the
    // status bar shows progress and Cancel, the end a summary (lastMessage() when one failed).
    // False when a batch already runs or there is nothing to do.
    bool startBatch(BatchKind kind, const QString& folder, std::vector<qint64> clips = {});
    void chooseBatchFolder(BatchKind kind, std::vector<qint64> clips = {}); // a folder dialog
    // The clips' paths, one per line, put on the clipboard (and returned).
    QString copyClipPaths(std::vector<qint64> clips = {});
    // The folders holding the clips, opened in the file manager when interactive (returned).
    QList<QUrl> revealClips(std::vector<qint64> clips = {});
    void clearFilters();
    // Selection ▸ Re-analyse with Parameters… (issue 17): the parameters dialog once (the first
    // clip's values), then reanalyseClips with what was changed there.
    void chooseReanalyseParams(std::vector<qint64> clips = {});
    // `changes` (NAME=VALUE) stored for each clip, one transaction per clip, then the indexer
    // re-analyses them in the background (progress, Cancel; tiles update). Returns the clips
    // stored; the others (a bad value, a clip gone) are named in a message.
    int reanalyseClips(const std::vector<std::pair<std::string, std::string>>& changes,
                       std::vector<qint64> clips = {});
    // Clip ▸ Notes… (issue 17): the open clip's note in a window of its own, stored on Save.
    void editNotes();

signals:
    void libraryOpened();
    void openFailed(const QString& message);
    void indexingFinished(const library::IndexSummary& summary);
    void clipOpened(qint64 clip);  // the clip view shows it with the library's edits
    void editsStored(qint64 clip);  // an edit reached the library database
    // Outside changes were merged: `frames` of the open clip changed (may be 0), the tiles
    // re-read (tilesRefreshed follows when they are in).
    void outsideChangesMerged(qint64 clip, int frames);
    void tilesRefreshed();

protected:
    void closeEvent(QCloseEvent* event) override;
    void changeEvent(QEvent* event) override;
    void dragEnterEvent(QDragEnterEvent* event) override;
    void dropEvent(QDropEvent* event) override;

private:
    static constexpr const char* kTileSizeKey = "library/tileSize"; // logical pixels
    struct Opened;
    void buildLibraryPage();
    void buildClipPage();
    void buildMenus();
    void applyOpened(const std::shared_ptr<Opened>& opened);
    void startIndexing();
    void drainIndexing();
    void onIndexingFinished();
    void onClipReady();
    void updateTitle();
    void editClipParams(); // Edit ▸ Parameters on the clip page: the clip's overrides
    void onEditsChanged();
    void onEditsSaved();
    void readFilterWidgets();
    void updateCounts();
    void updateRecentMenu();
    void addRecent(const QString& dir);
    void watchFolders();
    void walk(int steps);
    bool showsCurrentClip() const;
    void showMessage(const QString& title, const QString& text);
    void buildCurating();
    void refreshRows(const std::vector<qint64>& clips);
    void buildBatch();
    void buildNotes();
    void buildHoverMenu(QMenu* view);
    NotesEditor* notesEditor();
    bool leaveNotes(qint64 next); // the notes editor asks before its clip goes; false: stay
    void mergeOutsideNote();
    void onBatchFinished();
    std::vector<library::ClipRow> rowsOf(const std::vector<qint64>& clips) const;
    template <class F> void curate(const std::vector<qint64>& clips, F&& write);

    // Library state.
    QString m_root;
    std::shared_ptr<library::Library> m_lib;       // UI thread and the indexer
    struct SharedLibrary;
    std::shared_ptr<SharedLibrary> m_thumbLib;     // the thumbnail worker's own connection
    bool m_interactive = true;
    bool m_autoIndex = true;
    QString m_lastMessage;
    QFutureWatcher<std::shared_ptr<Opened>> m_opening;

    // Indexing: workers hand progress and finished rows over under m_shared; a timer drains.
    struct Indexed {
        library::IndexSummary summary;
        std::vector<library::ClipRow> clips;  // read on the worker too, after the run
        QString error;
    };
    QFutureWatcher<Indexed> m_indexing;
    QFuture<void> m_searchWarmup; // Library::prepareSearch after opening
    std::atomic<bool> m_cancel {false};
    std::mutex m_sharedMutex;
    library::IndexProgress m_sharedProgress;
    std::vector<library::ClipRow> m_sharedRows;
    QTimer m_drainTimer;
    bool m_rescanPending = false;
    QFileSystemWatcher* m_watcher = nullptr;
    QTimer m_watchTimer;
    // Outside changes (checkOutsideChanges).
    QTimer m_outsideTimer;
    std::uint64_t m_userStamp = 0;
    QFutureWatcher<std::vector<library::ClipRow>> m_outsideRows;

    // The clip view.
    qint64 m_currentClip = -1;
    QString m_currentPath;
    int m_pendingFrame = -1;
    bool m_clipLoaded = false;

    // Models.
    LibraryModel* m_model;
    LibraryFilterModel* m_proxy;
    FolderTreeModel* m_folders = nullptr;
    std::unique_ptr<ThumbnailScheduler> m_thumbnails;

    // Widgets.
    QStackedWidget* m_pages = nullptr;  // library page, clip page
    QStackedWidget* m_views = nullptr;  // grid, table, similar poses
    LibraryGridView* m_grid = nullptr;
    QTableView* m_table = nullptr;
    SimilarView* m_similar = nullptr;
    QLabel* m_similarTitle = nullptr;
    SimilarOptionsBar* m_similarOptions = nullptr;
    struct SimilarQuery {
        qint64 clip = -1;
        int frame = -1;
        bool mirror = false;
    } m_similarQuery;
    void runSimilar();
    QTreeView* m_tree = nullptr;
    QLineEdit* m_text = nullptr;
    QDoubleSpinBox* m_minDuration = nullptr;
    QDoubleSpinBox* m_maxDuration = nullptr;
    QSpinBox* m_minKeyposes = nullptr;
    QSpinBox* m_maxKeyposes = nullptr;
    QComboBox* m_format = nullptr;
    QCheckBox* m_editedOnly = nullptr;
    QCheckBox* m_problemsOnly = nullptr;
    CurationFilterBar* m_curationBar = nullptr;
    QComboBox* m_sortColumn = nullptr;
    QToolButton* m_sortOrder = nullptr;
    QLabel* m_counts = nullptr;
    QLabel* m_emptyNote = nullptr;
    IndexProgressWidget* m_progress = nullptr;
    ClipDocument* m_clipDoc = nullptr;
    ClipView* m_clipView = nullptr;
    ClipShell* m_clipShell = nullptr;
    bool m_readsCachedAnalysis = true;
    QMenu* m_recentMenu = nullptr;
    QAction* m_gridAction = nullptr;
    QAction* m_tableAction = nullptr;
    QAction* m_backAction = nullptr;
    QAction* m_nextAction = nullptr;
    QAction* m_previousAction = nullptr;
    QAction* m_rescanAction = nullptr;
    QAction* m_similarAction = nullptr;
    QSlider* m_tileSlider = nullptr;  // the status bar's tile size (issue 17)
    BatchRunner* m_batch = nullptr;
    BatchProgressWidget* m_batchProgress = nullptr;
    NotesEditor* m_notes = nullptr;
    HoverPlayer* m_hoverPlayer = nullptr;
    QAction* m_hoverPlayAction = nullptr;
};

}  // namespace keypose::ui
