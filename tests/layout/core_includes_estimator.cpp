// Layout probe (CMakeLists.txt, test Layout.CoreCannotIncludeEstimator): a core-side file that
// includes an estimator header. Compiled with sinsalign_core's flags it must fail.
#include "sinsalign/estimator/readings.hpp"
