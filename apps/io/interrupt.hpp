// The process's signal handling (issues 15, 16, 21): ONE handler for SIGINT, SIGTERM, SIGHUP,
// SIGPIPE and SIGXFSZ that serves both the interruption of the long commands and the removal of
// the output transaction's temporary files.
//
//  * While a campaign is interruptible (install_interrupt_handlers() was called and
//    end_interruptible() was not), the first SIGINT or SIGTERM is only recorded (a sig_atomic_t):
//    the campaign's workers check interrupted() between batches of runs and stop (under MPI the
//    main thread takes the runs finished so far at once, without waiting for the batch in
//    flight: mpi_campaign.hpp), and the command writes the summary of the runs finished so far
//    with "partial": true and exits with 128 + the signal (130 for SIGINT, 143 for SIGTERM).
//  * Any other case — a second SIGINT/SIGTERM, one that arrives while nothing is interruptible
//    (the outputs are being written), SIGHUP, SIGPIPE, SIGXFSZ — removes every live temporary
//    file (register_temp()) and ends the process with the signal's default action.
// The handler reads only memory that is never freed and calls only async-signal-safe functions
// (unlink, sigaction, raise).
#pragma once

#include <signal.h>

#include <string>

namespace sinsalign::io {

/// Installs the handler for SIGINT and SIGTERM (idempotent) and makes the first of them an
/// interruption request (see above) until end_interruptible().
void install_interrupt_handlers() noexcept;

/// From now on every signal removes the temporary files and ends the process (the campaign is
/// over; what follows is the writing of its outputs).
void end_interruptible() noexcept;

/// Installs the handler for the signals above that still have their default action (an ignored
/// SIGPIPE or SIGHUP stays ignored; a handler of an embedding program, e.g. Python's SIGINT,
/// stays). Called by the output transaction before its first temporary file (idempotent).
void install_cleanup_handlers() noexcept;

/// True once SIGINT or SIGTERM has arrived as an interruption (or request_interrupt was called).
bool interrupted() noexcept;

/// The signal that arrived first (0 = none).
int interrupt_signal() noexcept;

/// 128 + interrupt_signal(), or 0 when there was none.
int interrupt_exit_status() noexcept;

/// Records `signal` as if it had arrived (tests; the MPI layer when another rank was stopped).
void request_interrupt(int signal) noexcept;

/// Forgets a recorded signal (tests).
void clear_interrupt() noexcept;

/// A temporary file the handler removes: returns its slot, or -1 when the table is full or the
/// path too long (the caller refuses the output then). Must be called with the handled signals
/// blocked (SignalBlock) between the file's creation and the registration.
int register_temp(const std::string& path) noexcept;
/// Forgets a slot (the file was renamed or removed); -1 is ignored.
void release_temp(int slot) noexcept;
/// Points a live slot at another path (the file was moved): `path` must fit (see register_temp).
bool move_temp(int slot, const std::string& path) noexcept;

/// Blocks the handled signals in this thread for its lifetime.
class SignalBlock {
  public:
    SignalBlock() noexcept;
    ~SignalBlock();
    SignalBlock(const SignalBlock&) = delete;
    SignalBlock& operator=(const SignalBlock&) = delete;

  private:
    sigset_t old_;
};

}  // namespace sinsalign::io
