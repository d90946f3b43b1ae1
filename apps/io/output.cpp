#include "io/output.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <streambuf>

#include "io/errors.hpp"

extern char** environ;

namespace sinsalign::io {

namespace {

namespace fs = std::filesystem;

std::string reason(int err) { return std::strerror(err); }

// --- temporary files removed on a signal --------------------------------------------------------
// A fixed table of path buffers, so that the handler only reads memory that is never freed and
// calls only async-signal-safe functions (unlink, signal, raise).

constexpr int kMaxTemps = 64;
constexpr std::size_t kTempPathBytes = PATH_MAX + 128;
constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGXFSZ};

struct TempSlot {
    std::atomic<int> state{0};  ///< 0 free, 1 being filled, 2 live (the handler unlinks it)
    char path[kTempPathBytes];
};
static_assert(std::atomic<int>::is_always_lock_free);
TempSlot g_temps[kMaxTemps];

extern "C" void remove_temps_and_reraise(int sig) {
    const int saved = errno;
    for (auto& slot : g_temps)
        if (slot.state.load(std::memory_order_acquire) == 2) ::unlink(slot.path);
    ::signal(sig, SIG_DFL);
    ::raise(sig);  // delivered when the handler returns: the default action ends the process
    errno = saved;
}

sigset_t handled_signals() {
    sigset_t set;
    sigemptyset(&set);
    for (int s : kSignals) sigaddset(&set, s);
    return set;
}

/// Installs the handler once, for each signal that still has its default action (an ignored
/// SIGPIPE or SIGHUP stays ignored; a handler of the embedding program stays).
void install_signal_handlers() {
    static std::once_flag once;
    std::call_once(once, [] {
        for (int s : kSignals) {
            struct sigaction old {};
            if (::sigaction(s, nullptr, &old) != 0) continue;
            if ((old.sa_flags & SA_SIGINFO) != 0 || old.sa_handler != SIG_DFL) continue;
            struct sigaction sa {};
            sa.sa_handler = remove_temps_and_reraise;
            sa.sa_mask = handled_signals();
            sa.sa_flags = SA_RESETHAND;
            ::sigaction(s, &sa, nullptr);
        }
    });
}

/// Blocks the handled signals in this thread for its lifetime.
class SignalBlock {
  public:
    SignalBlock() {
        const sigset_t set = handled_signals();
        ::pthread_sigmask(SIG_BLOCK, &set, &old_);
    }
    ~SignalBlock() { ::pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
    SignalBlock(const SignalBlock&) = delete;
    SignalBlock& operator=(const SignalBlock&) = delete;

  private:
    sigset_t old_;
};

int claim_slot(const std::string& path) {
    if (path.size() >= kTempPathBytes) return -1;
    for (int i = 0; i < kMaxTemps; ++i) {
        int expected = 0;
        if (g_temps[i].state.compare_exchange_strong(expected, 1)) {
            std::memcpy(g_temps[i].path, path.c_str(), path.size() + 1);
            g_temps[i].state.store(2, std::memory_order_release);
            return i;
        }
    }
    return -1;
}

void release_slot(int i) {
    if (i >= 0) g_temps[i].state.store(0, std::memory_order_release);
}

// --- names ------------------------------------------------------------------------------------

std::string random_hex() {
    std::uint64_t v = 0;
    bool ok = ::getrandom(&v, sizeof v, GRND_NONBLOCK) == static_cast<ssize_t>(sizeof v);
    if (!ok) {
        const int fd = ::open("/dev/urandom", O_RDONLY | O_CLOEXEC);
        if (fd >= 0) {
            ok = ::read(fd, &v, sizeof v) == static_cast<ssize_t>(sizeof v);
            ::close(fd);
        }
    }
    if (!ok) {  // O_EXCL still protects us; the name is merely guessable
        static std::atomic<std::uint64_t> counter{0};
        v = static_cast<std::uint64_t>(
                std::chrono::steady_clock::now().time_since_epoch().count()) ^
            (static_cast<std::uint64_t>(::getpid()) << 32) ^ (counter++ * 0x9E3779B97F4A7C15ull);
    }
    static constexpr char kHex[] = "0123456789abcdef";
    std::string s(16, '0');
    for (int i = 0; i < 16; ++i) s[static_cast<std::size_t>(i)] = kHex[(v >> (4 * i)) & 0xF];
    return s;
}

std::string parent_of(const std::string& p) {
    const std::string parent = fs::path(p).parent_path().string();
    return parent.empty() ? "." : parent;
}

std::string base_of(const std::string& p) { return fs::path(p).filename().string(); }

// --- a streambuf over a file descriptor that remembers why a write failed -----------------------

class FdBuf final : public std::streambuf {
  public:
    explicit FdBuf(int fd) : fd_(fd), buf_(std::size_t{1} << 16) {
        setp(buf_.data(), buf_.data() + buf_.size());
    }
    int error() const noexcept { return err_; }

