#include "mpi/mpi_campaign.hpp"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <type_traits>

#include "io/interrupt.hpp"

#ifdef SINSALIGN_HAVE_MPI
#include <mpi.h>
#endif

namespace sinsalign::mpi {

namespace {

bool g_active = false;
int g_rank = 0;
int g_size = 1;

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
        return root != 0 ? root : any;
    }
#endif
    return m.signal;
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
/// Gathers the finished runs of every rank (each rank's own finished prefix: a run after a gap
/// on one rank lies after that gap in the campaign too) and rebuilds the campaign on rank 0;
/// the other ranks get their own `c` back.
Campaign gather_campaign(const Campaign& c, const CampaignOptions& options) {
    std::vector<char> bytes(c.results.size() * sizeof(PackedRun));
    for (std::size_t k = 0; k < c.results.size(); ++k) {
        const PackedRun p = pack(c.results[k]);
        std::memcpy(bytes.data() + k * sizeof(PackedRun), &p, sizeof p);
    }
    const std::vector<char> all = gather_blocks(bytes, static_cast<int>(sizeof(PackedRun)));
    if (g_rank != 0) return c;
    Campaign out;
    out.seed = options.seed;
    out.method = c.method;
    out.errors_instant = c.errors_instant;
    out.threads = c.threads;
    out.prediction = c.prediction;
    out.requested_runs = options.runs;
    const std::size_t n = all.size() / sizeof(PackedRun);
    out.results.reserve(n);
    for (std::size_t k = 0; k < n; ++k) {
        PackedRun p;
        std::memcpy(&p, all.data() + k * sizeof(PackedRun), sizeof p);
        out.results.push_back(unpack(p));
    }
    std::sort(out.results.begin(), out.results.end(),
              [](const McRun& a, const McRun& b) { return a.index < b.index; });
    long k = 0;
    while (k < static_cast<long>(out.results.size()) &&
           out.results[static_cast<std::size_t>(k)].index == k)
        ++k;
    out.results.resize(static_cast<std::size_t>(k));
    out.runs = k;
    out.partial = k < options.runs;
    out.filter_stats = error_statistics(out.results, false);
    out.analytic_stats = error_statistics(out.results, true);
    // the caller's sink sees the runs in index order as in one process; rank 0 held them all
    // anyway (the gather), so only their copy in `results` is dropped without keep_runs
    if (options.sink)
        for (const McRun& r : out.results) options.sink(r);
    if (!options.keep_runs) std::vector<McRun>().swap(out.results);
    return out;
}
}  // namespace
#endif

Campaign run_campaign(const Scenario& nominal, const CampaignOptions& options,
                      const ProgressCallback& progress, int* stop_signal) {
    StopChannel channel;
    CampaignOptions o = options;
    const bool distributed = g_active && g_size > 1;
    if (distributed) {
        o.indices = rank_indices(options.runs, g_rank, g_size);
        o.predict = g_rank == 0 && options.predict;
        o.keep_runs = true;  // for the gather; rank 0 gives them to the sink in index order
        o.sink = {};
    }
    o.stop = [&channel, user = options.stop] {
        return channel.stop_requested() || (user && user());
    };
    const ProgressCallback poll = [&](long done, long total) {
        channel.poll();
        if (progress && g_rank == 0) progress(done, total);
    };
    Campaign c;
    if (!o.indices.empty() || !distributed) {
        c = sinsalign::run_campaign(nominal, o, poll);
    } else {  // more ranks than batches: this one has nothing to do
        c.seed = o.seed;
        c.method = o.method;
        c.threads = 0;
        if (o.predict) c.prediction = predict_monte_carlo(nominal, o.method, o.seed);
    }
    const int sig = channel.finish();
    if (stop_signal) *stop_signal = sig;
    if (!distributed) return c;
#ifdef SINSALIGN_HAVE_MPI
    return gather_campaign(c, options);
#else
    return c;
#endif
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
