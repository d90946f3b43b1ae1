// Layout probe (CMakeLists.txt, test Layout.EstimatorIncludesEstimator): the control of
// Layout.EstimatorCannotIncludeSim. The same flags, an estimator header: it must compile.
#include "sinsalign/estimator/pipeline.hpp"
