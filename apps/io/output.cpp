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
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <streambuf>
#include <utility>

#include "io/errors.hpp"
#include "io/interrupt.hpp"

extern char** environ;

namespace sinsalign::io {

namespace {

namespace fs = std::filesystem;

std::string reason(int err) { return std::strerror(err); }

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
    /// An output written while the command runs (add_stream): its descriptor is open from the
    /// start. Standard output gets a temporary file instead, copied out at commit(), so that the
    /// outputs still reach it in the order they were added.
    struct Stream {
        int fd = -1;
        std::FILE* spill = nullptr;  ///< standard output: the bytes wait here
        std::unique_ptr<FdBuf> buf;
        std::unique_ptr<std::ostream> os;
        Stream() = default;
        Stream(const Stream&) = delete;
        Stream& operator=(const Stream&) = delete;
        ~Stream() {
            if (spill != nullptr)
                std::fclose(spill);
            else if (fd >= 0)
                ::close(fd);
        }
    };
    struct Output {
        std::string path;
        OutputWriter writer;
        std::shared_ptr<Stream> stream;  ///< add_stream(); null: `writer` runs at commit
    };
    /// How a temporary file was put in place, so that a later failure can take it back.
    enum class Placed { no, exchanged, backed_up, created, replaced_for_good };
    struct Temp {
        std::string tmp;
        std::string target;
        std::string shown;
        int slot = -1;
        Placed placed = Placed::no;
        std::string backup;  ///< backed_up: the hard link that keeps the old file
    };
    std::vector<Output> outputs;
    std::vector<std::string> dirs;
    std::vector<std::function<void()>> after;
    std::vector<std::string> keys;
    std::vector<std::string> made_dirs;
    std::vector<Temp> temps;
    std::vector<std::string> inputs;  ///< forbid_inputs()
    bool done = false;

