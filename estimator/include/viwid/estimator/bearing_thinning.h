// Thinning of time-correlated bearings (DESIGN §5, §6): one representative
// per AP per keyframe interval, the circular medoid — the sample minimizing
// the summed absolute wrapped distance to the others. Unlike a mean it is one
// of the measurements (with its own timestamp and pose), and unlike a mean it
// ignores a short outlier burst as long as it is a minority of the interval.
#pragma once

#include <vector>

namespace viwid::est {

// Index of the circular medoid of the angles (radians); −1 when empty.
int CircularMedoid(const std::vector<double>& angles);

}  // namespace viwid::est
