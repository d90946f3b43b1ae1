// How the --plot figures look: the file format and the scenario's name for the titles. Passed to
// every tools/plot_*.py as `--format FMT --title NAME` after its positional arguments.
#pragma once

#include <functional>
#include <ostream>
#include <string>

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

/// The extra arguments of a plot tool, each single-quoted like the positional ones of
/// plot_with_tool: " '--format' 'png' '--title' 'seed'" (a quote in the title is dropped).
std::string plot_style_args(const PlotStyle& style);

/// plot_with_tool (output.hpp) with the style's arguments after the positional ones: creates
/// DIR, writes DIR/<csv_name> and DIR/<json_name> atomically and runs
/// tools/<script> CSV JSON DIR --format FMT --title NAME through run_plot_tool.
void plot_with_tool_styled(const std::string& script, const std::string& dir,
                           const std::string& csv_name,
                           const std::function<void(std::ostream&)>& csv,
                           const std::string& json_name,
                           const std::function<void(std::ostream&)>& json,
                           const PlotStyle& style);

}  // namespace sinsalign::io
