#include "io/plot_style.hpp"

#include <filesystem>

#include "io/output.hpp"

namespace sinsalign::io {

namespace {
std::string quoted(const std::string& s) {
    std::string out(1, '\'');
    for (char c : s)
        if (c != '\'') out += c;
    out += '\'';
    return out;
}
}  // namespace

std::string scenario_title(const std::string& path) {
    if (path.empty() || path == "-") return "";
    return std::filesystem::path(path).stem().string();
}

std::string plot_style_args(const PlotStyle& style) {
    std::string a;
    const auto add = [&a](const std::string& word) {
        a += ' ';
        a += quoted(word);
    };
    add("--format");
    add(style.format.empty() ? std::string("png") : style.format);
    if (!style.title.empty()) {
        add("--title");
        add(style.title);
    }
    return a;
}

void plot_with_tool_styled(const std::string& script, const std::string& dir,
                           const std::string& csv_name,
                           const std::function<void(std::ostream&)>& csv,
                           const std::string& json_name,
                           const std::function<void(std::ostream&)>& json,
                           const PlotStyle& style) {
    make_directory(dir);
    const std::string csv_path = dir + "/" + csv_name;
    const std::string json_path = dir + "/" + json_name;
    write_file_atomically(csv_path, csv);
    write_file_atomically(json_path, json);
    std::string args = quoted(csv_path);
    args += ' ';
    args += quoted(json_path);
    args += ' ';
    args += quoted(dir);
    args += plot_style_args(style);
    run_plot_tool(script, args);
}

}  // namespace sinsalign::io
