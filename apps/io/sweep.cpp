#include "io/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "io/errors.hpp"
#include "io/montecarlo_report.hpp"
#include "io/report.hpp"

namespace sinsalign::io {

using nlohmann::ordered_json;

namespace {

ordered_json errors_json(const McErrors& e) {
    ordered_json j;
    for (int i = 0; i < kMcErrorCount; ++i) j[kMcErrorNames[i]] = e[i] * mc_error_unit(i);
    return j;
}

/// An entry's head: the point, its values and the keys moved with them.
ordered_json entry_head(const EditedPoint& pt, long p) {
    ordered_json j;
    j["point"] = p;
    j["set"] = pt.set;
    if (!pt.moved.empty()) j["moved"] = pt.moved;
    return j;
}

/// task(k) for k in [0, n) on `threads` workers pulling k from a counter, each stopping before
/// its next task once stop() is true; poll() on the calling thread every 50 ms while they run.
template <class Task>
void run_pool(std::size_t n, int threads, const Task& task, const std::function<void()>& poll,
              const std::function<bool()>& stop) {
    std::atomic<std::size_t> next{0};
    std::atomic<int> alive{threads};
    const auto worker = [&] {
        for (;;) {
            if (stop && stop()) break;
            const std::size_t k = next.fetch_add(1);
            if (k >= n) break;
            task(k);
        }
        alive.fetch_sub(1);
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    while (alive.load() > 0) {  // the workers stop after their task once stop() is true
        if (poll) poll();
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    for (auto& th : pool) th.join();
}

bool error_set(std::mutex& mutex, const std::exception_ptr& error) {
    std::lock_guard<std::mutex> lock(mutex);
    return error != nullptr;
}

/// The values of each axis as they go into the JSON, from the first point with each value.
void put_axes(ordered_json& doc, const SweepOptions& o, const std::vector<EditedPoint>& points) {
    ordered_json keys = ordered_json::array(), values = ordered_json::object();
    for (const EditAxis& a : o.axes) {
        keys.push_back(a.name);
        ordered_json vs = ordered_json::array();
        for (std::size_t i = 0; i < a.texts.size(); ++i) {
            long p = static_cast<long>(i), stride = 1;  // the first point with value i of a
            if (!o.zip)
                for (std::size_t m = o.axes.size(); m-- > 0;) {
                    if (&o.axes[m] == &a) p = static_cast<long>(i) * stride;
                    stride *= static_cast<long>(o.axes[m].texts.size());
                }
            vs.push_back(points[static_cast<std::size_t>(p)].set[a.name]);
        }
        values[a.name] = vs;
    }
    doc["keys"] = keys;
    if (o.zip) doc["zip"] = true;
    doc["values"] = values;
}

/// The document without its "points" (the last key): what the first `k` of the points give.
ordered_json document_head(const SweepOptions& o, const std::vector<EditedPoint>& points, long k) {
    const long count = static_cast<long>(points.size());
    ordered_json doc;
    doc["scenario_file"] = o.file;
    doc["method"] = o.method;
    doc["seed"] = o.seed;
    if (o.runs > 0) doc["runs"] = o.runs;
    put_axes(doc, o, points);
    doc["points_total"] = count;
    if (k < count) {
        doc["partial"] = true;
        doc["points_done"] = k;
    }
    return doc;
}

void write_csv_header(std::ostream& os, const std::vector<EditAxis>& axes, bool campaign) {
    os << "point";
    for (const EditAxis& a : axes) os << ',' << a.name;
    for (const char* n : kMcErrorNames) {
        if (campaign)
            os << ',' << n << "_mean," << n << "_std";
        else
            os << ',' << n << ",analytic_" << n;
    }
    os << '\n';
}

void write_csv_row(std::ostream& os, const std::vector<EditAxis>& axes, const ordered_json& p,
                   bool campaign) {
    char buf[40];
    const auto put = [&](const ordered_json& v) {
        if (v.is_number()) {
            std::snprintf(buf, sizeof buf, ",%.17g", v.get<double>());
            os << buf;
        } else {
            os << ',' << (v.is_string() ? v.get<std::string>() : v.dump());
        }
    };
    os << p["point"].get<long>();
    for (const EditAxis& a : axes) put(p["set"][a.name]);
    for (const char* n : kMcErrorNames) {
        put(campaign ? p["errors"][n]["mean"] : p["filter_errors"][n]);
        put(campaign ? p["errors"][n]["std"] : p["analytic_errors"][n]);
    }
    os << '\n';
}

/// The table line of one point: its values and the three attitude errors (std for campaigns).
std::string table_line(const ordered_json& p, bool campaign) {
    std::string line = "  " + p["set"].dump() + ":";
    const auto& e = campaign ? p["errors"] : p["filter_errors"];
    char buf[96];
    for (const char* n : {"alpha_x_arcmin", "alpha_y_arcmin", "alpha_z_arcmin"}) {
        const double v = campaign ? e[n]["std"].get<double>() : e[n].get<double>();
        std::snprintf(buf, sizeof buf, " %s%s %.5g", n, campaign ? " std" : "", v);
        line += buf;
    }
    return line + "\n";
}

/// `text` (a value's dump(2)) as it appears `spaces` deeper: every line break indented.
std::string indented(const std::string& text, const std::string& spaces) {
    std::string out;
    out.reserve(text.size() + text.size() / 8);
    for (char ch : text) {
        out += ch;
        if (ch == '\n') out += spaces;  // a JSON string holds no raw line break
    }
    return out;
}

/// Copies everything in `spill` to `os`.
void copy_spill(SpillFile& spill, std::ostream& os) {
    spill.read_all(
        [&](const char* data, std::size_t n) { os.write(data, static_cast<std::streamsize>(n)); });
}

}  // namespace

SweepStream::SweepStream(const SweepOptions& o, const std::vector<EditedPoint>& points)
    : o_(o), points_(points), campaign_(o.runs > 0) {}

void SweepStream::add(long p, const ordered_json& entry) {
    if (p != done_) throw std::logic_error("sweep: point " + std::to_string(p) + " out of order");
    // the entry as sweep_document's dump(2) writes it, as the 4-space-deep element of "points"
    json_.write((done_ == 0 ? "    " : ",\n    ") + indented(entry.dump(2), "    "));
    std::ostringstream row;
    write_csv_row(row, o_.axes, entry, campaign_);
    csv_.write(row.str());
    table_.write(table_line(entry, campaign_));
    ++done_;
}

void SweepStream::write_json(std::ostream& os) {
    std::string head = document_head(o_, points_, done_).dump(2);
    head.resize(head.size() - 2);  // "\n}": "points" follows as the last key
    os << head << ",\n  \"points\": ";
    if (done_ == 0) {
        os << "[]";
    } else {
        os << "[\n";
        copy_spill(json_, os);
        os << "\n  ]";
    }
    os << "\n}\n";
}

void SweepStream::write_csv(std::ostream& os) {
    write_csv_header(os, o_.axes, campaign_);
    copy_spill(csv_, os);
}

void SweepStream::print_table(std::FILE* out) {
    const long count = static_cast<long>(points_.size());
    std::fprintf(out, "sweep: %ld of %ld points%s (%s)\n", done_, count,
                 done_ < count ? " [interrupted]" : "",
                 campaign_ ? ("Monte Carlo, " + std::to_string(o_.runs) + " runs each").c_str()
                           : "single runs");
    std::fflush(out);
    table_.read_all([&](const char* data, std::size_t n) { std::fwrite(data, 1, n, out); });
}

std::vector<EditAxis> sweep_axes(const std::vector<std::string>& sets) {
    std::vector<EditAxis> axes;
    for (const auto& spec : sets) {
        axes.push_back(parse_edit_axis(spec, "sweep"));
        for (std::size_t i = 0; i + 1 < axes.size(); ++i)
            if (axes[i].name == axes.back().name)
                throw InputError("sweep: --set " + axes.back().name + " given twice");
    }
    return axes;
}

ordered_json sweep_run_entry(const EditedPoint& pt, long p, const std::string& method,
                             std::uint64_t seed) {
    RunOptions ro;
    ro.method = method;
    ro.seed = seed;
    const AlignmentRun run = simulate_alignment(pt.scenario, ro);
    ordered_json j = entry_head(pt, p);
    const ordered_json result = alignment_json(pt.scenario, run, true);
    for (const auto& [key, value] : result.items()) j[key] = value;
    j["filter_errors"] = errors_json(filter_errors(run.filter, run.truth, pt.scenario.alpha0_rad));
    j["analytic_errors"] =
        errors_json(analytic_errors(run.analytic, run.truth, pt.scenario.alpha0_rad));
    return j;
}

ordered_json sweep_campaign_entry(const EditedPoint& pt, long p, const Campaign& c) {
    ordered_json j = entry_head(pt, p);
    const ordered_json result = montecarlo_json(pt.scenario, c);
    for (const auto& [key, value] : result.items()) j[key] = value;
    return j;
}

void run_sweep_points(const std::vector<EditedPoint>& points, const std::vector<long>& which,
                      const SweepOptions& o, const std::function<void(long done)>& poll,
                      const std::function<bool()>& stop, const SweepSink& sink) {
    int threads = o.threads > 0
                      ? o.threads
                      : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
    threads =
        static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>(threads, which.size())));
    std::atomic<long> done{0};
    std::mutex mutex;
    std::exception_ptr error;
    OrderedSink<ordered_json> ordered(4L * threads, [&](long k, ordered_json& j) {
        if (sink) sink(which[static_cast<std::size_t>(k)], j);
    });
    const auto task = [&](std::size_t k) {
        const long p = which[k];
        try {
            if (!ordered.acquire(static_cast<long>(k))) return;
            ordered_json j =
                sweep_run_entry(points[static_cast<std::size_t>(p)], p, o.method, o.seed);
            ordered.put(static_cast<long>(k), std::move(j));
        } catch (...) {
            std::lock_guard<std::mutex> lock(mutex);
            if (!error) error = std::current_exception();
            ordered.close();  // no later point may wait for this one
        }
        done.fetch_add(1);
    };
    run_pool(
        which.size(), threads, task,
        [&] {
            if (poll) poll(done.load());
        },
        [&] { return (stop && stop()) || error_set(mutex, error); });
    if (error) std::rethrow_exception(error);
}

SweepEntries run_sweep_points(const std::vector<EditedPoint>& points,
                              const std::vector<long>& which, const SweepOptions& o,
                              const std::function<void(long done)>& poll,
                              const std::function<bool()>& stop) {
    SweepEntries entries;
    run_sweep_points(points, which, o, poll, stop,
                     [&](long p, const ordered_json& j) { entries.emplace_back(p, j.dump()); });
    return entries;
}

SweepEntries run_sweep_campaigns(const std::vector<EditedPoint>& points, const SweepOptions& o,
                                 const SweepCampaignRunner& run, const SweepProgress& progress,
                                 const std::function<bool(bool)>& agree, bool keep,
                                 const SweepSink& sink) {
    SweepEntries entries;
    const long count = static_cast<long>(points.size()), runs = o.runs;
    bool stopped = false;
    for (long p = 0; p < count && !stopped; ++p) {
        const EditedPoint& pt = points[static_cast<std::size_t>(p)];
        CampaignOptions co;
        co.runs = runs;
        co.seed = o.seed;
        co.threads = o.threads;
        co.method = o.method;
        const ProgressCallback each = [&progress, p, runs, count](long d, long total) {
            if (progress) progress(p * runs + (total > 0 ? d * runs / total : d), count * runs);
        };
        bool stop_after = false;
        const Campaign c = run(pt.scenario, co, each, stop_after);
        if (keep && !c.partial) {
            const ordered_json j = sweep_campaign_entry(pt, p, c);
            if (sink)
                sink(p, j);
            else
                entries.emplace_back(p, j.dump());
        }
        stopped = stop_after || c.partial;
        if (agree) stopped = agree(stopped);
    }
    return entries;
}

ordered_json sweep_document(const SweepOptions& o, const std::vector<EditedPoint>& points,
                            const SweepEntries& sorted, long* done) {
    ordered_json list = ordered_json::array();
    long k = 0;  // the longest prefix of finished points
    for (const auto& [p, js] : sorted) {
        if (p != k) break;
        list.push_back(ordered_json::parse(js));
        ++k;
    }
    if (done) *done = k;
    ordered_json doc = document_head(o, points, k);
    doc["points"] = list;
    return doc;
}

void write_sweep_csv(std::ostream& os, const std::vector<EditAxis>& axes,
                     const ordered_json& points, bool campaign) {
    write_csv_header(os, axes, campaign);
    for (const auto& p : points) write_csv_row(os, axes, p, campaign);
}

ordered_json run_sweep(const SweepOptions& o, const SweepProgress& progress,
                       const std::function<bool()>& stop) {
    const std::vector<EditedPoint> points = edited_points(o.file, o.axes, o.zip, "sweep");
    const long count = static_cast<long>(points.size());
    SweepEntries entries;
    if (o.runs > 0) {
        const SweepCampaignRunner run = [&stop](const Scenario& s, const CampaignOptions& co,
                                                const ProgressCallback& each, bool& stop_after) {
            CampaignOptions c = co;
            c.stop = stop;
            Campaign result = run_campaign(s, c, each);
            stop_after = stop && stop();
            return result;
        };
        entries = run_sweep_campaigns(points, o, run, progress, {}, true);
    } else {
        std::vector<long> all(static_cast<std::size_t>(count));
        for (long p = 0; p < count; ++p) all[static_cast<std::size_t>(p)] = p;
        const auto poll = [&](long done) {
            if (progress) progress(done, count);
        };
        entries = run_sweep_points(points, all, o, poll, stop);
        poll(static_cast<long>(entries.size()));  // the workers may end between two polls
    }
    std::sort(entries.begin(), entries.end());
    return sweep_document(o, points, entries);
}

}  // namespace sinsalign::io
