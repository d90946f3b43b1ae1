#include "mpi/mpi_campaign.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <type_traits>

#include "io/interrupt.hpp"
#include "sinsalign/estimator/methods/registry.hpp"

#ifdef SINSALIGN_HAVE_MPI
#include <mpi.h>
#endif

namespace sinsalign::mpi {

namespace {

bool g_active = false;
int g_rank = 0;
int g_size = 1;
bool g_stopped = false;  ///< a StopChannel finished with a signal (end_interrupted)

bool launched_by_mpi() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
        if (std::getenv(v) != nullptr) return true;
    const char* force = std::getenv("SINSALIGN_MPI");
    return force != nullptr && std::strcmp(force, "1") == 0;
}

/// One run as bytes: what rank 0 needs to rebuild the McRun exactly.
struct PackedRun {
    std::int64_t index;
    std::uint64_t stream_seed;
    double values[18];
    double filter[kMcErrorCount];
    double analytic[kMcErrorCount];
};
static_assert(std::is_trivially_copyable_v<PackedRun>);

PackedRun pack(const McRun& r) {
    PackedRun p{};
    p.index = r.index;
    p.stream_seed = r.stream_seed;
    const Vec3* v[6] = {&r.values.accel_bias_mps2,   &r.values.gyro_drift_radps,
                        &r.values.accel_scale_error, &r.values.gyro_scale_error,
                        &r.values.alpha0_rad,        &r.values.phase_rad};
    for (int k = 0; k < 6; ++k)
        for (int i = 0; i < 3; ++i) p.values[3 * k + i] = (*v[k])[i];
    for (int i = 0; i < kMcErrorCount; ++i) {
        p.filter[i] = r.filter[i];
        p.analytic[i] = r.analytic[i];
    }
    return p;
}

McRun unpack(const PackedRun& p) {
    McRun r;
    r.index = static_cast<long>(p.index);
    r.stream_seed = p.stream_seed;
    Vec3* v[6] = {&r.values.accel_bias_mps2,   &r.values.gyro_drift_radps,
                  &r.values.accel_scale_error, &r.values.gyro_scale_error,
                  &r.values.alpha0_rad,        &r.values.phase_rad};
    for (int k = 0; k < 6; ++k)
        for (int i = 0; i < 3; ++i) (*v[k])[i] = p.values[3 * k + i];
    for (int i = 0; i < kMcErrorCount; ++i) {
        r.filter[i] = p.filter[i];
        r.analytic[i] = p.analytic[i];
    }
    return r;
}

#ifdef SINSALIGN_HAVE_MPI
constexpr int kTagStop = 1501;

/// Gathers variable-length blocks of `unit` bytes each to rank 0 (counts in units, so that 10^7
/// runs of 256 bytes stay within MPI's int counts).
std::vector<char> gather_blocks(const std::vector<char>& local, int unit) {
    MPI_Datatype type = MPI_BYTE;
    if (unit > 1) {
        MPI_Type_contiguous(unit, MPI_BYTE, &type);
        MPI_Type_commit(&type);
    }
    int n = static_cast<int>(local.size() / static_cast<std::size_t>(unit));
    std::vector<int> counts(static_cast<std::size_t>(g_size)), displs(counts.size());
    MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::vector<char> all;
    if (g_rank == 0) {
        long total = 0;
        for (std::size_t r = 0; r < counts.size(); ++r) {
            displs[r] = static_cast<int>(total);
            total += counts[r];
        }
        all.resize(static_cast<std::size_t>(total) * static_cast<std::size_t>(unit));
    }
    MPI_Gatherv(local.data(), n, type, all.data(), counts.data(), displs.data(), type, 0,
                MPI_COMM_WORLD);
    if (unit > 1) MPI_Type_free(&type);
    return all;
}
#endif

}  // namespace

Session::Session(int& argc, char**& argv) {
#ifdef SINSALIGN_HAVE_MPI
    if (!launched_by_mpi()) return;
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
    MPI_Comm_size(MPI_COMM_WORLD, &g_size);
    g_active = true;
#else
    (void)argc;
    (void)argv;
    (void)&launched_by_mpi;
#endif
}