  protected:
    int_type overflow(int_type c) override {
        if (!drain()) return traits_type::eof();
        if (!traits_type::eq_int_type(c, traits_type::eof())) {
            *pptr() = traits_type::to_char_type(c);
            pbump(1);
        }
        return traits_type::not_eof(c);
    }
    int sync() override { return drain() ? 0 : -1; }
    std::streamsize xsputn(const char* s, std::streamsize n) override {
        if (n < static_cast<std::streamsize>(buf_.size())) return std::streambuf::xsputn(s, n);
        if (!drain() || !write_all(s, static_cast<std::size_t>(n))) return 0;
        return n;
    }

  private:
    bool drain() {
        const auto n = static_cast<std::size_t>(pptr() - pbase());
        setp(buf_.data(), buf_.data() + buf_.size());
        return n == 0 ? err_ == 0 : write_all(buf_.data(), n);
    }
    bool write_all(const char* p, std::size_t n) {
        if (err_ != 0) return false;
        while (n > 0) {
            const ssize_t w = ::write(fd_, p, n);
            if (w < 0) {
                if (errno == EINTR) continue;
                err_ = errno;
                return false;
            }
            if (w == 0) {
                err_ = EIO;
                return false;
            }
            p += w;
            n -= static_cast<std::size_t>(w);
        }
        return true;
    }

