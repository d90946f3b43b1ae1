// `sinsalign sweep FILE --set KEY=V1,V2,... [--set KEY2=...] [--runs N] [--seed S] [--method M]
// [--threads K] [--json OUT] [--csv OUT] [--plot DIR] [-q]` (issue 15): the grid of every
// combination of the values; each point is the single run of the file with those values (what
// `align FILE --seed S` gives on the edited file), or a Monte Carlo campaign with --runs N.
// A KEY is a scenario key as in the TOML file ("site.latitude_deg", "body.alpha0_arcmin[1]" for
// one element of a vector key): the file's TOML table is edited and re-parsed by parse_scenario,
// so every point is validated with the reader's messages, all before the first run.
// Under MPI (mpi_campaign.hpp) single-run points are dealt out to the ranks and a point's
// campaign is spread over them; rank 0 writes. docs/montecarlo.md.
#include <toml++/toml.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common.hpp"
#include "io/errors.hpp"
#include "io/interrupt.hpp"
#include "io/montecarlo_report.hpp"
#include "io/output.hpp"
#include "io/progress.hpp"
#include "io/report.hpp"
#include "io/scenario_toml.hpp"
#include "mpi/mpi_campaign.hpp"
#include "sinsalign/estimator/methods/registry.hpp"
#include "sinsalign/sim/montecarlo.hpp"

