// The result of analysing one clip: every intermediate quantity of the method, for inspection.
#pragma once

#include "core/keypose/params.h"
#include "core/kinematics/joint_roles.h"
#include "core/model/error.h"

#include <Eigen/Core>
#include <string>
#include <vector>

namespace keypose {

// Frame convention: all frames are 0-based rows of the clip's motion (file numbering); speed
// sample V[n] is the speed between used frames n and n+1 and is reported as frame
// firstFrame + n (METHOD.md step 10).

struct ChainLink {
    int scale = 0;     // 1-based scale index (1 = fmax)
    double hz = 0.0;
    int frame = 0;     // file frame of the minimum at this scale
    double u = 0.0;    // speed descent |F[V,f] − F[V,f/2]| there (Eq. 4)
};

struct Candidate {
    int frame = 0;             // file frame
    double intensity = 0.0;    // U = Σ u over the chain (paper §3.2)
    int rank = 0;              // 1 = highest intensity; ties by earlier frame
    int cluster = 0;
    bool keypose = false;      // selected by the automatic method
    std::vector<ChainLink> chain;  // one link per scale the chain reaches, in scale order
};

struct ScaleLevel {
    double hz = 0.0;
    std::vector<int> minima;     // file frames of the minima of F[V, hz]
    std::vector<double> u;       // speed descent at each minimum
    std::vector<int> candidate;  // index into Analysis::candidates owning each minimum, or -1
    // Samples from either end over which the trend is distorted by the boundary (≈ 0.9/f s).
    // Minima there are kept, as in the paper; the GUI shades the zone (docs/method.md).
    int edgeZone = 0;
};

struct Clustering {
    std::vector<double> fusionLevels;  // α, ascending
    double threshold = 0.0;            // Mojena bound, NaN if undefined
    int count = 0;                     // number of clusters
    int stopStage = 0;
    int deletedCluster = -1;           // the cluster holding the lowest intensity; -1 if none
    std::vector<int> sizes;
    std::vector<double> means;
    std::string note;
};

struct Timings {  // milliseconds
    double load = 0, kinematics = 0, filter = 0, matching = 0, clustering = 0, total = 0;
};

struct Analysis {
    std::string clip;            // file name
    double fps = 0.0;
    int frames = 0;              // frames in the file
    int firstFrame = 0;          // first used frame (after an excluded lead-in)
    int lastFrame = 0;           // last used frame (before an excluded lead-out)
    int leadIn = 0;              // frames excluded at the start (inserted rest pose)
    int leadOut = 0;             // frames excluded at the end
    std::string frameConvention;
    RoleMap roles;
    std::vector<std::string> roleJoints;  // joint name per role, for output
    double bodyHeight = 0.0;     // file units
    Params params;

    Eigen::VectorXd speed;               // V, body heights / s; V[n] ↔ frame firstFrame + n
    std::vector<ScaleLevel> scales;      // one per f_i
    std::vector<Candidate> candidates;   // in time order
    Clustering clustering;
    std::vector<int> keyposes;           // automatic keyposes, file frames, time order
    Warnings warnings;
    Timings timings;

    double timeOf(int frame) const { return frame / fps; }
    // F[V, hz] on demand (the bank's curves are not stored): same length as `speed`.
    Eigen::VectorXd filteredSpeed(double hz) const;
    // Candidates' indices by descending intensity (rank order).
    std::vector<int> ranking() const;
};

}  // namespace keypose