    int fd_;
    std::vector<char> buf_;
    int err_ = 0;
};

// --- targets ----------------------------------------------------------------------------------

enum class TargetKind { standard_output, file, direct };

struct Target {
    TargetKind kind = TargetKind::file;
    std::string path;  ///< file: the name the temporary file is renamed onto; direct: to open
    std::string dir;   ///< file: the directory of `path`, where the temporary file goes
    bool exists = false;
    mode_t mode = 0;  ///< file that exists: its permission bits, kept
    std::string key;  ///< identity, to refuse a target given twice
};

void check_writable_dir(const std::string& shown, const std::string& dir) {
    struct stat st {};
    if (::stat(dir.c_str(), &st) != 0) {
        if (errno == ENOENT) throw InputError(shown + ": directory " + dir + " does not exist");
        throw InputError(shown + ": cannot create file in " + dir + " (" + reason(errno) + ")");
    }
    if (!S_ISDIR(st.st_mode)) throw InputError(shown + ": " + dir + " is not a directory");
    if (::access(dir.c_str(), W_OK | X_OK) != 0)
        throw InputError(shown + ": cannot create file in " + dir + " (" + reason(errno) + ")");
}

std::string real_path(const std::string& p) {
    char* r = ::realpath(p.c_str(), nullptr);
    if (r == nullptr) return fs::absolute(p).lexically_normal().string();
    std::string s(r);
    std::free(r);
    return s;
}

/// What writing `path` means; throws InputError when it can never be written.
Target resolve(const std::string& path) {
    Target t;
    if (path == "-") {
        t.kind = TargetKind::standard_output;
        return t;
    }
    if (path.empty()) throw InputError("output path is empty");
    if (path.back() == '/') throw InputError(path + ": names a directory; expected a file name");
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0) {
        if (S_ISREG(st.st_mode)) {
            t.kind = TargetKind::file;
            t.path = real_path(path);  // through any symbolic links
            t.dir = parent_of(t.path);
            t.exists = true;
            t.mode = st.st_mode & 07777;
            t.key = t.path;
            check_writable_dir(path, t.dir);
            return t;
        }
        if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) {
            t.kind = TargetKind::direct;
            t.path = path;
            t.key = "dev:" + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
            return t;
        }
        if (S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory; expected a file name");
        throw InputError(path +
                         ": not a regular file, character device or FIFO; refusing to write it");
    }
    if (errno != ENOENT) throw InputError(path + ": cannot write file (" + reason(errno) + ")");
    // Missing, or a (chain of) dangling symbolic link(s): the file the last link names is made.
    std::string cur = path;
    for (int depth = 0;; ++depth) {
        if (depth == 40) throw InputError(path + ": cannot write file (" + reason(ELOOP) + ")");
        struct stat l {};
        if (::lstat(cur.c_str(), &l) != 0) {
            if (errno == ENOENT) break;
            throw InputError(path + ": cannot write file (" + reason(errno) + ")");
        }
        if (!S_ISLNK(l.st_mode))
            throw InputError(path + ": changed while it was checked; try again");
        std::vector<char> buf(PATH_MAX + 1);
        const ssize_t n = ::readlink(cur.c_str(), buf.data(), buf.size() - 1);
        if (n < 0) throw InputError(path + ": cannot write file (" + reason(errno) + ")");
        const std::string link(buf.data(), static_cast<std::size_t>(n));
        cur = !link.empty() && link[0] == '/' ? link : parent_of(cur) + "/" + link;
    }
    if (base_of(cur).empty() || base_of(cur) == "." || base_of(cur) == "..")
        throw InputError(path + ": names a directory; expected a file name");
    t.kind = TargetKind::file;
    t.path = cur;
    t.dir = parent_of(cur);
    check_writable_dir(path, t.dir);
    t.key = real_path(t.dir) + "/" + base_of(cur);
    return t;
}

bool under(const std::string& path, const std::vector<std::string>& dirs) {
    const std::string parent = fs::path(path).parent_path().lexically_normal().string();
    for (const auto& d : dirs) {
        std::string n = fs::path(d).lexically_normal().string();
        while (n.size() > 1 && n.back() == '/') n.pop_back();
        if (parent == n || (parent.size() > n.size() && parent.compare(0, n.size(), n) == 0 &&
                            parent[n.size()] == '/'))
            return true;
    }
    return false;
}

/// The nearest ancestor of `dir` (itself included) that exists.
std::string nearest_existing(std::string dir) {
    struct stat st {};
    while (::stat(dir.c_str(), &st) != 0) {
        const std::string up = fs::path(dir).parent_path().string();
        if (up.empty()) return ".";
        if (up == dir) return dir;
        dir = up;
    }
    return dir;
}

}  // namespace

// --- the transaction --------------------------------------------------------------------------

struct OutputTransaction::Impl {
    struct Output {
        std::string path;
        OutputWriter writer;
    };
    struct Temp {
        std::string tmp;
        std::string target;
        std::string shown;
        int slot = -1;
    };
    std::vector<Output> outputs;
    std::vector<std::string> dirs;
    std::vector<std::function<void()>> after;
    std::vector<std::string> keys;
    std::vector<std::string> made_dirs;
    std::vector<Temp> temps;
    bool done = false;

    void rollback() noexcept {
        for (auto& t : temps) {
            ::unlink(t.tmp.c_str());
            release_slot(t.slot);
        }
        temps.clear();
        for (auto it = made_dirs.rbegin(); it != made_dirs.rend(); ++it) ::rmdir(it->c_str());
        made_dirs.clear();
    }