namespace sinsalign::cli {

namespace {

using nlohmann::ordered_json;

struct SweepOptions {
    std::string file;
    std::vector<std::string> sets;
    std::string runs = "0";  ///< as given (parse_integer); 0: a single run per point
    std::string threads = "0";
    std::string json, csv, plot;
    bool quiet = false;
    RunChoice run;
};

/// One swept key: the path of tables, the key, an optional element index, its values.
struct Axis {
    std::string name;  ///< as given, e.g. "body.alpha0_arcmin[1]"
    std::vector<std::string> path;
    long element = -1;
    std::vector<std::string> texts;  ///< the values as given
};

Axis parse_axis(const std::string& spec) {
    const auto eq = spec.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 >= spec.size())
        throw io::InputError("sweep: --set " + spec + ": must be KEY=V1,V2,...");
    Axis a;
    a.name = spec.substr(0, eq);
    std::string key = a.name;
    if (key.back() == ']') {
        const auto lb = key.rfind('[');
        const std::string idx =
            lb == std::string::npos ? "" : key.substr(lb + 1, key.size() - lb - 2);
        char* end = nullptr;
        const long v = idx.empty() ? -1 : std::strtol(idx.c_str(), &end, 10);
        if (idx.empty() || *end != '\0' || v < 0)
            throw io::InputError("sweep: --set " + spec + ": the element must be KEY[i], i >= 0");
        a.element = v;
        key = key.substr(0, lb);
    }
    std::stringstream ks(key);
    for (std::string part; std::getline(ks, part, '.');) {
        if (part.empty()) throw io::InputError("sweep: --set " + spec + ": empty part in the key");
        a.path.push_back(part);
    }
    if (a.path.size() < 2)
        throw io::InputError("sweep: --set " + spec +
                             ": the key must name its table, e.g. site.latitude_deg");
    std::stringstream vs(spec.substr(eq + 1));
    for (std::string v; std::getline(vs, v, ',');) {
        if (v.empty()) throw io::InputError("sweep: --set " + spec + ": empty value");
        a.texts.push_back(v);
    }
    if (a.texts.empty()) throw io::InputError("sweep: --set " + spec + ": no values");
    return a;
}

/// A value as TOML: a number, a boolean, a quoted string; anything else a bare string.
toml::table value_node(const std::string& text) {
    try {
        toml::table t = toml::parse("v = " + text);
        if (t.contains("v")) return t;
    } catch (const toml::parse_error&) {
    }
    toml::table t;
    t.insert_or_assign("v", text);
    return t;
}

/// Sets `axis` = `text` in `root`; a float key given an integer stays a float.
void set_value(toml::table& root, const Axis& axis, const std::string& text, ordered_json& set) {
    toml::table* t = &root;
    for (std::size_t i = 0; i + 1 < axis.path.size(); ++i) {
        toml::node* n = t->get(axis.path[i]);
        if (n == nullptr) {
            t->insert_or_assign(axis.path[i], toml::table{});
            n = t->get(axis.path[i]);
        }
        if (!n->is_table())
            throw io::InputError("sweep: --set " + axis.name + ": " + axis.path[i] +
                                 " is not a table");
        t = n->as_table();
    }
    const std::string& key = axis.path.back();
    toml::table v = value_node(text);
    toml::node& value = *v.get("v");
    toml::node* target = t->get(key);
    toml::node* old = target;
    if (axis.element >= 0) {
        toml::array* arr = target != nullptr ? target->as_array() : nullptr;
        if (arr == nullptr || static_cast<std::size_t>(axis.element) >= arr->size())
            throw io::InputError("sweep: --set " + axis.name + ": the file has no element " +
                                 std::to_string(axis.element) + " of " + key);
        old = arr->get(static_cast<std::size_t>(axis.element));
    }
    const bool to_float = old != nullptr && old->is_floating_point() && value.is_integer();
    // the value as it goes into the JSON `set`
    if (to_float || value.is_floating_point()) {
        const double d = to_float ? static_cast<double>(value.as_integer()->get())
                                  : value.as_floating_point()->get();
        set[axis.name] = d;
        if (axis.element >= 0)
            target->as_array()->replace(target->as_array()->begin() + axis.element, d);
        else
            t->insert_or_assign(key, d);
        return;
    }
    if (value.is_integer())
        set[axis.name] = value.as_integer()->get();
    else if (value.is_boolean())
        set[axis.name] = value.as_boolean()->get();
    else if (value.is_string())
        set[axis.name] = value.as_string()->get();
    else
        set[axis.name] = text;
    if (axis.element >= 0)
        value.visit([&](auto&& node) {
            target->as_array()->replace(target->as_array()->begin() + axis.element, node);
        });
    else
        value.visit([&](auto&& node) { t->insert_or_assign(key, node); });
}

struct Point {
    ordered_json set;
    Scenario scenario;
};

std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

ordered_json errors_json(const McErrors& e) {
    ordered_json j;
    for (int i = 0; i < kMcErrorCount; ++i) j[io::kMcErrorNames[i]] = e[i] * io::mc_error_unit(i);
    return j;
}

/// One row per point: the swept values, then per error the filter's error (single runs) or
/// the filter's mean and std (campaigns).
void write_sweep_csv(std::ostream& os, const std::vector<Axis>& axes, const ordered_json& points,
                     bool campaign) {
    os << "point";
    for (const Axis& a : axes) os << ',' << a.name;
    for (const char* n : io::kMcErrorNames) {
        if (campaign)
            os << ',' << n << "_mean," << n << "_std";
        else
            os << ',' << n << ",analytic_" << n;
    }
    os << '\n';
    char buf[40];
    const auto put = [&](const ordered_json& v) {
        if (v.is_number()) {
            std::snprintf(buf, sizeof buf, ",%.17g", v.get<double>());
            os << buf;
        } else {
            os << ',' << (v.is_string() ? v.get<std::string>() : v.dump());
        }
    };
    for (const auto& p : points) {
        os << p["point"].get<long>();
        for (const Axis& a : axes) put(p["set"][a.name]);
        for (const char* n : io::kMcErrorNames) {
            if (campaign) {
                put(p["errors"][n]["mean"]);
                put(p["errors"][n]["std"]);
            } else {
                put(p["filter_errors"][n]);
                put(p["analytic_errors"][n]);
            }
        }
        os << '\n';
    }
}

int run_sweep(const SweepOptions& o) {
    const Scenario base = io::load_scenario(o.file);  // the file itself, with its own messages
    (void)base;
    if (o.sets.empty()) throw io::InputError("sweep: at least one --set KEY=V1,V2,... is needed");
    const long runs =
        parse_integer(o.runs, "sweep: --runs", 0, kMaxCampaignRuns, " (0 = one run per point)");
    const int threads =
        static_cast<int>(parse_integer(o.threads, "sweep: --threads", 0, 1024, " (0 = all cores)"));
    const std::uint64_t seed = parse_seed(o.run.seed, "sweep: --seed");
    std::vector<Axis> axes;
    for (const auto& spec : o.sets) {
        axes.push_back(parse_axis(spec));
        for (std::size_t i = 0; i + 1 < axes.size(); ++i)
            if (axes[i].name == axes.back().name)
                throw io::InputError("sweep: --set " + axes.back().name + " given twice");
    }
    long count = 1;
    for (const Axis& a : axes) {
        count *= static_cast<long>(a.texts.size());
        if (count > 1000000) throw io::InputError("sweep: more than 10^6 points");
    }
    const std::vector<std::string> inputs = {o.file};
    io::check_output_paths({&o.json, &o.csv}, inputs);
    io::check_output_directory(o.plot, {"sweep.csv", "sweep.json"}, inputs);

    // Every point's scenario, validated before the first run (the first key varies slowest).
    const std::string text = read_text(o.file);
    toml::table root;
    try {
        root = toml::parse(text, std::string_view(o.file));
    } catch (const toml::parse_error& e) {
        throw io::InputError(o.file + ": not TOML: " + std::string(e.description()));
    }
    std::vector<Point> points(static_cast<std::size_t>(count));
    for (long p = 0; p < count; ++p) {
        toml::table t = root;
        ordered_json set = ordered_json::object();
        long rest = p;
        std::vector<std::size_t> choice(axes.size());
        for (std::size_t k = axes.size(); k-- > 0;) {
            choice[k] = static_cast<std::size_t>(rest % static_cast<long>(axes[k].texts.size()));
            rest /= static_cast<long>(axes[k].texts.size());
        }
        std::string label;
        for (std::size_t k = 0; k < axes.size(); ++k) {
            set_value(t, axes[k], axes[k].texts[choice[k]], set);
            label += (k ? ", " : "") + axes[k].name + "=" + axes[k].texts[choice[k]];
        }
        std::ostringstream edited;
        edited << t;
        points[static_cast<std::size_t>(p)].set = set;
        points[static_cast<std::size_t>(p)].scenario =
            io::parse_scenario(edited.str(), o.file + " (sweep point " + label + ")");
    }

    const bool root_rank = mpi::is_root();
    if (!o.plot.empty() && root_rank) io::make_directory(o.plot);
    io::install_interrupt_handlers();
    const bool campaign = runs > 0;
    io::Progress bar("sweep", campaign ? count * runs : count, "runs", o.quiet || !root_rank);

    std::vector<std::pair<long, std::string>> local;  // (point, its JSON) computed here
    int stop_signal = 0;
    bool stopped = false;
    if (!campaign) {
        // single runs: points dealt out to the ranks, then to the threads of each rank
        std::vector<long> mine;
        for (long p = 0; p < count; ++p)
            if (p % mpi::size() == mpi::rank()) mine.push_back(p);
        int threads = threads > 0
                          ? threads
                          : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
        threads =
            static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>(threads, mine.size())));
        mpi::StopChannel channel;
        std::atomic<std::size_t> next{0};
        std::atomic<long> done{0};
        std::mutex mutex;
        std::exception_ptr error;
        const auto worker = [&] {
            for (;;) {
                if (channel.stop_requested()) break;
                const std::size_t k = next.fetch_add(1);
                if (k >= mine.size()) break;
                const long p = mine[k];
                try {
                    const Point& pt = points[static_cast<std::size_t>(p)];
                    RunOptions ro;
                    ro.method = o.run.method;
                    ro.seed = seed;
                    const AlignmentRun run = simulate_alignment(pt.scenario, ro);
                    ordered_json j;
                    j["point"] = p;
                    j["set"] = pt.set;
                    const ordered_json result = io::alignment_json(pt.scenario, run, true);
                    for (const auto& [key, value] : result.items()) j[key] = value;
                    j["filter_errors"] =
                        errors_json(filter_errors(run.filter, run.truth, pt.scenario.alpha0_rad));
                    j["analytic_errors"] = errors_json(
                        analytic_errors(run.analytic, run.truth, pt.scenario.alpha0_rad));
                    std::lock_guard<std::mutex> lock(mutex);
                    local.emplace_back(p, j.dump());
                } catch (...) {
                    std::lock_guard<std::mutex> lock(mutex);
                    if (!error) error = std::current_exception();
                }
                done.fetch_add(1);
            }
        };
        std::atomic<int> alive{threads};
        const auto run_worker = [&] {
            worker();
            alive.fetch_sub(1);
        };
        std::vector<std::thread> pool;
        for (int t = 0; t < threads; ++t) pool.emplace_back(run_worker);
        while (alive.load() > 0) {  // the workers stop after their point once a signal is seen
            channel.poll();
            bar.update(done.load() * count / std::max<long>(1, static_cast<long>(mine.size())));
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        for (auto& th : pool) th.join();
        if (error) std::rethrow_exception(error);
        stop_signal = channel.finish();
    } else {
        for (long p = 0; p < count && !stopped; ++p) {
            const Point& pt = points[static_cast<std::size_t>(p)];
            CampaignOptions co;
            co.runs = runs;
            co.seed = seed;
            co.threads = threads;
            co.method = o.run.method;
            const ProgressCallback progress = [&bar, p, runs = runs](long d, long total) {
                bar.update(p * runs + (total > 0 ? d * runs / total : d));
            };
            int sig = 0;
            const Campaign c = mpi::run_campaign(pt.scenario, co, progress, &sig);
            if (sig != 0) {
                stop_signal = sig;
                stopped = true;
            }
            if (root_rank && !c.partial) {
                ordered_json j;
                j["point"] = p;
                j["set"] = pt.set;
                const ordered_json result = io::montecarlo_json(pt.scenario, c);
                for (const auto& [key, value] : result.items()) j[key] = value;
                local.emplace_back(p, j.dump());
            }
            if (c.partial) stopped = true;
            stopped = mpi::broadcast_int(stopped ? 1 : 0) != 0;
        }
    }
    io::end_interruptible();  // from here a signal removes the outputs' temporary files and ends
    const auto gathered = campaign ? mpi::gather_texts(root_rank ? local : decltype(local){})
                                   : mpi::gather_texts(local);
    if (!root_rank) return mpi::broadcast_int(0);

