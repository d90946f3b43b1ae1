// Layout probe (CMakeLists.txt, test Layout.EstimatorCannotIncludeSim): an estimator-side file that
// includes a sim header. Compiled with sinsalign_estimator's flags it must fail: the header is not
// on the estimator's include path.
#include "sinsalign/sim/truth.hpp"
