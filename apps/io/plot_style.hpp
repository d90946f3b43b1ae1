// How the --plot figures look: the file format and the scenario's name for the titles. Passed to
// every tools/plot_*.py as `--format FMT --title NAME` after its positional arguments.
#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "io/output.hpp"

namespace sinsalign::io {

struct PlotStyle {
    std::string format = "png";  ///< png (300 dpi), pdf or svg
    std::string title;           ///< the scenario's name, shown in every title ("" = none)
};

/// The formats --plot-format accepts.
inline const char* const kPlotFormats[] = {"png", "pdf", "svg"};

/// The scenario's name for the titles: the file name without directory and extension
/// ("scenarios/seed.toml" -> "seed"; "-" or "" -> "").
std::string scenario_title(const std::string& path);

/// The options a plot script takes after its positional arguments: --format FMT [--title NAME]
/// (an argument vector: the tool is started without a shell).
std::vector<std::string> plot_style_args(const PlotStyle& style);

/// plot_with_tool (output.hpp) with the style's options: DIR, DIR/<csv_name> and DIR/<json_name>
/// join the transaction `out`; after out.commit() it runs tools/<script> CSV JSON DIR --format
/// FMT --title NAME through run_plot_tool.
void plot_with_tool_styled(OutputTransaction& out, const std::string& script,
                           const std::string& dir, const std::string& csv_name,
                           const std::function<void(std::ostream&)>& csv,
                           const std::string& json_name,
                           const std::function<void(std::ostream&)>& json, const PlotStyle& style);

}  // namespace sinsalign::io