    ordered_json list = ordered_json::array();
    long k = 0;  // the longest prefix of finished points
    for (const auto& [p, js] : gathered) {
        if (p != k) break;
        list.push_back(ordered_json::parse(js));
        ++k;
    }
    const bool partial = k < count;
    const int status = mpi::broadcast_int(partial ? 128 + (stop_signal != 0 ? stop_signal : 2) : 0);
    bar.finish(campaign ? k * runs : k, partial);

    ordered_json doc;
    doc["scenario_file"] = o.file;
    doc["method"] = o.run.method;
    doc["seed"] = seed;
    if (campaign) doc["runs"] = runs;
    ordered_json keys = ordered_json::array(), values = ordered_json::object();
    for (const Axis& a : axes) {
        keys.push_back(a.name);
        ordered_json vs = ordered_json::array();
        for (std::size_t i = 0; i < a.texts.size(); ++i) {
            long p = 0, stride = 1;  // the first point with value i of this axis
            for (std::size_t m = axes.size(); m-- > 0;) {
                if (&axes[m] == &a) p = static_cast<long>(i) * stride;
                stride *= static_cast<long>(axes[m].texts.size());
            }
            vs.push_back(points[static_cast<std::size_t>(p)].set[a.name]);
        }
        values[a.name] = vs;
    }
    doc["keys"] = keys;
    doc["values"] = values;
    doc["points_total"] = count;
    if (partial) {
        doc["partial"] = true;
        doc["points_done"] = k;
    }
    doc["points"] = list;

