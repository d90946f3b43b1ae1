// tests/support: running the built command (SINSALIGN_CLI) from a test, one helper for every test
// file: through the shell (run_cli, for argument text with quotes and redirections) or with an
// argument vector and no shell (Cli, for exact arguments, extra environment, signals).
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "temp_dir.hpp"

extern char** environ;

namespace sinsalign::testing {

/// The whole content of a file ("" when it cannot be read).
inline std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// The command under test: $SINSALIGN_TEST_CLI (to try another build of it) or the one built
/// with the tests.
inline std::string cli_path() {
    const char* env = std::getenv("SINSALIGN_TEST_CLI");
    return env != nullptr && *env != '\0' ? env : SINSALIGN_CLI;
}

/// What one run of the command did.
struct CliRun {
    int status = -1;  ///< exit status, or 128 + signal
    std::string out, err;
    double seconds = 0.0;
};

/// The exit status of a wait()ed child: its exit code, or 128 + the signal that ended it.
inline int exit_status_of(int wait_status) {
    if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
    if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
    return -1;
}

/// Runs `<cli> args` through /bin/sh (args is shell text: quote the paths), its standard output
/// and error captured in files of `tmp` (removed afterwards).
inline CliRun run_cli(const std::string& args, const TempDir& tmp) {
    const std::string out = tmp.path(".cli_stdout"), err = tmp.path(".cli_stderr");
    const std::string cmd = "'" + cli_path() + "' " + args + " >'" + out + "' 2>'" + err + "'";
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = std::system(cmd.c_str());
    CliRun r;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.status = rc == -1 ? -1 : exit_status_of(rc);
    r.out = read_text(out);
    r.err = read_text(err);
    std::error_code ec;
    std::filesystem::remove(out, ec);
    std::filesystem::remove(err, ec);
    return r;
}

/// Runs the command with an argument vector (no shell) and extra environment words
/// ("NAME=value"), standard output and error to files of the directory given.
class Cli {
  public:
    explicit Cli(const TempDir& dir) : out_(dir / ".stdout"), err_(dir / ".stderr") {}

    pid_t start(const std::vector<std::string>& args, const std::vector<std::string>& env = {}) {
        std::vector<std::string> words = {cli_path()};
        words.insert(words.end(), args.begin(), args.end());
        std::vector<char*> argv;
        for (auto& w : words) argv.push_back(w.data());
        argv.push_back(nullptr);
        std::vector<std::string> env_words;
        for (char** e = environ; *e != nullptr; ++e) env_words.emplace_back(*e);
        env_words.insert(env_words.end(), env.begin(), env.end());
        std::vector<char*> envp;
        for (auto& w : env_words) envp.push_back(w.data());
        envp.push_back(nullptr);
        posix_spawn_file_actions_t fa;
        posix_spawn_file_actions_init(&fa);
        posix_spawn_file_actions_addopen(&fa, 1, out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        posix_spawn_file_actions_addopen(&fa, 2, err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        pid_t pid = 0;
        const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), envp.data());
        posix_spawn_file_actions_destroy(&fa);
        EXPECT_EQ(rc, 0);
        t0_ = std::chrono::steady_clock::now();
        return pid;
    }

    CliRun wait(pid_t pid) {
        int status = 0;
        while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
        }
        CliRun r;
        r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
        r.status = exit_status_of(status);
        r.out = read_text(out_);
        r.err = read_text(err_);
        std::error_code ec;
        std::filesystem::remove(out_, ec);
        std::filesystem::remove(err_, ec);
        return r;
    }

    CliRun run(const std::vector<std::string>& args, const std::vector<std::string>& env = {}) {
        return wait(start(args, env));
    }

  private:
    std::string out_, err_;
    std::chrono::steady_clock::time_point t0_;
};

}  // namespace sinsalign::testing
