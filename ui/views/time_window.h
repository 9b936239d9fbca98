// The clip view's time window (issue 17): the span of clip time every time pane shows, and the
// rules that move it — fit all, zoom about a time, pan, follow the playhead, reveal a frame.
// A plain value type (no Qt), so its rules are tested without a window; TimeAxisGroup holds the
// one instance and hands its range to every pane. Decisions: docs/ui.md, "Time window".
#pragma once

namespace keypose::ui {

struct TimeWindow {
    // Fit all shows the clip with 1 % of its length either side (as the panes always did), so
    // the first and last frames' markers are not cut by the frame; at most half a second (1 %
    // of an hour, 36 s, would leave a zoomed-in window at the start showing nothing).
    static constexpr double kPadFraction = 0.01;
    static constexpr double kMaxPadSeconds = 0.5;
    // The narrowest span: 10 frames, and never under a quarter of a second.
    static constexpr double kMinSpanSeconds = 0.25;
    static constexpr double kMinSpanFrames = 10.0;
    // Following: when the playhead passes kFollowEdge of the span the window pages on, so that
    // the playhead is kFollowLead of the span in from the edge it came from.
    static constexpr double kFollowEdge = 0.95;
    static constexpr double kFollowLead = 0.1;

    double duration = 1.0; // the clip's last frame time; frames run over [0, duration]
    double fps = 120.0;
    double lower = -0.01, upper = 1.01;
    bool follow = true; // the window follows the playhead while playing

    // A new clip: its length and frame rate; the window fits all and follows.
    void setClip(double seconds, double framesPerSecond);
    double pad() const;
    double fullLower() const { return -pad(); }
    double fullUpper() const { return duration + pad(); }
    double span() const { return upper - lower; }
    double minSpan() const;
    double maxSpan() const { return fullUpper() - fullLower(); }
    bool showsAll() const; // the whole padded clip, to rounding
    bool contains(double t) const { return t >= lower && t <= upper; }

    void fitAll();
    // Any span, clamped: at least minSpan, at most the whole clip, and inside it (a span that
    // runs past an end is moved back, its size kept).
    void set(double from, double to);
    // Zoom by `factor` (> 1 in) about time `t`: t stays where it was in the window (its
    // fraction of the span), unless clamping at an end moves the window.
    void zoomAbout(double t, double factor);
    // Moves the window by `seconds` (clamped at the ends). A pan by hand turns follow off.
    void panBy(double seconds);
    // Centres the window on `t`, its span kept (clamped at the ends).
    void centreOn(double t);
    // While playing with follow on: pages when `t` reaches the edge. True when it moved.
    bool keepInside(double t);
    // A jump to `t` outside the window (a seek, a keypose jump): centres on it. True when moved.
    bool reveal(double t);

private:
    void clampInside();
};

} // namespace keypose::ui