Session::~Session() {
#ifdef SINSALIGN_HAVE_MPI
    if (g_active) MPI_Finalize();
    g_active = false;
#endif
}

void abort_all(int status) noexcept {
#ifdef SINSALIGN_HAVE_MPI
    if (g_active && g_size > 1) MPI_Abort(MPI_COMM_WORLD, status);
#endif
    (void)status;
}

bool active() noexcept { return g_active; }
int rank() noexcept { return g_rank; }
int size() noexcept { return g_size; }
const char* support() noexcept {
#ifdef SINSALIGN_HAVE_MPI
    return "MPI";
#else
    return "";
#endif
}

// ---------------------------------------------------------------------------------------------

struct StopChannel::Impl {
    std::atomic<bool> stop{false};
    int signal = 0;
#ifdef SINSALIGN_HAVE_MPI
    MPI_Request recv{};
    int recv_buf = 0;
    bool recv_done = false;
    std::vector<MPI_Request> sends;
    int send_buf = 0;
#endif
};

StopChannel::StopChannel() : impl_(new Impl) {
#ifdef SINSALIGN_HAVE_MPI
    if (g_active && g_size > 1 && g_rank != 0)
        MPI_Irecv(&impl_->recv_buf, 1, MPI_INT, 0, kTagStop, MPI_COMM_WORLD, &impl_->recv);
#endif
}

StopChannel::~StopChannel() { delete impl_; }

bool StopChannel::poll() {
    Impl& m = *impl_;
    if (io::interrupted() && m.signal == 0) {
        m.signal = io::interrupt_signal();
        m.stop.store(true);
    }
#ifdef SINSALIGN_HAVE_MPI
    if (g_active && g_size > 1) {
        if (g_rank == 0) {
            if (m.stop.load() && m.sends.empty()) {
                m.send_buf = m.signal;
                m.sends.resize(static_cast<std::size_t>(g_size - 1));
                for (int r = 1; r < g_size; ++r)
                    MPI_Isend(&m.send_buf, 1, MPI_INT, r, kTagStop, MPI_COMM_WORLD,
                              &m.sends[static_cast<std::size_t>(r - 1)]);
            }
        } else if (!m.recv_done) {
            int flag = 0;
            MPI_Test(&m.recv, &flag, MPI_STATUS_IGNORE);
            if (flag != 0) {
                m.recv_done = true;
                if (m.signal == 0) m.signal = m.recv_buf;
                m.stop.store(true);
            }
        }
    }
#endif
    return m.stop.load();
}

bool StopChannel::stop_requested() const noexcept {
    return impl_->stop.load(std::memory_order_relaxed) || io::interrupted();
}

