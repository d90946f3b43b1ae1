// SIGINT / SIGTERM for the long commands (montecarlo, sweep; issue 15): the handler only records
// the signal (a sig_atomic_t); a campaign checks interrupted() between runs, stops, and the
// command writes the summary of the runs finished so far with "partial": true and exits with
// 128 + the signal (130 for SIGINT, 143 for SIGTERM). Kept minimal so that another handler (the
// removal of temporary output files) can be merged into the same one.
#pragma once

namespace sinsalign::io {

/// Installs the handler for SIGINT and SIGTERM (idempotent). A second signal of the same kind
/// gets the default action (SA_RESETHAND): a second Ctrl-C kills at once.
void install_interrupt_handlers() noexcept;

/// True once SIGINT or SIGTERM has arrived (or request_interrupt was called).
bool interrupted() noexcept;

/// The signal that arrived first (0 = none).
int interrupt_signal() noexcept;

/// 128 + interrupt_signal(), or 0 when there was none.
int interrupt_exit_status() noexcept;

/// Records `signal` as if it had arrived (tests; the MPI layer when another rank was stopped).
void request_interrupt(int signal) noexcept;

/// Forgets a recorded signal (tests).
void clear_interrupt() noexcept;

}  // namespace sinsalign::io
