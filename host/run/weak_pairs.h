#pragma once
// Weak pairs: contents with takes in the neutral style and in others (on Bandai-Namco-1 ten
// contents have takes in normal and the four emotions; on Bandai-Namco-2 every content has all
// seven styles). Aligned in time, a normal take and a styled take of the same content pair each
// normal frame with the frame of the styled take that performs the same moment: the
// WeakPairs objective's targets. The alignment is dynamic time warping over the features:
//   each normal frame i is matched to a frame j(i) of the emotional take, j non-decreasing,
//   advancing by 0, 1 or 2 per normal frame, never by 0 twice in a row; the path minimises the
//   sum of squared feature distances. So timing may stretch between 1/2x and 2x locally: without
//   such a limit every normal frame collapsed onto one emotional frame. When the emotional take
//   is over twice as long, the normal take is matched to its best stretch of it (free start and
//   end); otherwise the path runs from first frame to first frame to last to last.
// Cost: O(n m d) per pair for takes of n and m frames of d features, computed whenever the data
// set is loaded, over all cores: Bandai-Namco-1's 52 pairs take a fraction of a second.
#include <cstdint>
#include <vector>

#include "host/run/training_data.h"

namespace emovae::run {

// For each of the `a_frames` rows of `a`, the row of `b` matched to it (both row-major, `dims`
// values per row).
std::vector<uint32_t> align_clips(const float* a, uint32_t a_frames, const float* b, uint32_t b_frames, uint32_t dims);

// Fills data.aligned from every (neutral clip, styled clip) pair of one content, aligned on
// `threads` threads (0: all cores); the result is the same for any count.
void align_weak_pairs(TrainingData& data, unsigned threads = 0);

}  // namespace emovae::run
