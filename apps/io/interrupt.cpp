#include "io/interrupt.hpp"

#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <mutex>

namespace sinsalign::io {

namespace {

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGXFSZ};
constexpr int kMaxTemps = 64;
constexpr std::size_t kTempPathBytes = PATH_MAX + 128;

struct TempSlot {
    std::atomic<int> state{0};  ///< 0 free, 1 being filled, 2 live (the handler unlinks it)
    char path[kTempPathBytes];
};
static_assert(std::atomic<int>::is_always_lock_free);
TempSlot g_temps[kMaxTemps];

volatile std::sig_atomic_t g_signal = 0;
std::atomic<bool> g_interruptible{false};
std::atomic<bool> g_ours[NSIG];  ///< the handler is installed for this signal
static_assert(std::atomic<bool>::is_always_lock_free);

sigset_t handled_signals() {
    sigset_t set;
    sigemptyset(&set);
    for (int s : kSignals) sigaddset(&set, s);
    return set;
}

extern "C" void on_signal(int sig) {
    const int saved = errno;
    if ((sig == SIGINT || sig == SIGTERM) && g_interruptible.load() && g_signal == 0) {
        g_signal = sig;  // a request: the campaign stops between runs and writes its summary
        errno = saved;
        return;
    }
    for (auto& slot : g_temps)
        if (slot.state.load(std::memory_order_acquire) == 2) ::unlink(slot.path);
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    ::sigaction(sig, &dfl, nullptr);
    ::raise(sig);  // delivered when the handler returns (it is blocked meanwhile): the default
    errno = saved;
}

void install(int sig) noexcept {
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sa.sa_mask = handled_signals();
    sa.sa_flags = 0;
    ::sigaction(sig, &sa, nullptr);
    g_ours[sig].store(true);
}

}  // namespace

void install_interrupt_handlers() noexcept {
    g_interruptible.store(true);
    install(SIGINT);
    install(SIGTERM);
}

void end_interruptible() noexcept { g_interruptible.store(false); }

void install_cleanup_handlers() noexcept {
    static std::mutex m;
    std::lock_guard<std::mutex> lock(m);
    for (int s : kSignals) {
        if (g_ours[s].load()) continue;
        struct sigaction old {};
        if (::sigaction(s, nullptr, &old) != 0) continue;
        if ((old.sa_flags & SA_SIGINFO) != 0 || old.sa_handler != SIG_DFL) continue;
        install(s);
    }
}

bool interrupted() noexcept { return g_signal != 0; }

int interrupt_signal() noexcept { return static_cast<int>(g_signal); }

int interrupt_exit_status() noexcept {
    return g_signal != 0 ? 128 + static_cast<int>(g_signal) : 0;
}

void request_interrupt(int signal) noexcept {
    if (g_signal == 0) g_signal = signal;
}

void clear_interrupt() noexcept { g_signal = 0; }

int register_temp(const std::string& path) noexcept {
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

void release_temp(int slot) noexcept {
    if (slot >= 0 && slot < kMaxTemps) g_temps[slot].state.store(0, std::memory_order_release);
}

bool move_temp(int slot, const std::string& path) noexcept {
    if (slot < 0 || slot >= kMaxTemps || path.size() >= kTempPathBytes) return false;
    g_temps[slot].state.store(1, std::memory_order_release);  // the handler skips it meanwhile
    std::memcpy(g_temps[slot].path, path.c_str(), path.size() + 1);
    g_temps[slot].state.store(2, std::memory_order_release);
    return true;
}

SignalBlock::SignalBlock() noexcept {
    const sigset_t set = handled_signals();
    ::pthread_sigmask(SIG_BLOCK, &set, &old_);
}

SignalBlock::~SignalBlock() { ::pthread_sigmask(SIG_SETMASK, &old_, nullptr); }

}  // namespace sinsalign::io
