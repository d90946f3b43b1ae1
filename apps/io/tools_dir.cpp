#include "io/tools_dir.hpp"

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace sinsalign::io {

namespace {
/// The running binary's directory ("" when /proc/self/exe cannot be read).
std::filesystem::path binary_directory() {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    return ec ? std::filesystem::path() : exe.parent_path();
}
}  // namespace

std::string plot_tools_directory() {
    if (const char* env = std::getenv("SINSALIGN_TOOLS"); env != nullptr && *env != '\0')
        return env;
    const std::filesystem::path bin = binary_directory();
    if (!bin.empty()) {
        std::error_code ec;
        const std::filesystem::path installed = (bin / SINSALIGN_TOOLS_FROM_BIN).lexically_normal();
        if (std::filesystem::is_regular_file(installed / "plot_convergence.py", ec))
            return installed.string();
    }
    return SINSALIGN_TOOLS_DIR;
}

}  // namespace sinsalign::io
