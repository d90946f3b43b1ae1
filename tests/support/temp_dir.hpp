// tests/support: a fresh directory per test, removed at the end (one helper for every test file).
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace sinsalign::testing {

/// A fresh directory of the running test, <tmp>/sinsalign_<suite>_<pid>_<test>, removed (with
/// everything in it) when the object goes.
class TempDir {
  public:
    TempDir() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string name = info != nullptr ? std::string(info->test_suite_name()) + "_" +
                                                 std::to_string(::getpid()) + "_" + info->name()
                                           : "none_" + std::to_string(::getpid());
        std::replace(name.begin(), name.end(), '/', '_');  // parameterized tests
        dir_ = std::filesystem::temp_directory_path() / ("sinsalign_" + name);
        std::filesystem::remove_all(dir_);
        std::filesystem::create_directories(dir_);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(dir_, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;

    const std::filesystem::path& path() const { return dir_; }
    const std::filesystem::path& dir() const { return dir_; }
    /// The path of a file in the directory, as text.
    std::string path(const std::string& name) const { return (dir_ / name).string(); }
    std::string operator/(const std::string& name) const { return path(name); }
    /// The names in the directory (hidden ones included), sorted.
    std::vector<std::string> entries() const { return entries_of(dir_); }
    static std::vector<std::string> entries_of(const std::filesystem::path& p) {
        std::vector<std::string> v;
        for (const auto& e : std::filesystem::directory_iterator(p))
            v.push_back(e.path().filename().string());
        std::sort(v.begin(), v.end());
        return v;
    }

  private:
    std::filesystem::path dir_;
};

}  // namespace sinsalign::testing