int StopChannel::finish() {
    poll();
    Impl& m = *impl_;
#ifdef SINSALIGN_HAVE_MPI
    if (g_active && g_size > 1) {
        int sent = g_rank == 0 && !m.sends.empty() ? 1 : 0;
        MPI_Bcast(&sent, 1, MPI_INT, 0, MPI_COMM_WORLD);
        if (g_rank == 0) {
            if (!m.sends.empty())
                MPI_Waitall(static_cast<int>(m.sends.size()), m.sends.data(), MPI_STATUSES_IGNORE);
        } else if (!m.recv_done) {
            if (sent != 0) {
                MPI_Wait(&m.recv, MPI_STATUS_IGNORE);
                if (m.signal == 0) m.signal = m.recv_buf;
            } else {
                MPI_Cancel(&m.recv);
                MPI_Wait(&m.recv, MPI_STATUS_IGNORE);
            }
            m.recv_done = true;
        }
        // the first signal any rank saw, the same everywhere
        int local = m.signal, any = 0;
        MPI_Allreduce(&local, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
        int root = m.signal;
        MPI_Bcast(&root, 1, MPI_INT, 0, MPI_COMM_WORLD);
        if (root != 0 || any != 0) g_stopped = true;
        return root != 0 ? root : any;
    }
#endif
    if (m.signal != 0) g_stopped = true;
    return m.signal;
}

int end_interrupted(int status) noexcept {
    if (!(g_active && g_stopped)) return status;
#ifdef SINSALIGN_HAVE_MPI
    // no rank ends before rank 0 has written: a launcher that sees a rank end without finalizing
    // may kill the others
    if (g_size > 1) MPI_Barrier(MPI_COMM_WORLD);
#endif
    std::fflush(nullptr);  // the table and messages (std::cout is synchronised with stdio)
    std::_Exit(status);
}

// ---------------------------------------------------------------------------------------------

std::vector<long> rank_indices(long runs, int r, int ranks) {
    std::vector<long> out;
    if (ranks <= 1) {
        out.resize(static_cast<std::size_t>(runs));
        for (long i = 0; i < runs; ++i) out[static_cast<std::size_t>(i)] = i;
        return out;
    }
    for (long i = 0; i < runs; ++i)
        if ((i / kMcBatchLanes) % ranks == r) out.push_back(i);
    return out;
}

#ifdef SINSALIGN_HAVE_MPI
namespace {

/// This rank's share of a distributed campaign, computed on a thread of its own so that the main
/// thread (the only one that talks MPI) answers a stop at once (issue 21, F9: Open MPI's mpirun
/// forwards SIGTERM and kills the ranks 1 s later, often before the batch in flight is done).
/// The finished runs arrive in this rank's index order (the core's reorder buffer); on a stop the
/// main thread takes the prefix finished so far and leaves the thread to end with its batch.
/// Everything the thread reads is owned here and shared with it, so it may outlive the call.
/// Rank 0 computes the prediction meanwhile on a second thread (it depends on the scenario, the
/// method and the seed alone), so that a stop does not wait for it either.
struct Flight {
    Flight() = default;
    Flight(const Flight&) = delete;
    Flight& operator=(const Flight&) = delete;
    ~Flight() {  // the last owner may be one of the threads themselves, at its very end
        for (std::thread* t : {&thread, &predictor})
            if (t->joinable()) t->detach();
    }
    Scenario nominal;
    CampaignOptions options;
    std::atomic<bool> stop{false};
    std::atomic<long> done{0};
    std::mutex mutex;
    std::condition_variable cv;
    std::vector<PackedRun> runs;  ///< this rank's finished prefix (guarded by mutex)
    bool taken = false;           ///< the main thread took `runs`; later runs are dropped
    bool finished = false;        ///< the thread's campaign returned or threw
    std::exception_ptr error;
    std::thread thread;
    std::thread predictor;  ///< rank 0 only
    McPrediction prediction;
    std::exception_ptr prediction_error;
};

/// Rank 0: the prediction of the campaign, computed meanwhile by the Flight's predictor.
McPrediction take_prediction(Flight& f) {
    f.predictor.join();
    if (f.prediction_error) std::rethrow_exception(f.prediction_error);
    return std::move(f.prediction);
}

/// Starts the share `o` on its thread; `keep` receives its finished runs in index order until
/// the main thread takes them (default: packed into Flight::runs, for the gather).
std::shared_ptr<Flight> launch(const Scenario& nominal, const CampaignOptions& o,
                               std::function<void(const McRun&)> keep = {}) {
    auto f = std::make_shared<Flight>();
    f->nominal = nominal;
    f->options = o;
    Flight* p = f.get();
    f->options.keep_runs = false;  // the sink below keeps them, packed
    f->options.predict = false;    // rank 0 predicts once the prefix is known
    f->options.stop = [p, user = o.stop] {
        return p->stop.load(std::memory_order_relaxed) || io::interrupted() || (user && user());
    };
    if (!keep) keep = [p](const McRun& r) { p->runs.push_back(pack(r)); };
    f->options.sink = [p, keep = std::move(keep)](const McRun& r) {
        std::lock_guard<std::mutex> lock(p->mutex);
        if (!p->taken) keep(r);
    };
    if (g_rank == 0 && o.predict)
        f->predictor = std::thread([f] {
            try {
                f->prediction = predict_monte_carlo(f->nominal, f->options.method, f->options.seed);
            } catch (...) {
                f->prediction_error = std::current_exception();
            }
        });
    f->thread = std::thread([f] {
        std::exception_ptr error;
        try {
            const ProgressCallback progress = [p = f.get()](long d, long) { p->done.store(d); };
            sinsalign::run_campaign(f->nominal, f->options, progress);
        } catch (...) {
            error = std::current_exception();
        }
        std::lock_guard<std::mutex> lock(f->mutex);
        f->error = error;
        f->finished = true;
        f->cv.notify_all();
    });
    return f;
}

/// On the main thread: polls the stop channel (this rank's signal, rank 0's message) and shows
/// rank 0's progress until the share is done or a stop comes, then takes the finished prefix; a
/// thread still in its batch is left to end on its own (it stops before the next one).
std::vector<PackedRun> land(Flight& f, StopChannel& channel, const ProgressCallback& progress,
                            long total) {
    std::unique_lock<std::mutex> lock(f.mutex);
    long reported = -1;
    bool stop = false;
    try {
        while (!f.finished && !stop) {
            f.cv.wait_for(lock, std::chrono::milliseconds(20));
            lock.unlock();
            stop = channel.poll();
            const long d = f.done.load();
            if (progress && g_rank == 0 && d != reported && d < total) progress(d, total);
            reported = d;
            lock.lock();
        }
    } catch (...) {  // from the progress: the thread stops after its batch, on its own
        f.stop.store(true);
        throw;
    }
    f.stop.store(true);
    f.taken = true;
    std::vector<PackedRun> runs = std::move(f.runs);
    const bool finished = f.finished;
    lock.unlock();
    if (finished) {
        f.thread.join();
        if (f.error) std::rethrow_exception(f.error);
    } else {
        f.thread.detach();  // holds its Flight; the rank ends without waiting (end_interrupted)
    }
    const long count = runs.empty() ? f.done.load() : static_cast<long>(runs.size());
    if (progress && g_rank == 0) progress(std::min(count, total), total);
    return runs;
}

constexpr long kGatherWindow = 32768;  ///< run indices per round of the gather (8 MB on rank 0)

/// The accumulators of rank 0's summary while the runs arrive in index order.
struct PrefixSummary {
    PrefixSummary(Campaign& c, const CampaignOptions& o) : out(c), options(o) {}
    Campaign& out;
    const CampaignOptions& options;
    SampleColumns columns{2 * kMcErrorCount};  ///< without keep_runs: as the core's own
    long next = 0;                             ///< the runs 0..next-1 are all in

    /// One window [.., hi) of every rank's runs, in any order: those that continue the prefix
    /// go to the caller's sink and the statistics; false once the prefix has ended.
    bool add(const std::vector<char>& all, long hi) {
        std::vector<PackedRun> runs(all.size() / sizeof(PackedRun));
        if (!runs.empty()) std::memcpy(runs.data(), all.data(), runs.size() * sizeof(PackedRun));
        std::sort(runs.begin(), runs.end(),
                  [](const PackedRun& a, const PackedRun& b) { return a.index < b.index; });
        for (const PackedRun& p : runs) {
            if (p.index != next) return false;  // a gap: the runs after it are dropped
            consume(unpack(p));
        }
        return next == hi;
    }
    /// Run `next`: to the caller's sink (in index order, as in one process) and the statistics.
    void consume(McRun r) {
        if (options.sink) options.sink(r);
        if (options.keep_runs) {
            out.results.push_back(std::move(r));
        } else {
            double row[2 * kMcErrorCount];
            for (int i = 0; i < kMcErrorCount; ++i) {
                row[i] = r.filter[i];
                row[kMcErrorCount + i] = r.analytic[i];
            }
            columns.add(row);
        }
        ++next;
    }
    /// The summary of the runs 0..next-1 (after the last add or consume).
    void finish(const std::function<McPrediction()>& predict) {
        out.runs = next;
        out.partial = next < options.runs;
        statistics();
        // as one process: after the runs, none when no run finished
        if (options.predict && next > 0) out.prediction = predict();
        if (next == 0) out.prediction.source = McPredictionSource::none;
    }
    /// The statistics of the prefix, bit for bit those of the core (kept runs or columns).
    void statistics() {
        if (options.keep_runs) {
            out.filter_stats = error_statistics(out.results, false);
            out.analytic_stats = error_statistics(out.results, true);
            return;
        }
        const std::vector<ErrorStats> st = columns.statistics();
        for (std::size_t i = 0; i < static_cast<std::size_t>(kMcErrorCount); ++i) {
            out.filter_stats[i] = st[i];
            out.analytic_stats[i] = st[kMcErrorCount + i];
        }
    }
};

/// Gathers the finished runs of every rank (each rank's own finished prefix: a run after a gap
/// on one rank lies after that gap in the campaign too) window by window of kGatherWindow run
/// indices, so that rank 0 holds one window of the others' runs at a time, and builds the
/// campaign's summary on rank 0 from `head` (seed, method, threads) and `predict` (called when
/// a run finished); the other ranks get `head` with their own count.
Campaign gather_campaign(const std::vector<PackedRun>& local, Campaign head,
                         const std::function<McPrediction()>& predict,
                         const CampaignOptions& options) {
    Campaign out = std::move(head);
    out.requested_runs = options.runs;
    std::optional<PrefixSummary> sum;
    if (g_rank == 0) sum.emplace(out, options);
    std::size_t at = 0;  // this rank's next run to send (its runs increase by index)
    for (long lo = 0; lo < options.runs; lo += kGatherWindow) {
        const long hi = std::min(options.runs, lo + kGatherWindow);
        const std::size_t from = at;
        while (at < local.size() && local[at].index < hi) ++at;
        std::vector<char> bytes((at - from) * sizeof(PackedRun));
        if (!bytes.empty()) std::memcpy(bytes.data(), local.data() + from, bytes.size());
        const std::vector<char> all = gather_blocks(bytes, static_cast<int>(sizeof(PackedRun)));
        int more = g_rank == 0 && sum->add(all, hi) ? 1 : 0;
        MPI_Bcast(&more, 1, MPI_INT, 0, MPI_COMM_WORLD);
        if (more == 0) break;
    }
    if (g_rank != 0) {
        out.runs = static_cast<long>(local.size());
        return out;
    }
    sum->finish(predict);
    return out;
}

/// What the campaign of this rank's share would report besides its numbers: the core's choice of
/// the thread count (all cores for 0, at most one per batch) and the method's attitude instant.
Campaign campaign_head(const Scenario& nominal, const CampaignOptions& o, long share) {
    Campaign c;
    c.seed = o.seed;
    c.method = o.method;
    c.errors_instant = make_method(o.method, nominal.config(), nominal.site())->attitude_instant();
    const long batch = o.batch == 0 ? kMcBatchLanes : o.batch;
    const long batches = (share + batch - 1) / batch;
    long threads = o.threads;
    if (threads == 0) threads = std::max(1U, std::thread::hardware_concurrency());
    c.threads = static_cast<int>(std::max<long>(1, std::min<long>(threads, batches)));
    if (batches == 0) c.threads = 0;  // more ranks than batches: this one has nothing to do
    return c;
}

/// The campaign over the ranks: each rank's share on a thread (launch), the main thread polling
/// for a stop (land), then the gather to rank 0.
Campaign run_distributed(const Scenario& nominal, const CampaignOptions& options,
                         const ProgressCallback& progress, int* stop_signal) {
    StopChannel channel;
    CampaignOptions o = options;
    o.indices = rank_indices(options.runs, g_rank, g_size);
    o.sink = {};
    const Campaign head = campaign_head(nominal, o, static_cast<long>(o.indices.size()));
    std::vector<PackedRun> local;
    std::shared_ptr<Flight> flight;  // on rank 0 always: it has batch 0
    if (!o.indices.empty()) {
        flight = launch(nominal, o);
        local = land(*flight, channel, progress, static_cast<long>(o.indices.size()));
    }
    const int sig = channel.finish();
    if (stop_signal) *stop_signal = sig;
    const auto predict = [&] { return take_prediction(*flight); };
    Campaign c = gather_campaign(local, head, predict, options);
    if (g_rank != 0) c.partial = sig != 0;
    return c;
}

/// One rank under MPI (mpirun -np 1): the campaign on its thread as over several ranks (a stop
/// does not wait for the batch in flight), its runs streamed in index order into the summary
/// and the caller's sink as the core does, none kept.
Campaign run_solo(const Scenario& nominal, const CampaignOptions& options,
                  const ProgressCallback& progress, int* stop_signal) {
    struct Solo {  // shared with the thread's sink, which stops calling it once the runs are taken
        explicit Solo(const CampaignOptions& o) : options(o), sum(out, options) {}
        Campaign out;
        CampaignOptions options;
        PrefixSummary sum;
    };
    StopChannel channel;
    const auto solo = std::make_shared<Solo>(options);
    solo->out = campaign_head(nominal, options, options.runs);
    solo->out.requested_runs = options.runs;
    CampaignOptions o = options;
    o.sink = {};
    const std::shared_ptr<Flight> flight =
        launch(nominal, o, [solo](const McRun& r) { solo->sum.consume(r); });
    land(*flight, channel, progress, options.runs);
    const int sig = channel.finish();
    if (stop_signal) *stop_signal = sig;
    solo->sum.finish([&] { return take_prediction(*flight); });
    return std::move(solo->out);
}

}  // namespace
#endif

Campaign run_campaign(const Scenario& nominal, const CampaignOptions& options,
                      const ProgressCallback& progress, int* stop_signal) {
#ifdef SINSALIGN_HAVE_MPI
    if (g_active && g_size > 1) return run_distributed(nominal, options, progress, stop_signal);
    if (g_active) return run_solo(nominal, options, progress, stop_signal);
#endif
    // one rank: the core's campaign on this thread, streaming into the caller's sink
    StopChannel channel;
    CampaignOptions o = options;
    o.stop = [&channel, user = options.stop] {
        return channel.stop_requested() || (user && user());
    };
    const ProgressCallback poll = [&](long done, long total) {
        channel.poll();
        if (progress) progress(done, total);
    };
    Campaign c = sinsalign::run_campaign(nominal, o, poll);
    const int sig = channel.finish();
    if (stop_signal) *stop_signal = sig;
    return c;
}

std::vector<std::pair<long, std::string>> gather_texts(
    const std::vector<std::pair<long, std::string>>& local) {
    if (!(g_active && g_size > 1)) {
        auto out = local;
        std::sort(out.begin(), out.end());
        return out;
    }
#ifdef SINSALIGN_HAVE_MPI
    std::vector<char> bytes;
    for (const auto& [index, text] : local) {
        const std::int64_t i = index;
        const std::uint64_t len = text.size();
        const char* pi = reinterpret_cast<const char*>(&i);
        const char* pl = reinterpret_cast<const char*>(&len);
        bytes.insert(bytes.end(), pi, pi + sizeof i);
        bytes.insert(bytes.end(), pl, pl + sizeof len);
        bytes.insert(bytes.end(), text.begin(), text.end());
    }
    const std::vector<char> all = gather_blocks(bytes, 1);
    std::vector<std::pair<long, std::string>> out;
    std::size_t at = 0;
    while (at + 16 <= all.size()) {
        std::int64_t i = 0;
        std::uint64_t len = 0;
        std::memcpy(&i, all.data() + at, sizeof i);
        std::memcpy(&len, all.data() + at + 8, sizeof len);
        at += 16;
        out.emplace_back(static_cast<long>(i), std::string(all.data() + at, len));
        at += len;
    }
    std::sort(out.begin(), out.end());
    return out;
#else
    return local;
#endif
}

int broadcast_int(int value) {
#ifdef SINSALIGN_HAVE_MPI
    if (g_active && g_size > 1) MPI_Bcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD);
#endif
    return value;
}

}  // namespace sinsalign::mpi
