// Campaigns over MPI ranks (issue 15): the same `sinsalign` binary started by `mpirun -np K`
// (or `srun`) spreads the runs of `montecarlo` and the points of `sweep` over the ranks and gives
// the same bits as one process with one thread: run k depends on (seed, k) alone, the per-run
// results are gathered to rank 0 and the statistics are computed there in run order; only rank 0
// prints and writes files. Started without a launcher the binary is one rank and MPI is never
// initialised. Built without MPI (no find_package(MPI)), every function here is the one-rank
// version. The core library knows nothing of this layer. docs/montecarlo.md.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "sinsalign/sim/montecarlo.hpp"

namespace sinsalign::mpi {

/// Initialises MPI (MPI_THREAD_FUNNELED: only the main thread calls MPI, the workers compute)
/// when the process was started by an MPI launcher (OMPI_COMM_WORLD_SIZE, PMIX_RANK, PMI_RANK
/// or PMI_SIZE in the environment, or SINSALIGN_MPI=1) and finalises it on destruction.
class Session {
  public:
    Session(int& argc, char**& argv);
    ~Session();
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;
};

bool active() noexcept;  ///< MPI initialised (by Session) and more than zero ranks
/// Under MPI with more than one rank: ends every rank with `status` (MPI_Abort), so that an
/// error met on one rank (a refusal only the root checks, a file only it writes) never leaves
/// the others waiting in a collective; a no-op otherwise (the caller then returns `status`).
void abort_all(int status) noexcept;
int rank() noexcept;  ///< 0 without MPI
int size() noexcept;  ///< 1 without MPI
inline bool is_root() noexcept { return rank() == 0; }
/// "MPI" when built with MPI support, "" otherwise (for --version and the docs).
const char* support() noexcept;

/// Stops every rank when one is interrupted: rank 0 tells the others when it gets SIGINT /
/// SIGTERM (io::interrupted()); every rank stops on its own signal too (mpirun forwards them).
/// poll() and finish() are called on the main thread only; stop_requested() on any thread.
class StopChannel {
  public:
    StopChannel();
    ~StopChannel();
    StopChannel(const StopChannel&) = delete;
    StopChannel& operator=(const StopChannel&) = delete;
    /// Checks the local signal and the messages; true once this rank should stop.
    bool poll();
    /// True once poll() has seen a reason to stop, or the local signal arrived (thread-safe).
    bool stop_requested() const noexcept;
    /// Collective: completes the messages. Returns the signal to report (the first one any rank
    /// saw; 0 = none), the same on every rank.
    int finish();

  private:
    struct Impl;
    Impl* impl_;
};

/// Ends the command's process when it runs under MPI and a campaign was stopped by a signal
/// (a StopChannel finished with one): flushes stdio and _Exit(status) at once, without
/// MPI_Finalize and without waiting for the batch still in flight on this rank's compute thread.
/// Open MPI's mpirun, once it has forwarded the signal, no longer completes the finalize and
/// kills the ranks 1 s later (issue 21, F9). Call it after the outputs are committed (or
/// removed). Otherwise returns `status`.
int end_interrupted(int status) noexcept;

/// The indices of `runs` that this rank runs: batches of kMcBatchLanes consecutive indices dealt
/// out round robin (so that the finished prefix grows evenly on every rank).
std::vector<long> rank_indices(long runs, int rank, int ranks);

/// A campaign over all ranks. On rank 0: the Campaign of all runs in index order with its
/// statistics (or, when stopped, of the longest finished prefix: partial = true), `prediction`
/// included; on the other ranks: a Campaign without results (its numbers mean nothing).
/// `progress` is called on rank 0 with its own share (done, total of rank 0). `stop_signal`
/// receives the signal that stopped the campaign (0 = none), on every rank. Under MPI (one rank
/// too) each rank computes its share on a thread of its own while the main thread polls for a stop:
/// a stop takes the runs finished so far at once (within ~20 ms), the batch in flight is left
/// to its thread (see end_interrupted).
Campaign run_campaign(const Scenario& nominal, const CampaignOptions& options,
                      const ProgressCallback& progress, int* stop_signal);

/// Gathers (index, text) pairs of every rank to rank 0, sorted by index there (empty elsewhere).
std::vector<std::pair<long, std::string>> gather_texts(
    const std::vector<std::pair<long, std::string>>& local);

/// Rank 0's value on every rank.
int broadcast_int(int value);

}  // namespace sinsalign::mpi
