#include "io/interrupt.hpp"

#include <csignal>

namespace sinsalign::io {

namespace {
volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_interrupt_signal(int sig) {
    if (g_signal == 0) g_signal = sig;
}
}  // namespace

void install_interrupt_handlers() noexcept {
    struct sigaction sa {};
    sa.sa_handler = on_interrupt_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;  // the second signal of a kind takes the default action
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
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

}  // namespace sinsalign::io
