#include "io/plot_style.hpp"

#include <filesystem>

#include "io/output.hpp"

namespace sinsalign::io {

std::string scenario_title(const std::string& path) {
    if (path.empty() || path == "-") return "";
    return std::filesystem::path(path).stem().string();
}

std::vector<std::string> plot_style_args(const PlotStyle& style) {
    std::vector<std::string> a = {"--format",
                                  style.format.empty() ? std::string("png") : style.format};
    if (!style.title.empty()) {
        a.push_back("--title");
        a.push_back(style.title);
    }
    return a;
}

void plot_with_tool_styled(OutputTransaction& out, const std::string& script,
                           const std::string& dir, const std::string& csv_name,
                           const std::function<void(std::ostream&)>& csv,
                           const std::string& json_name,
                           const std::function<void(std::ostream&)>& json, const PlotStyle& style) {
    const std::string csv_path = dir + "/" + csv_name;
    const std::string json_path = dir + "/" + json_name;
    out.add_directory(dir);
    out.add(csv_path, csv);
    out.add(json_path, json);
    const std::vector<std::string> options = plot_style_args(style);
    out.after_commit([script, csv_path, json_path, dir, options] {
        run_plot_tool(script, {csv_path, json_path, dir}, options);
    });
}

}  // namespace sinsalign::io