    void make_dirs() {
        for (const auto& d : dirs) {
            std::vector<std::string> missing;
            std::string cur = d;
            struct stat st {};
            while (::stat(cur.c_str(), &st) != 0) {
                if (errno != ENOENT)
                    throw InputError(d + ": cannot create directory (" + reason(errno) + ")");
                missing.push_back(cur);
                const std::string up = fs::path(cur).parent_path().string();
                if (up.empty() || up == cur) break;
                cur = up;
            }
            for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
                if (::mkdir(it->c_str(), 0777) == 0) {
                    made_dirs.push_back(*it);
                } else if (errno != EEXIST) {
                    throw InputError(d + ": cannot create directory " + *it + " (" + reason(errno) +
                                     ")");
                }
            }
            if (::stat(d.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
                throw InputError(d + ": cannot create directory (it exists and is not one)");
        }
    }

    /// Runs the writer on `os` backed by `buf`; a failed write becomes "shown: write failed".
    static void run(const Output& o, std::ostream& os, const FdBuf* buf) {
        const auto failed = [&]() {
            const int err = buf != nullptr ? buf->error() : 0;
            const std::string shown = o.path == "-" ? "standard output" : o.path;
            return InputError(shown + ": write failed" + (err ? " (" + reason(err) + ")" : ""));
        };
        try {
            o.writer(os);
        } catch (...) {
            if (buf != nullptr && buf->error() != 0) throw failed();
            throw;
        }
        os.flush();
        if (!os || (buf != nullptr && buf->error() != 0)) throw failed();
    }

    void write_one(const Output& o) {
        const Target t = resolve(o.path);
        switch (t.kind) {
            case TargetKind::standard_output:
                run(o, std::cout, nullptr);
                return;
            case TargetKind::direct: {
                const int fd = ::open(t.path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
                if (fd < 0)
                    throw InputError(o.path + ": cannot open for writing (" + reason(errno) + ")");
                FdBuf buf(fd);
                std::ostream os(&buf);
                try {
                    run(o, os, &buf);
                } catch (...) {
                    ::close(fd);
                    throw;
                }
                if (::close(fd) != 0 && errno != EINTR)
                    throw InputError(o.path + ": write failed (" + reason(errno) + ")");
                return;
            }
            case TargetKind::file:
                break;
        }
        install_signal_handlers();
        std::string base = base_of(t.path);
        if (base.size() > 100) base.resize(100);
        int fd = -1;
        Temp temp;
        temp.target = t.path;
        temp.shown = o.path;
        for (int attempt = 0; fd < 0; ++attempt) {
            temp.tmp = t.dir + "/." + base + "." + random_hex() + ".tmp";
            SignalBlock block;  // a signal between open and claim must not leave the file
            temp.slot = claim_slot(temp.tmp);
            if (temp.slot < 0)
                throw InputError(o.path + ": cannot create file (too many outputs at once)");
            fd = ::open(temp.tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC,
                        0666);
            if (fd < 0) {
                const int err = errno;
                release_slot(temp.slot);
                if (err != EEXIST || attempt == 100)
                    throw InputError(o.path + ": cannot create file in " + t.dir + " (" +
                                     reason(err) + ")");
            } else {
                temps.push_back(temp);
            }
        }
        if (t.exists) (void)::fchmod(fd, t.mode);
        FdBuf buf(fd);
        std::ostream os(&buf);
        try {
            run(o, os, &buf);
        } catch (...) {
            ::close(fd);
            throw;
        }
        if (::close(fd) != 0 && errno != EINTR)
            throw InputError(o.path + ": write failed (" + reason(errno) + ")");
    }

    void rename_all() {
        SignalBlock block;  // all targets or none, as far as a signal is concerned
        for (std::size_t i = 0; i < temps.size(); ++i) {
            Temp& t = temps[i];
            if (::rename(t.tmp.c_str(), t.target.c_str()) != 0) {
                const int err = errno;
                temps.erase(temps.begin(), temps.begin() + static_cast<std::ptrdiff_t>(i));
                throw InputError(t.shown + ": cannot write file (" + reason(err) + ")");
            }
            release_slot(t.slot);
            t.slot = -1;
        }
        temps.clear();
        made_dirs.clear();
    }
};

OutputTransaction::OutputTransaction() : impl_(std::make_unique<Impl>()) {}

OutputTransaction::~OutputTransaction() {
    if (impl_) impl_->rollback();
}

void OutputTransaction::add(const std::string& path, OutputWriter writer) {
    if (impl_->done) throw InputError(path + ": output added after the commit");
    try {
        const Target t = resolve(path);
        if (!t.key.empty()) {
            if (std::find(impl_->keys.begin(), impl_->keys.end(), t.key) != impl_->keys.end())
                throw InputError(path + ": given as more than one output");
            impl_->keys.push_back(t.key);
        }
    } catch (const InputError&) {
        if (!under(path, impl_->dirs)) throw;  // its directory is made at commit
    }
    impl_->outputs.push_back({path, std::move(writer)});
}

void OutputTransaction::add_directory(const std::string& dir) {
    check_output_directory(dir);
    impl_->dirs.push_back(dir);
}

void OutputTransaction::after_commit(std::function<void()> action) {
    impl_->after.push_back(std::move(action));
}

void OutputTransaction::commit() {
    if (impl_->done) throw InputError("output transaction committed twice");
    impl_->done = true;
    try {
        impl_->make_dirs();
        for (const auto& o : impl_->outputs) impl_->write_one(o);
        impl_->rename_all();
    } catch (...) {
        impl_->rollback();
        throw;
    }
    for (const auto& a : impl_->after) a();
}

// --- the simple entry points ------------------------------------------------------------------

void write_file_atomically(const std::string& path, const OutputWriter& writer) {
    OutputTransaction t;
    t.add(path, writer);
    t.commit();
}

void check_output_paths(std::initializer_list<const std::string*> paths) {
    std::vector<std::string> keys;
    for (const std::string* p : paths) {
        if (p->empty() || *p == "-") continue;
        const Target t = resolve(*p);
        if (std::find(keys.begin(), keys.end(), t.key) != keys.end())
            throw InputError(*p + ": given as more than one output");
        keys.push_back(t.key);
    }
}

void check_output_directory(const std::string& dir) {
    if (dir.empty()) return;
    struct stat st {};
    const std::string top = nearest_existing(dir);
    if (::stat(top.c_str(), &st) != 0)
        throw InputError(dir + ": cannot create directory (" + reason(errno) + ")");
    if (!S_ISDIR(st.st_mode))
        throw InputError(dir + ": cannot create directory (" + top + " is not a directory)");
    if (::access(top.c_str(), W_OK | X_OK) != 0)
        throw InputError(dir + ": cannot write in " + top + " (" + reason(errno) + ")");
}

void make_directory(const std::string& dir) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !std::filesystem::is_directory(dir))
        throw InputError(dir + ": cannot create directory" + (ec ? " (" + ec.message() + ")" : ""));
}