    if (!o.quiet && o.json != "-") {
        std::printf("sweep: %ld of %ld points%s (%s)\n", k, count, partial ? " [interrupted]" : "",
                    campaign ? ("Monte Carlo, " + std::to_string(runs) + " runs each").c_str()
                             : "single runs");
        for (const auto& p : list) {
            std::printf("  %s:", p["set"].dump().c_str());
            const auto& e = campaign ? p["errors"] : p["filter_errors"];
            for (const char* n : {"alpha_x_arcmin", "alpha_y_arcmin", "alpha_z_arcmin"}) {
                const double v = campaign ? e[n]["std"].get<double>() : e[n].get<double>();
                std::printf(" %s%s %.5g", n, campaign ? " std" : "", v);
            }
            std::printf("\n");
        }
    }
    const auto csv = [&](std::ostream& os) { write_sweep_csv(os, axes, list, campaign); };
    const auto json = [&](std::ostream& os) { os << doc.dump(2) << '\n'; };
    io::OutputTransaction out;  // every output of the command, or none
    out.forbid_inputs(inputs);
    if (!o.json.empty()) out.add(o.json, json);
    if (!o.csv.empty()) out.add(o.csv, csv);
    if (!o.plot.empty())
        io::plot_with_tool(out, "plot_sweep.py", o.plot, "sweep.csv", csv, "sweep.json", json);
    out.commit();
    return status;
}

}  // namespace

void add_sweep_command(CLI::App& app, Action& action) {
    auto o = std::make_shared<SweepOptions>();
    auto* sw = app.add_subcommand(
        "sweep", "parameter sweep: every combination of --set values, a run or a campaign each");
    sw->add_option("FILE", o->file, "scenario file (TOML)")->required();
    sw->add_option("--set", o->sets,
                   "KEY=V1,V2,...: a scenario key as in the file (site.latitude_deg, "
                   "body.alpha0_arcmin[1] for one element) and its values; repeat for a grid")
        ->required();
    sw->add_option("--runs", o->runs,
                   "a Monte Carlo campaign of N runs per point (default: one run)");
    sw->add_option("--threads", o->threads, "worker threads per process (default 0 = all cores)");
    sw->add_option("--json", o->json, "write the points as JSON ('-' = standard output)");
    sw->add_option("--csv", o->csv, "write one row per point as CSV");
    sw->add_option("--plot", o->plot,
                   "draw the errors against the swept key(s) into this directory");
    sw->add_flag("-q,--quiet", o->quiet, "do not print the table nor the progress");
    add_run_options(sw, o->run, true, false);
    sw->callback([o, &action] { action = [o] { return run_sweep(*o); }; });
}

}  // namespace sinsalign::cli
