// The parameter sweep (issue 15; one function for the CLI and a binding, issue 22): the grid (or
// zip) of scenario edits, a single run or a Monte Carlo campaign at each point, its JSON document
// and CSV. No command line and no terminal here: `sinsalign sweep` (apps/cli/sweep.cpp) parses
// its options into SweepOptions, adds the MPI ranks, the progress bar and the outputs; a binding
// calls run_sweep. docs/montecarlo.md.
#pragma once

#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "io/scenario_edit.hpp"
#include "sinsalign/sim/montecarlo.hpp"

namespace sinsalign::io {

/// What to sweep: the file, its edited keys, and what runs at each point.
struct SweepOptions {
    std::string file;            ///< the scenario file (its TOML is edited at each point)
    std::vector<EditAxis> axes;  ///< the --set keys (sweep_axes)
    bool zip = false;            ///< the i-th values of every axis together instead of the grid
    long runs = 0;               ///< 0: a single run per point; N: a campaign of N runs
    int threads = 0;             ///< worker threads; 0 = all cores
    std::uint64_t seed = 0;
    std::string method = "luenberger";
};

/// Finished points: (point index, its JSON entry as text).
using SweepEntries = std::vector<std::pair<long, std::string>>;

/// (done, total): points for single runs, runs for campaigns.
using SweepProgress = std::function<void(long done, long total)>;

/// The axes of "KEY=V1,V2,..." specifications; throws InputError for a key given twice.
std::vector<EditAxis> sweep_axes(const std::vector<std::string>& sets);

/// Point p's entry of a single run: the point, its values, the keys moved, the alignment JSON and
/// the filter's and the analytic solution's errors.
nlohmann::ordered_json sweep_run_entry(const EditedPoint& pt, long p, const std::string& method,
                                       std::uint64_t seed);

/// Point p's entry of a campaign: the point, its values, the keys moved and the campaign JSON.
nlohmann::ordered_json sweep_campaign_entry(const EditedPoint& pt, long p, const Campaign& c);

/// A finished point's entry, given in point order (issue 21, F3).
using SweepSink = std::function<void(long point, const nlohmann::ordered_json& entry)>;

/// Single runs of the points `which` (indices into `points`) on `threads` workers (0 = all
/// cores, at most one a point). A worker stops before its next point once `stop()` is true;
/// `poll(done)` is called on the calling thread about every 50 ms while they run. The first
/// exception of a point is rethrown after every worker has finished. The entries go to `sink`
/// in the order of `which` through a reorder buffer (the longest finished prefix of `which`;
/// a worker waits before a point more than 4 × threads ahead), so memory is bounded by the
/// points in flight.
void run_sweep_points(const std::vector<EditedPoint>& points, const std::vector<long>& which,
                      const SweepOptions& o, const std::function<void(long done)>& poll,
                      const std::function<bool()>& stop, const SweepSink& sink);
/// The same, the entries as text (in the order of `which`).
SweepEntries run_sweep_points(const std::vector<EditedPoint>& points,
                              const std::vector<long>& which, const SweepOptions& o,
                              const std::function<void(long done)>& poll,
                              const std::function<bool()>& stop);

/// Runs one point's campaign (sinsalign::run_campaign in one process, mpi::run_campaign over
/// ranks); sets `stop_after` to end the sweep after this point.
using SweepCampaignRunner =
    std::function<Campaign(const Scenario& s, const CampaignOptions& co,
                           const ProgressCallback& progress, bool& stop_after)>;

/// A campaign at each point in order, until one is partial or `stop_after` is set; `agree`
/// makes that decision common (MPI: rank 0's; identity when empty). With `keep` false (another
/// rank than 0) no entry is kept. progress(done, total) counts runs over the whole sweep.
/// With a `sink`, the kept entries go to it (in point order) instead of the result.
SweepEntries run_sweep_campaigns(const std::vector<EditedPoint>& points, const SweepOptions& o,
                                 const SweepCampaignRunner& run, const SweepProgress& progress,
                                 const std::function<bool(bool)>& agree, bool keep,
                                 const SweepSink& sink = {});

/// The sweep's document from the finished entries sorted by point: the longest prefix of
/// finished points (`done` receives its length; partial = true when it is short of them all).
nlohmann::ordered_json sweep_document(const SweepOptions& o, const std::vector<EditedPoint>& points,
                                      const SweepEntries& sorted, long* done = nullptr);

/// One row per point of the document's "points": the swept values, then per error the filter's
/// error and the analytic one (single runs) or the filter's mean and std (campaigns).
void write_sweep_csv(std::ostream& os, const std::vector<EditAxis>& axes,
                     const nlohmann::ordered_json& points, bool campaign);

/// The sweep's document, CSV and table written as the points come (issue 21, F3): each entry
/// given in point order is turned at once into its text in the document, its CSV row and its
/// table line, kept in temporary files (SpillFile) instead of memory; the outputs are then the
/// bytes of sweep_document(...).dump(2), write_sweep_csv and the table made from the whole
/// document, whose head ("partial", "points_done") needs the count known only at the end.
class SweepStream {
  public:
    SweepStream(const SweepOptions& o, const std::vector<EditedPoint>& points);
    /// Point `p` (= done(), the next in order) with its entry.
    void add(long p, const nlohmann::ordered_json& entry);
    long done() const noexcept { return done_; }
    /// sweep_document(o, points, the entries).dump(2), byte for byte.
    void write_json(std::ostream& os);
    /// write_sweep_csv of the same points.
    void write_csv(std::ostream& os);
    /// The table of `sinsalign sweep` (one line per point after the heading).
    void print_table(std::FILE* out);

  private:
    const SweepOptions& o_;
    const std::vector<EditedPoint>& points_;
    bool campaign_;
    long done_ = 0;
    SpillFile json_, csv_, table_;
};

/// The whole sweep in this process (threads, no MPI): every point's scenario validated first,
/// then its runs; `stop()` (may be empty) ends it early, the document then partial.
nlohmann::ordered_json run_sweep(const SweepOptions& o, const SweepProgress& progress = {},
                                 const std::function<bool()>& stop = {});

}  // namespace sinsalign::io
