// The command line's own errors (CLI11) on the same one-line contract as every other error:
// "sinsalign: error: ..." on standard error, exit status 2. --help and --version keep CLI11's
// normal output and exit 0. Header-only, so that sinsalign_io does not depend on CLI11.
#pragma once

#include <CLI/CLI.hpp>
#include <iostream>
#include <string>

#include "io/errors.hpp"

namespace sinsalign::io {

/// What main returns for a CLI::ParseError thrown by app.parse().
inline int exit_for_parse_error(CLI::App& app, const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::string what = e.what();
    for (std::size_t p; (p = what.find('\n')) != std::string::npos;)
        what.replace(p, 1, p + 1 < what.size() ? "; " : "");
    std::cerr << error_line(what) << '\n';
    return 2;
}

}  // namespace sinsalign::io
