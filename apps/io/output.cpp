#include "io/output.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "io/errors.hpp"

namespace sinsalign::io {

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& writer) {
    if (path == "-") {
        writer(std::cout);
        std::cout.flush();
        if (!std::cout) throw InputError("standard output: write failed");
        return;
    }
    const std::string tmp = path + ".partial-" + std::to_string(::getpid());
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw InputError(path + ": cannot create file");
        try {
            writer(out);
        } catch (...) {
            out.close();
            std::remove(tmp.c_str());
            throw;
        }
        out.flush();
        if (!out) {
            out.close();
            std::remove(tmp.c_str());
            throw InputError(path + ": write failed");
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::remove(tmp.c_str());
        throw InputError(path + ": cannot write file (" + ec.message() + ")");
    }
}

void check_output_paths(std::initializer_list<const std::string*> paths) {
    for (const std::string* p : paths) {
        if (p->empty() || *p == "-") continue;
        const auto parent = std::filesystem::path(*p).parent_path();
        if (!parent.empty() && !std::filesystem::is_directory(parent))
            throw InputError(*p + ": directory " + parent.string() + " does not exist");
    }
}

void make_directory(const std::string& dir) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !std::filesystem::is_directory(dir))
        throw InputError(dir + ": cannot create directory" + (ec ? " (" + ec.message() + ")" : ""));
}

void plot_with_tool(const std::string& script, const std::string& dir, const std::string& csv_name,
                    const std::function<void(std::ostream&)>& csv, const std::string& json_name,
                    const std::function<void(std::ostream&)>& json) {
    make_directory(dir);
    const std::string csv_path = dir + "/" + csv_name;
    const std::string json_path = dir + "/" + json_name;
    write_file_atomically(csv_path, csv);
    write_file_atomically(json_path, json);
    run_plot_tool(script, "'" + csv_path + "' '" + json_path + "' '" + dir + "'");
}

void run_plot_tool(const std::string& script, const std::string& args) {
    const char* env = std::getenv("SINSALIGN_TOOLS");
    const std::string tools = env != nullptr ? env : SINSALIGN_TOOLS_DIR;
    const std::string cmd = "/usr/bin/python3 '" + tools + "/" + script + "' " + args;
    const int rc = std::system(cmd.c_str());
    if (rc != 0)
        throw InputError("plot tool " + script + " failed (exit status " + std::to_string(rc) +
                         "); it needs /usr/bin/python3 with matplotlib (python3-matplotlib)");
}

}  // namespace sinsalign::io
