// The --plot-format option of every command that has --plot.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "io/plot_style.hpp"

namespace sinsalign::cli {

inline void add_plot_format_option(CLI::App* sub, io::PlotStyle& style) {
    sub->add_option("--plot-format", style.format,
                    "file format of the --plot figures: png (300 dpi, default), pdf or svg")
        ->check(CLI::IsMember({"png", "pdf", "svg"}))
        ->capture_default_str();
}

}  // namespace sinsalign::cli