    void rollback() noexcept {
        for (auto& t : temps) {
            ::unlink(t.tmp.c_str());
            release_temp(t.slot);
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

    /// Runs the writer on the open descriptor fd and closes it (also when the writer throws).
    static void run_on_fd(const Output& o, int fd) {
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

    /// Opens the output's target for writing: a temporary file beside a file target (registered
    /// for removal), the target itself when it is direct; -1 for standard output.
    int open_target(const std::string& path) {
        refuse_output_onto_input(path, inputs);
        const Target t = resolve(path);
        switch (t.kind) {
            case TargetKind::standard_output:
                return -1;
            case TargetKind::direct: {
                const int fd = ::open(t.path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
                if (fd < 0)
                    throw InputError(path + ": cannot open for writing (" + reason(errno) + ")");
                return fd;
            }
            case TargetKind::file:
                break;
        }
        install_cleanup_handlers();
        std::string base = base_of(t.path);
        if (base.size() > 100) base.resize(100);
        int fd = -1;
        Temp temp;
        temp.target = t.path;
        temp.shown = path;
        for (int attempt = 0; fd < 0; ++attempt) {
            temp.tmp = t.dir + "/." + base + "." + random_hex() + ".tmp";
            SignalBlock block;  // a signal between open and claim must not leave the file
            temp.slot = register_temp(temp.tmp);
            if (temp.slot < 0)
                throw InputError(path + ": cannot create file (too many outputs at once)");
            fd = ::open(temp.tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC,
                        0666);
            if (fd < 0) {
                const int err = errno;
                release_temp(temp.slot);
                if (err != EEXIST || attempt == 100)
                    throw InputError(path + ": cannot create file in " + t.dir + " (" +
                                     reason(err) + ")");
            } else {
                temps.push_back(temp);
            }
        }
        if (t.exists) (void)::fchmod(fd, t.mode);
        return fd;
    }

    void write_one(const Output& o) {
        if (o.stream) return finish_stream(o);
        const int fd = open_target(o.path);
        if (fd < 0)
            run(o, std::cout, nullptr);
        else
            run_on_fd(o, fd);
    }

    /// add_stream(): the stream opened now, written by the command until commit().
    void open_stream(Output& o) {
        auto st = std::make_shared<Stream>();
        st->fd = open_target(o.path);
        if (st->fd < 0) {
            st->spill = std::tmpfile();
            if (st->spill == nullptr)
                throw InputError("standard output: cannot make a temporary file (" + reason(errno) +
                                 ")");
            st->fd = ::fileno(st->spill);
        }
        st->buf = std::make_unique<FdBuf>(st->fd);
        st->os = std::make_unique<std::ostream>(st->buf.get());
        o.stream = std::move(st);
    }

    /// commit() of a stream: flushed and checked; a file closed, standard output's bytes copied.
    static void finish_stream(const Output& o) {
        Stream& st = *o.stream;
        const std::string shown = o.path == "-" ? "standard output" : o.path;
        st.os->flush();
        if (!*st.os || st.buf->error() != 0) {
            const int err = st.buf->error();
            throw InputError(shown + ": write failed" + (err ? " (" + reason(err) + ")" : ""));
        }
        if (st.spill == nullptr) {
            const int fd = std::exchange(st.fd, -1);
            if (::close(fd) != 0 && errno != EINTR)
                throw InputError(shown + ": write failed (" + reason(errno) + ")");
            return;
        }
        if (::lseek(st.fd, 0, SEEK_SET) != 0)
            throw InputError(shown + ": write failed (" + reason(errno) + ")");
        std::vector<char> buf(std::size_t{1} << 16);
        for (;;) {
            const ssize_t n = ::read(st.fd, buf.data(), buf.size());
            if (n < 0 && errno == EINTR) continue;
            if (n < 0) throw InputError(shown + ": write failed (" + reason(errno) + ")");
            if (n == 0) break;
            std::cout.write(buf.data(), n);
        }
        std::cout.flush();
        if (!std::cout) throw InputError(shown + ": write failed");
    }

    /// Puts `t` in place of its target, so that take_back() can undo it: an existing target is
    /// exchanged with the temporary file (renameat2 RENAME_EXCHANGE: the old file lives on under
    /// the temporary name), or kept by a hard link where the filesystem cannot exchange; a new
    /// one is made with RENAME_NOREPLACE. Returns 0 or the errno of the refusal.
    static int place(Temp& t) noexcept {
        struct stat st {};
        if (::lstat(t.target.c_str(), &st) == 0) {
            if (!S_ISREG(st.st_mode)) return S_ISDIR(st.st_mode) ? EISDIR : EEXIST;
            if (::renameat2(AT_FDCWD, t.tmp.c_str(), AT_FDCWD, t.target.c_str(), RENAME_EXCHANGE) ==
                0) {
                t.placed = Placed::exchanged;
                return 0;
            }
            if (errno != EINVAL && errno != ENOSYS && errno != EOPNOTSUPP) return errno;
            t.backup = t.tmp + ".old";
            if (::link(t.target.c_str(), t.backup.c_str()) == 0) {
                if (::rename(t.tmp.c_str(), t.target.c_str()) != 0) {
                    const int err = errno;
                    ::unlink(t.backup.c_str());
                    return err;
                }
                t.placed = Placed::backed_up;
                return 0;
            }
            // neither exchange nor hard links (FAT, some FUSE filesystems): replaced for good
            if (::rename(t.tmp.c_str(), t.target.c_str()) != 0) return errno;
            t.placed = Placed::replaced_for_good;
            return 0;
        }
        if (errno != ENOENT) return errno;
        if (::renameat2(AT_FDCWD, t.tmp.c_str(), AT_FDCWD, t.target.c_str(), RENAME_NOREPLACE) ==
            0) {
            t.placed = Placed::created;
            return 0;
        }
        if (errno != EINVAL && errno != ENOSYS && errno != EOPNOTSUPP) return errno;
        if (::link(t.tmp.c_str(), t.target.c_str()) != 0) return errno;
        ::unlink(t.tmp.c_str());
        t.placed = Placed::created;
        return 0;
    }

    /// Undoes place(): the old file back under the target's name, a new target removed.
    static void take_back(Temp& t) noexcept {
        switch (t.placed) {
            case Placed::exchanged:
                ::renameat2(AT_FDCWD, t.tmp.c_str(), AT_FDCWD, t.target.c_str(), RENAME_EXCHANGE);
                break;
            case Placed::backed_up:
                ::rename(t.backup.c_str(), t.target.c_str());
                break;
            case Placed::created:
                ::rename(t.target.c_str(), t.tmp.c_str());
                break;
            case Placed::no:
            case Placed::replaced_for_good:
                break;
        }
        t.placed = Placed::no;
    }

    /// Every temporary file onto its target, or none: a refusal of the k-th takes the k − 1
    /// before it back (in reverse order) and names the file. The handled signals are blocked
    /// meanwhile, so that a signal never leaves half of the targets in place.
    void rename_all() {
        SignalBlock block;
        for (std::size_t i = 0; i < temps.size(); ++i) {
            const int err = place(temps[i]);
            if (err == 0) continue;
            for (std::size_t k = i; k-- > 0;) take_back(temps[k]);
            const Temp& t = temps[i];
            const std::string what =
                err == EISDIR   ? "it became a directory while the outputs were written"
                : err == EEXIST ? "it appeared, or stopped being a regular file, while the "
                                  "outputs were written"
                                : reason(err);
            throw InputError(t.shown + ": cannot " +
                             (t.placed == Placed::no && ::access(t.target.c_str(), F_OK) == 0
                                  ? "replace the file ("
                                  : "create the file (") +
                             what + "); no output was written");
        }
        for (Temp& t : temps) {  // done: the old contents go
            if (t.placed == Placed::exchanged) ::unlink(t.tmp.c_str());
            if (t.placed == Placed::backed_up) ::unlink(t.backup.c_str());
            release_temp(t.slot);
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
    refuse_output_onto_input(path, impl_->inputs);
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
    impl_->outputs.push_back({path, std::move(writer), nullptr});
}

std::ostream& OutputTransaction::add_stream(const std::string& path) {
    impl_->make_dirs();  // a stream inside a directory of add_directory() needs it now
    add(path, {});
    try {
        impl_->open_stream(impl_->outputs.back());
    } catch (...) {
        impl_->outputs.pop_back();
        throw;
    }
    return *impl_->outputs.back().stream->os;
}

void OutputTransaction::add_directory(const std::string& dir) {
    check_output_directory(dir);
    impl_->dirs.push_back(dir);
}

void OutputTransaction::after_commit(std::function<void()> action) {
    impl_->after.push_back(std::move(action));
}

void OutputTransaction::forbid_inputs(const std::vector<std::string>& inputs) {
    for (const auto& o : impl_->outputs) refuse_output_onto_input(o.path, inputs);
    impl_->inputs.insert(impl_->inputs.end(), inputs.begin(), inputs.end());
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

void refuse_output_onto_input(const std::string& output, const std::vector<std::string>& inputs) {
    if (output.empty() || output == "-") return;
    struct stat out {};
    if (::stat(output.c_str(), &out) != 0) return;  // a new file is no input
    for (const auto& in : inputs) {
        struct stat st {};
        if (in.empty() || in == "-" || ::stat(in.c_str(), &st) != 0) continue;
        if (st.st_dev == out.st_dev && st.st_ino == out.st_ino && !S_ISCHR(st.st_mode))
            throw InputError(output + ": is the input " + in +
                             "; an output never replaces an input (choose another name)");
    }
}

void check_output_paths(std::initializer_list<const std::string*> paths,
                        const std::vector<std::string>& inputs) {
    std::vector<std::string> keys;
    for (const std::string* p : paths) {
        if (p->empty() || *p == "-") continue;
        refuse_output_onto_input(*p, inputs);
        const Target t = resolve(*p);
        if (std::find(keys.begin(), keys.end(), t.key) != keys.end())
            throw InputError(*p + ": given as more than one output");
        keys.push_back(t.key);
    }
}

void check_output_directory(const std::string& dir, const std::vector<std::string>& names,
                            const std::vector<std::string>& inputs) {
    if (dir.empty()) return;
    for (const auto& n : names) refuse_output_onto_input(dir + "/" + n, inputs);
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
