// The paper's F-measure (§4.4, METHOD.md "Evaluation"): detected keyposes against ground truth.
#pragma once

#include <optional>
#include <utility>
#include <vector>

namespace keypose {

struct FrameSpan {
    double first = 0.0; // inclusive, file frames
    double last = 0.0;
};

struct ScoreOptions {
    std::optional<double> tolerance; // frames; default 1/4 of the mean ground-truth interval
    std::optional<FrameSpan> span; // scored span; default first/last truth widened by tolerance
};

struct Score {
    double precision = 0.0; // correct / detected in span (0 when nothing was detected)
    double recall = 0.0; // correct / truth (0 when there is no truth)
    double f = 0.0; // 2PR / (P + R), 0 when P + R = 0
    int correct = 0;
    int detected = 0; // all detections given
    int detectedInSpan = 0;
    int truth = 0;
    double tolerance = 0.0; // frames
    FrameSpan span;
    std::vector<std::pair<int, int>> pairs; // (detected frame, truth frame), time order
};

// 1/4 of the mean interval between consecutive truth keyposes; AnalysisError with < 2 of them.
double truthTolerance(std::vector<int> truth);

// A detection is correct when |d − t| < tolerance for a truth keypose t no other detection
// took (one-to-one). The matching maximises the correct count, then minimises Σ|d − t|; equal
// matchings go to the earlier detection. Only detections inside the span are counted.
Score scoreKeyposes(
    std::vector<int> detected, std::vector<int> truth, const ScoreOptions& options = {});

} // namespace keypose
