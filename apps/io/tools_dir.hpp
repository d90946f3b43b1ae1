// Where the plot tools (tools/*.py) are: beside an installed binary, or in the source tree.
#pragma once

#include <string>

namespace sinsalign::io {

/// The directory holding the plot scripts, in this order: $SINSALIGN_TOOLS when set and not
/// empty; the installed tools relative to the running binary (<dir of the binary>/
/// SINSALIGN_TOOLS_FROM_BIN, i.e. <prefix>/bin/../share/sinsalign/tools for `cmake --install`)
/// when that directory exists; otherwise the source tree's tools directory
/// (SINSALIGN_TOOLS_DIR, set at build time).
std::string plot_tools_directory();

}  // namespace sinsalign::io
