// Output files that are either complete or absent: everything is written to a temporary file
// beside the target and renamed over it only when the writer has finished without error.
#pragma once

#include <functional>
#include <initializer_list>
#include <ostream>
#include <string>

namespace sinsalign::io {

/// Writes `path` through `writer`; "-" means standard output. Throws InputError when the file
/// cannot be created or written; no partial file is ever left at `path`.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& writer);

/// Refuses, before any work is done, an output path whose directory does not exist ("" and "-"
/// pass). Throws InputError naming the path.
void check_output_paths(std::initializer_list<const std::string*> paths);

/// Creates a directory (and parents). Throws InputError naming it on failure.
void make_directory(const std::string& dir);

/// The `--plot DIR` of every command: creates DIR, writes DIR/<csv_name> and DIR/<json_name>
/// (atomically) and runs tools/<script> CSV JSON DIR.
void plot_with_tool(const std::string& script, const std::string& dir, const std::string& csv_name,
                    const std::function<void(std::ostream&)>& csv, const std::string& json_name,
                    const std::function<void(std::ostream&)>& json);

/// Runs tools/<script> with /usr/bin/python3 on `args`. Throws InputError with the tool's exit
/// status when it fails (matplotlib missing, say).
void run_plot_tool(const std::string& script, const std::string& args);

}  // namespace sinsalign::io
