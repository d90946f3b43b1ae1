// Layout probe (CMakeLists.txt, test Layout.CoreIncludesCore): the control of
// Layout.CoreCannotIncludeEstimator. The same flags, a core header: it must compile.
#include "sinsalign/core/ned.hpp"