void plot_with_tool(OutputTransaction& out, const std::string& script, const std::string& dir,
                    const std::string& csv_name, const OutputWriter& csv,
                    const std::string& json_name, const OutputWriter& json) {
    const std::string csv_path = dir + "/" + csv_name;
    const std::string json_path = dir + "/" + json_name;
    out.add_directory(dir);
    out.add(csv_path, csv);
    out.add(json_path, json);
    out.after_commit([script, csv_path, json_path, dir] {
        run_plot_tool(script, {csv_path, json_path, dir});
    });
}

void plot_with_tool(const std::string& script, const std::string& dir, const std::string& csv_name,
                    const OutputWriter& csv, const std::string& json_name,
                    const OutputWriter& json) {
    OutputTransaction out;
    plot_with_tool(out, script, dir, csv_name, csv, json_name, json);
    out.commit();
}

void run_plot_tool(const std::string& script, const std::vector<std::string>& args,
                   const std::vector<std::string>& options) {
    const char* env = std::getenv("SINSALIGN_TOOLS");
    const std::string tools = env != nullptr ? env : SINSALIGN_TOOLS_DIR;
    static const std::string python = "/usr/bin/python3";
    std::vector<std::string> words = {python, tools + "/" + script};
    for (const auto& a : args) words.push_back(!a.empty() && a[0] == '-' ? "./" + a : a);
    for (const auto& a : options) words.push_back(a);  // our own options, never user paths
    std::vector<char*> argv;
    for (auto& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    const std::string hint = "; it needs /usr/bin/python3 with matplotlib (python3-matplotlib)";
    pid_t pid = 0;
    const int rc = ::posix_spawn(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ);
    if (rc != 0)
        throw InputError("plot tool " + script + ": cannot start " + python + " (" + reason(rc) +
                         ")" + hint);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0) {
        if (errno != EINTR)
            throw InputError("plot tool " + script + ": cannot wait for it (" + reason(errno) +
                             ")");
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
    const std::string how = WIFEXITED(status)
                                ? "exit status " + std::to_string(WEXITSTATUS(status))
                                : "killed by signal " + std::to_string(WTERMSIG(status));
    throw InputError("plot tool " + script + " failed (" + how + ")" + hint);
}

}  // namespace sinsalign::io
