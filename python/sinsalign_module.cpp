// The Python module `sinsalign` (issue 14, docs/python.md): the CLI's commands as functions that
// take a scenario as a TOML path or a dict and return what the CLI writes, as Python objects.
//
// Every result is built by the same C++ as the CLI's (io::alignment_json, io::montecarlo_json,
// the one run path run_pipeline), dumped by nlohmann with round-trip precision and read back
// with Python's json module, so the numbers are the CLI's bit for bit.
//
// Long calls run with the GIL released in the calling thread. Every 4096 ticks (or at each
// progress report of a Monte Carlo campaign, about every 0.2 s) the work checks whether 50 ms
// have passed since the last look; if so it takes the GIL for a moment and calls
// PyErr_CheckSignals(). A pending KeyboardInterrupt stops the work with a C++ exception that
// unwinds it cleanly; the Python error is then raised once the GIL is back.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "io/check_report.hpp"
#include "io/errors.hpp"
#include "io/log_checks.hpp"
#include "io/montecarlo_report.hpp"
#include "io/noise_report.hpp"
#include "io/paired_report.hpp"
#include "io/report.hpp"
#include "io/scenario_toml.hpp"
#include "io/sensor_log.hpp"
#include "io/sweep.hpp"
#include "sinsalign/estimator/log_checks.hpp"
#include "sinsalign/estimator/methods/registry.hpp"
#include "sinsalign/sim/dispersion.hpp"
#include "sinsalign/sim/montecarlo.hpp"
#include "sinsalign/sim/simulation.hpp"

#ifndef SINSALIGN_VERSION
#define SINSALIGN_VERSION "0.0.0"
#endif

namespace py = pybind11;
using namespace sinsalign;

namespace {

// --- interruption ------------------------------------------------------------------------------

/// Thrown through the C++ work when Ctrl-C was seen; the Python error is already set.
struct Interrupted {};

/// Looks for a pending signal at most every 50 ms; called with the GIL released.
class SignalPoll {
  public:
    /// Throws Interrupted when a signal handler raised (KeyboardInterrupt for SIGINT).
    void check() {
        const auto now = std::chrono::steady_clock::now();
        if (now < next_) return;
        next_ = now + std::chrono::milliseconds(50);
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) throw Interrupted{};
    }

  private:
    std::chrono::steady_clock::time_point next_ =
        std::chrono::steady_clock::now() + std::chrono::milliseconds(50);
};

/// Runs f(poll) with the GIL released; a Ctrl-C seen by the poll becomes the Python exception.
template <class F>
auto without_gil(F&& f) {
    SignalPoll poll;
    bool interrupted = false;
    decltype(f(poll)) result{};
    {
        py::gil_scoped_release release;
        try {
            result = f(poll);
        } catch (const Interrupted&) {
            interrupted = true;
        }
    }
    if (interrupted) throw py::error_already_set();
    return result;
}

/// A reading source that looks for Ctrl-C every 4096 ticks.
template <class Source>
class Polled final : public ReadingSource {
  public:
    Polled(Source& inner, SignalPoll& poll) : inner_(inner), poll_(poll) {}
    bool next(Array6& cumulative) override {
        if ((++n_ & 4095) == 0) poll_.check();
        return inner_.next(cumulative);
    }

  private:
    Source& inner_;
    SignalPoll& poll_;
    long n_ = 0;
};

// --- dict -> TOML text ---------------------------------------------------------------------------

bool is_bare_key(const std::string& k) {
    if (k.empty()) return false;
    for (char c : k)
        if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
              c == '_' || c == '-'))
            return false;
    return true;
}

void emit_string(std::string& out, const std::string& s) {
    out += '"';
    for (unsigned char c : s) {
        switch (c) {
            case '"':
                out += "\\\"";
                break;
            case '\\':
                out += "\\\\";
                break;
            case '\n':
                out += "\\n";
                break;
            case '\t':
                out += "\\t";
                break;
            case '\r':
                out += "\\r";
                break;
            default:
                if (c < 0x20 || c == 0x7f) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", c);
                    out += buf;
                } else {
                    out += static_cast<char>(c);
                }
        }
    }
    out += '"';
}

void emit_key(std::string& out, const std::string& k) {
    if (is_bare_key(k))
        out += k;
    else
        emit_string(out, k);
}

std::string key_of(py::handle k, const std::string& where) {
    if (!PyUnicode_Check(k.ptr()))
        throw py::value_error("<dict>: " + where + "key " + py::repr(k).cast<std::string>() +
                              ": keys must be strings");
    return k.cast<std::string>();
}

bool is_mapping(py::handle v) {
    if (PyDict_Check(v.ptr())) return true;
    static PyObject* mapping = [] {
        py::object m = py::module_::import("collections.abc").attr("Mapping");
        return m.release().ptr();  // kept for the life of the process
    }();
    const int r = PyObject_IsInstance(v.ptr(), mapping);
    if (r < 0) throw py::error_already_set();
    return r == 1;
}

/// Deeper than this a dict is not a scenario (it needs 3 levels: table, key, array) but a
/// self-referential container, which would recurse until the stack is gone.
constexpr int kMaxDictDepth = 8;

void emit_value(std::string& out, py::handle v, const std::string& name, int depth);

/// A dict that is no scenario: too deep (a cycle) or its text larger than a scenario file.
void check_dict_growth(const std::string& out, const std::string& name, int depth) {
    if (depth > kMaxDictDepth)
        throw py::value_error("<dict>: " + name + ": nested deeper than " +
                              std::to_string(kMaxDictDepth) +
                              " levels (a self-referential container?); a scenario needs 3");
    if (out.size() > (std::size_t{1} << 20))
        throw py::value_error("<dict>: " + name +
                              ": the scenario's text would be larger than 1 MiB; a scenario is a "
                              "few kB");
}

void emit_inline_table(std::string& out, py::handle v, const std::string& name, int depth) {
    out += '{';
    bool first = true;
    for (auto item :
         py::reinterpret_borrow<py::dict>(py::dict(py::reinterpret_borrow<py::object>(v)))) {
        const std::string k = key_of(item.first, name + ".");
        if (!first) out += ", ";
        first = false;
        emit_key(out, k);
        out += " = ";
        emit_value(out, item.second, name + "." + k, depth + 1);
    }
    out += '}';
}

/// One TOML value: booleans, integers, floats (shortest round trip, nan/inf as TOML spells
/// them), strings, arrays (lists, tuples, numpy arrays), inline tables.
void emit_value(std::string& out, py::handle v, const std::string& name, int depth) {
    check_dict_growth(out, name, depth);
    PyObject* p = v.ptr();
    if (PyBool_Check(p)) {
        out += (p == Py_True) ? "true" : "false";
    } else if (PyLong_Check(p)) {
        out += py::str(v).cast<std::string>();
    } else if (PyFloat_Check(p)) {
        const double d = PyFloat_AsDouble(p);
        if (std::isnan(d)) {
            out += "nan";
        } else if (std::isinf(d)) {
            out += d > 0 ? "inf" : "-inf";
        } else {
            char buf[40];
            const auto r = std::to_chars(buf, buf + sizeof buf, d);
            std::string s(buf, r.ptr);
            if (s.find_first_of(".e") == std::string::npos) s += ".0";
            out += s;
        }
    } else if (PyUnicode_Check(p)) {
        emit_string(out, v.cast<std::string>());
    } else if (PyList_Check(p) || PyTuple_Check(p)) {
        out += '[';
        const py::sequence seq = py::reinterpret_borrow<py::sequence>(v);
        for (std::size_t i = 0; i < seq.size(); ++i) {
            if (i > 0) out += ", ";
            emit_value(out, seq[i], name + "[" + std::to_string(i) + "]", depth + 1);
        }
        out += ']';
    } else if (is_mapping(v)) {
        emit_inline_table(out, v, name, depth);
    } else if (py::hasattr(v, "dtype") && py::hasattr(v, "tolist")) {  // numpy array or scalar
        emit_value(out, v.attr("tolist")(), name, depth + 1);
    } else {
        throw py::value_error("<dict>: " + name + " = " + py::repr(v).cast<std::string>() +
                              ": not a TOML value (expected a number, a boolean, a string, a "
                              "list or a dict)");
    }
}

/// The TOML text of a dict with a scenario file's structure: the values outside any table
/// first (the reader names them), then one [table] per dict value, one key per line.
std::string toml_of_dict(py::handle d) {
    const py::dict root = py::dict(py::reinterpret_borrow<py::object>(d));
    std::string out;
    out.reserve(2048);
    for (auto item : root) {
        if (is_mapping(item.second)) continue;
        const std::string k = key_of(item.first, "");
        emit_key(out, k);
        out += " = ";
        emit_value(out, item.second, k, 1);
        out += '\n';
    }
    for (auto item : root) {
        if (!is_mapping(item.second)) continue;
        const std::string t = key_of(item.first, "");
        out += '[';
        emit_key(out, t);
        out += "]\n";
        for (auto kv : py::dict(py::reinterpret_borrow<py::object>(item.second))) {
            const std::string k = key_of(kv.first, t + ".");
            emit_key(out, k);
            out += " = ";
            emit_value(out, kv.second, t + "." + k, 2);
            out += '\n';
        }
    }
    return out;
}

// --- arguments
// ------------------------------------------------------------------------------------

struct Loaded {
    Scenario s;
    std::string name;  ///< the path as given, or "<dict>"
};

/// A scenario from a path (str, bytes, os.PathLike) or a dict; io::InputError -> ValueError.
Loaded load(py::handle scenario) {
    if (is_mapping(scenario)) {
        const std::string text = toml_of_dict(scenario);
        return {io::parse_scenario(text, "<dict>"), "<dict>"};
    }
    if (PyUnicode_Check(scenario.ptr()) || PyBytes_Check(scenario.ptr()) ||
        py::hasattr(scenario, "__fspath__")) {
        const std::string path =
            py::module_::import("os").attr("fsdecode")(scenario).cast<std::string>();
        return {io::load_scenario(path), path};
    }
    throw py::type_error(
        "scenario: expected a path to a TOML file (str or os.PathLike) or a dict "
        "with the TOML's structure, got " +
        py::repr(py::type::handle_of(scenario)).cast<std::string>());
}

/// A seed as the CLI's parse_seed takes it: an integer in [0, 2^64 − 1]; `what` names it.
std::uint64_t to_seed(py::handle seed, const std::string& what) {
    const std::string shown = py::str(seed).cast<std::string>();
    const std::string msg =
        what + " " + shown + ": must be a decimal integer in [0, 18446744073709551615]";
    if (PyBool_Check(seed.ptr()) || !PyIndex_Check(seed.ptr())) throw io::InputError(msg);
    py::object i = py::reinterpret_steal<py::object>(PyNumber_Index(seed.ptr()));
    if (!i) throw py::error_already_set();
    const unsigned long long v = PyLong_AsUnsignedLongLong(i.ptr());
    if (v == static_cast<unsigned long long>(-1) && PyErr_Occurred()) {
        PyErr_Clear();
        throw io::InputError(msg);
    }
    return static_cast<std::uint64_t>(v);
}

/// An integer argument in [lo, hi] with the CLI's message "what V: must be a decimal integer in
/// [lo, hi]..." (cli::parse_integer).
long to_long(py::handle v, const std::string& what, long lo, long hi,
             const std::string& tail = "") {
    const std::string msg = what + " " + py::str(v).cast<std::string>() +
                            ": must be a decimal integer in [" + std::to_string(lo) + ", " +
                            std::to_string(hi) + "]" + tail;
    if (PyBool_Check(v.ptr()) || !PyIndex_Check(v.ptr())) throw io::InputError(msg);
    py::object i = py::reinterpret_steal<py::object>(PyNumber_Index(v.ptr()));
    if (!i) throw py::error_already_set();
    int overflow = 0;
    const long long x = PyLong_AsLongLongAndOverflow(i.ptr(), &overflow);
    if (overflow != 0 || x < lo || x > hi) throw io::InputError(msg);
    return static_cast<long>(x);
}

/// The run options of align/simulate: the CLI's run_options() on Python arguments (--run K
/// replaces the scenario by run K's dispersed values).
RunOptions run_options(Scenario& s, const std::string& method, py::handle seed, py::handle run,
                       bool history) {
    RunOptions o;
    o.method = method;
    o.seed = to_seed(seed, "--seed");
    o.keep_history = history;
    if (!run.is_none()) {
        o.run_index = to_long(run, "--run", 0, 10000000);
        Rng rng(run_stream_seed(o.seed, static_cast<std::uint64_t>(o.run_index)));
        s = apply_dispersion(s, sample_dispersion(s, rng), o.seed, o.run_index);
    }
    return o;
}

void check_method(const std::string& method, const Scenario& s) {
    if (!is_method(method)) (void)make_method(method, s.config(), s.site());  // throws its message
}

// --- results
// --------------------------------------------------------------------------------------

py::object json_loads(const std::string& text) {
    return py::module_::import("json").attr("loads")(py::str(text));
}

/// The 20 Hz history as numpy arrays: t_s (N,), chi, chi_f, mean, rate (N, 6).
py::dict history_arrays(const std::vector<HistoryRow>& rows) {
    const auto n = static_cast<py::ssize_t>(rows.size());
    py::array_t<double> t({n});
    py::array_t<double> chi({n, py::ssize_t{6}}), chi_f({n, py::ssize_t{6}}),
        mean({n, py::ssize_t{6}}), rate({n, py::ssize_t{6}});
    double* pt = t.mutable_data();
    double *pc = chi.mutable_data(), *pf = chi_f.mutable_data(), *pm = mean.mutable_data(),
           *pr = rate.mutable_data();
    for (py::ssize_t i = 0; i < n; ++i) {
        const HistoryRow& r = rows[static_cast<std::size_t>(i)];
        pt[i] = r.t_s;
        for (int j = 0; j < 6; ++j) {
            pc[6 * i + j] = r.chi[j];
            pf[6 * i + j] = r.chi_f[j];
            pm[6 * i + j] = r.mean[j];
            pr[6 * i + j] = r.rate[j];
        }
    }
    py::dict d;
    d["t_s"] = t;
    d["chi"] = chi;
    d["chi_f"] = chi_f;
    d["mean"] = mean;
    d["rate"] = rate;
    return d;
}

/// What the C++ side of an alignment hands back: the JSON text and, if kept, the history.
struct AlignOut {
    std::string json;
    std::vector<HistoryRow> history;
};

AlignOut finish(const Scenario& s, AlignmentRun& run, const std::string& name) {
    auto j = io::alignment_json(s, run, true);
    j["scenario_file"] = name;
    return {j.dump(), std::move(run.history)};
}

py::object to_python(AlignOut&& out, bool history) {
    py::object d = json_loads(out.json);
    if (history) d["history"] = history_arrays(out.history);
    return d;
}

/// The time of tick n, n·T1, as the raw log writes it (the closest double to the decimal number
/// when T1 is 1/R for a whole R).
double tick_time(long n, double t1_s) {
    const double r = std::round(1.0 / t1_s);
    if (r >= 1.0 && std::abs(r * t1_s - 1.0) < 1e-12) return static_cast<double>(n) / r;
    return static_cast<double>(n) * t1_s;
}

std::string num(double v) {
    char buf[40];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

// --- align_increments: the arrays of a log, with the checks of `align --data` ------------------

/// A ReadingSource over increment arrays: each row checked (time n·T1 to within 1e-6·T1, finite
/// values) and summed like IncrementSum does for a log of the increments format.
class ArraySource final : public ReadingSource {
  public:
    /// `axes`: the scenario's [imu] mapping (body axis i = sign[i] × array column axis[i]), as
    /// the imu-text and psins readers apply it; the identity without [imu].
    ArraySource(const double* t, const double* dth, const double* dv, long rows, double t1_s,
                const ImuAxes& axes)
        : t_(t), dth_(dth), dv_(dv), rows_(rows), t1_s_(t1_s), axes_(axes) {}
    bool next(Array6& cumulative) override {
        if (i_ >= rows_) return false;
        const long n = i_ + 1;
        const double t = t_[i_];
        if (!(std::abs(t - static_cast<double>(n) * t1_s_) <= 1e-6 * t1_s_))
            throw io::InputError("t_s[" + std::to_string(i_) + "] = " + num(t) +
                                 ": expected t_s = " + num(tick_time(n, t1_s_)) + " = " +
                                 std::to_string(n) + " * t1_s to within 1e-6 * t1_s (row " +
                                 std::to_string(n) + ", t1_s = " + num(t1_s_) + " s)");
        Array6 inc;
        for (int j = 0; j < 3; ++j) {
            const long c = 3 * i_ + axes_.axis[static_cast<std::size_t>(j)];
            const double sign = axes_.sign[static_cast<std::size_t>(j)];
            inc[j] = sign * dth_[c];
            inc[3 + j] = sign * dv_[c];
        }
        if (!inc.isFinite().all()) {
            for (int j = 0; j < 6; ++j)
                if (!std::isfinite(inc[j]))
                    throw io::InputError(
                        std::string(j < 3 ? "dtheta_rad[" : "dv_mps[") + std::to_string(i_) + ", " +
                        std::to_string(j % 3) + "] = " + num(inc[j]) + ": must be finite (" +
                        (j < 3 ? "rad" : "m/s") + ", row " + std::to_string(n) + ")");
        }
        sum_.add(inc);
        cumulative = sum_.value();
        ++i_;
        return true;
    }

  private:
    const double *t_, *dth_, *dv_;
    long rows_, i_ = 0;
    double t1_s_;
    ImuAxes axes_;
    io::IncrementSum sum_;
};

using DArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// An array argument as C-ordered doubles. Only real numbers are taken: integer and floating
/// dtypes are converted, anything else (bool, complex, str, bytes, object, datetime) is refused
/// by name, never cast (issue 21, F6).
DArray real_array(py::handle obj, const char* name) {
    py::array a = py::array::ensure(obj);
    if (!a) {
        PyErr_Clear();
        throw io::InputError(std::string("align_increments: ") + name +
                             " is not an array of numbers: expected a numpy array of floats");
    }
    const char kind = a.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u')
        throw io::InputError(std::string("align_increments: ") + name + " has dtype " +
                             std::string(py::str(a.dtype())) +
                             ": expected real numbers (a float or integer dtype)");
    DArray d = DArray::ensure(a);
    if (!d) {
        PyErr_Clear();
        throw io::InputError(std::string("align_increments: ") + name +
                             " cannot be read as float64");
    }
    return d;
}

std::string shape_of(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
}

// --- the functions
// ----------------------------------------------------------------------------------

py::object align(py::handle scenario, const std::string& method, py::handle seed, py::handle run,
                 bool history) {
    Loaded L = load(scenario);
    const RunOptions ro = run_options(L.s, method, seed, run, history);
    check_method(method, L.s);
    AlignOut out = without_gil([&](SignalPoll& poll) {
        const Scenario& s = L.s;
        AlignmentRun r = static_run(s);
        SimulatedSource sim(make_sensors(s, r.truth, ro.seed, ro.run_index));
        Polled<SimulatedSource> source(sim, poll);
        Aligner aligner(s.config(), ro.method);
        if (ro.keep_history) aligner.keep_history();
        aligner.measure_noise();
        run_pipeline(aligner, source, s.timing.ticks_t1());
        r.filter = aligner.result();
        r.truth_hand_over_q_0_1 = sim.simulator().attitude();
        r.history = aligner.take_history();
        return finish(s, r, L.name);
    });
    return to_python(std::move(out), history);
}

py::dict simulate(py::handle scenario, py::handle seed, py::handle run) {
    Loaded L = load(scenario);
    const RunOptions ro = run_options(L.s, "luenberger", seed, run, false);
    const Scenario& s = L.s;
    const long n = s.timing.ticks_t1();
    py::array_t<double> t({static_cast<py::ssize_t>(n)});
    py::array_t<double> dth({static_cast<py::ssize_t>(n), py::ssize_t{3}});
    py::array_t<double> dv({static_cast<py::ssize_t>(n), py::ssize_t{3}});
    double* pt = t.mutable_data();
    double* pa = dth.mutable_data();
    double* pv = dv.mutable_data();
    without_gil([&](SignalPoll& poll) {
        const StaticTruth truth = static_run(s).truth;
        SensorSimulator sim = make_sensors(s, truth, ro.seed, ro.run_index);
        const Array6 w = sim.nominal_weights();
        PulseCounts prev{};
        for (long i = 0; i < n; ++i) {
            if (((i + 1) & 4095) == 0) poll.check();
            const PulseCounts& c = sim.next();
            pt[i] = tick_time(i + 1, s.timing.sample_period_s);
            for (std::size_t j = 0; j < 3; ++j) {
                pa[3 * i + static_cast<long>(j)] =
                    static_cast<double>(c[j] - prev[j]) * w[static_cast<int>(j)];
                pv[3 * i + static_cast<long>(j)] =
                    static_cast<double>(c[3 + j] - prev[3 + j]) * w[static_cast<int>(3 + j)];
            }
            prev = c;
        }
        return 0;
    });
    py::dict d;
    d["t_s"] = t;
    d["dtheta_rad"] = dth;
    d["dv_mps"] = dv;
    return d;
}

/// The three arrays of align_increments, checked (real dtypes, shapes, the scenario's tick count)
/// and copied with the GIL held: another thread may resize or free the caller's arrays while the
/// alignment runs without the GIL (issue 21, F6).
struct IncrementArrays {
    std::vector<double> t_s, dtheta_rad, dv_mps;
    long rows = 0;
};

IncrementArrays increment_arrays(const Scenario& s, py::handle t_obj, py::handle dth_obj,
                                 py::handle dv_obj) {
    const DArray t = real_array(t_obj, "t_s"), dth = real_array(dth_obj, "dtheta_rad"),
                 dv = real_array(dv_obj, "dv_mps");
    const long ticks = s.timing.ticks_t1();
    const auto rows = static_cast<long>(t.ndim() == 1 ? t.shape(0) : -1);
    if (t.ndim() != 1)
        throw io::InputError("align_increments: t_s has shape " + shape_of(t) + ": expected (N,)");
    const auto expect_n3 = [&](const DArray& a, const char* name) {
        if (a.ndim() != 2 || a.shape(1) != 3 || a.shape(0) != rows)
            throw io::InputError(std::string("align_increments: ") + name + " has shape " +
                                 shape_of(a) +
                                 ": expected (N, 3) with N = len(t_s) = " + std::to_string(rows));
    };
    expect_n3(dth, "dtheta_rad");
    expect_n3(dv, "dv_mps");
    if (rows != ticks)
        throw io::InputError("align_increments: the arrays hold " + std::to_string(rows) +
                             " rows: expected " + std::to_string(ticks) +
                             " rows, up to t_s = timing.duration_s = " + num(s.timing.duration_s) +
                             " s of t1_s = " + num(s.timing.sample_period_s) + " s");
    return {std::vector<double>(t.data(), t.data() + t.size()),
            std::vector<double>(dth.data(), dth.data() + dth.size()),
            std::vector<double>(dv.data(), dv.data() + dv.size()), rows};
}

/// align --data's run on checked arrays: the physics checks of the log on the same readings, a
/// refusal as InputError, the JSON with log_window and log_checks.
AlignOut align_arrays(const Scenario& s, const std::string& name, const IncrementArrays& x,
                      const std::string& method, bool history, SignalPoll& poll) {
    const double* pt = x.t_s.data();
    AlignmentRun r;
    if (s.has_truth) r = static_run(s);
    ArraySource arrays(pt, x.dtheta_rad.data(), x.dv_mps.data(), x.rows, s.timing.sample_period_s,
                       s.imu);
    Polled<ArraySource> polled(arrays, poll);
    // the checks of align --data: with a simulation scenario, against its sensors' means too
    LogChecker checker(s.config(), io::file_log_check_thresholds(), io::scenario_means(s));
    long n = 0;
    io::CheckedSource source(polled, checker, [&n, pt] { return pt[n++]; });
    Aligner aligner(s.config(), method);
    if (history) aligner.keep_history();
    aligner.measure_noise();
    run_pipeline(aligner, source, -1);
    io::LogReport rep;
    rep.format = io::LogFormat::increments;
    rep.checks = checker.finish();
    rep.first_time_s = pt[0];
    rep.last_time_s = pt[x.rows - 1];
    for (const LogFinding& f : rep.checks.findings)
        if (f.severity == Severity::refusal) throw io::InputError("align_increments: " + f.message);
    r.filter = aligner.result();
    r.history = aligner.take_history();
    if (!s.has_truth)
        r.analytic = analytic_alignment(s.site(), rep.checks.mean_specific_force_mps2,
                                        rep.checks.mean_rate_radps);
    auto j = io::alignment_json(s, r, true);
    j["scenario_file"] = name;
    io::LogWindowReport w;  // the arrays are the record, every row of them
    w.from_s = pt[0];
    w.to_s = pt[x.rows - 1];
    w.rows = x.rows;
    j["log_window"] = io::log_window_json(w);
    j["log_checks"] = io::log_checks_json(s, rep);
    return AlignOut{j.dump(), std::move(r.history)};
}

py::object align_increments(py::handle config, py::handle t_obj, py::handle dth_obj,
                            py::handle dv_obj, const std::string& method, bool history) {
    Loaded L = load(config);
    const Scenario& s = L.s;
    check_method(method, s);
    if (s.imu.present && s.imu.rates)
        throw io::InputError(
            "align_increments: the scenario's [imu] rows = \"rates\": the arrays are increments "
            "(dtheta_rad, dv_mps per row); multiply rates by timing.t1_s, or drop rows");
    const IncrementArrays x = increment_arrays(s, t_obj, dth_obj, dv_obj);
    AlignOut out = without_gil(
        [&](SignalPoll& poll) { return align_arrays(s, L.name, x, method, history, poll); });
    return to_python(std::move(out), history);
}

py::object montecarlo(py::handle scenario, py::handle runs, py::handle seed, py::handle threads,
                      const std::string& method) {
    Loaded L = load(scenario);
    const Scenario& s = L.s;
    CampaignOptions co;
    co.seed = to_seed(seed, "montecarlo: --seed");
    co.runs = to_long(runs, "montecarlo: --runs", 1, 10000000);
    co.threads =
        static_cast<int>(to_long(threads, "montecarlo: --threads", 0, 1024, " (0 = all cores)"));
    co.method = method;
    check_method(method, s);
    const std::string text = without_gil([&](SignalPoll& poll) {
        const Campaign c = run_campaign(s, co, [&poll](long, long) { poll.check(); });
        auto j = io::montecarlo_json(s, c);
        j["scenario_file"] = L.name;
        return j.dump();
    });
    return json_loads(text);
}

/// A path argument (str, bytes, os.PathLike) as a string; `what` names it in the TypeError.
std::string path_of(py::handle p, const char* what) {
    if (PyUnicode_Check(p.ptr()) || PyBytes_Check(p.ptr()) || py::hasattr(p, "__fspath__"))
        return py::module_::import("os").attr("fsdecode")(p).cast<std::string>();
    throw py::type_error(std::string(what) + ": expected a path (str or os.PathLike), got " +
                         py::repr(py::type::handle_of(p)).cast<std::string>());
}

/// The --set specifications of sweep/compare: a list of "KEY=V1,V2,..." strings.
std::vector<std::string> set_specs(py::handle set, const char* what) {
    std::vector<std::string> v;
    if (set.is_none()) return v;
    if (PyUnicode_Check(set.ptr())) return {set.cast<std::string>()};
    for (py::handle h : set) {
        if (!PyUnicode_Check(h.ptr()))
            throw io::InputError(std::string(what) +
                                 ": set: expected strings \"KEY=V1,V2,...\", got " +
                                 py::repr(h).cast<std::string>());
        v.push_back(h.cast<std::string>());
    }
    return v;
}

/// compare(runs=N): every method on the same Monte Carlo runs at each point (compare --runs).
py::object compare_runs(py::handle scenario, py::handle runs_obj, py::handle seed_obj,
                        py::handle threads_obj, py::handle set, bool zip) {
    const long runs =
        to_long(runs_obj, "compare: --runs", 2, kMaxCampaignRuns, " (a spread needs two runs)");
    const std::uint64_t seed = to_seed(seed_obj, "compare: --seed");
    const int threads =
        static_cast<int>(to_long(threads_obj, "compare: --threads", 0, 1024, " (0 = all cores)"));
    const std::vector<std::string> specs = set_specs(set, "compare");
    std::vector<io::EditAxis> axes;
    for (const std::string& spec : specs) axes.push_back(io::parse_edit_axis(spec, "compare"));
    std::vector<io::EditedPoint> edited;
    std::string name;
    if (axes.empty()) {
        Loaded L = load(scenario);
        io::require_truth(L.s, L.name, "be compared over Monte Carlo runs (compare --runs)");
        edited.resize(1);
        edited[0].scenario = std::move(L.s);
        name = L.name;
    } else {  // the points edit the file's text, as the CLI does
        name = path_of(scenario, "compare: scenario (with set=)");
        io::require_truth(io::load_scenario(name), name,
                          "be compared over Monte Carlo runs (compare --runs)");
        edited = io::edited_points(name, axes, zip, "compare");
    }
    const std::string text = without_gil([&](SignalPoll& poll) {
        std::vector<io::PairedPoint> points;
        for (const io::EditedPoint& p : edited) {  // Ctrl-C is seen between points
            poll.check();
            points.push_back(io::run_paired_point(p, method_names(), runs, seed, threads));
        }
        auto j = io::paired_json(points, axes, runs, seed);
        j["scenario_file"] = name;
        return j.dump();
    });
    return json_loads(text);
}

py::object compare(py::handle scenario, py::handle seed, py::handle run, bool history,
                   py::handle runs, py::handle threads, py::handle set, bool zip) {
    if (!runs.is_none()) {
        if (!run.is_none())
            throw io::InputError("compare: --run K replays one run; drop it with --runs");
        if (history)
            throw io::InputError("compare: history applies to one run; drop it with runs=");
        const py::object campaign_seed =
            seed.is_none() ? py::int_(1) : py::reinterpret_borrow<py::object>(seed);
        return compare_runs(scenario, runs, campaign_seed, threads, set, zip);
    }
    if (!set.is_none() || zip) throw io::InputError("compare: set and zip apply to runs=N");
    const py::object run_seed =
        seed.is_none() ? py::int_(0) : py::reinterpret_borrow<py::object>(seed);
    Loaded L = load(scenario);
    const RunOptions ro = run_options(L.s, "luenberger", run_seed, run, history);
    const Scenario& s = L.s;
    std::vector<AlignOut> outs = without_gil([&](SignalPoll& poll) {
        const AlignmentRun base = static_run(s);
        SimulatedSource sim(make_sensors(s, base.truth, ro.seed, ro.run_index));
        Polled<SimulatedSource> source(sim, poll);
        std::vector<Aligner> aligners;
        for (const std::string& m : method_names()) {
            aligners.emplace_back(s.config(), m);
            if (history) aligners.back().keep_history();
            aligners.back().measure_noise();
        }
        // The one run path, fanned out: every method gets the same tick's readings.
        Array6 cumulative;
        const long ticks = s.timing.ticks_t1();
        for (long n = 0; n < ticks && source.next(cumulative); ++n)
            for (Aligner& a : aligners) a.tick(cumulative);
        std::vector<AlignOut> v;
        for (Aligner& a : aligners) {
            AlignmentRun r = base;
            r.filter = a.result();
            r.history = a.take_history();
            v.push_back(finish(s, r, L.name));
        }
        return v;
    });
    py::dict d;
    for (std::size_t i = 0; i < outs.size(); ++i)
        d[py::str(method_names()[i])] = to_python(std::move(outs[i]), history);
    return std::move(d);
}

py::object sweep(py::handle scenario, py::handle set, bool zip, py::handle runs, py::handle seed,
                 py::handle threads, const std::string& method) {
    io::SweepOptions o;
    o.file = path_of(scenario, "sweep: scenario");
    o.axes = io::sweep_axes(set_specs(set, "sweep"));
    if (o.axes.empty()) throw io::InputError("sweep: set: give at least one \"KEY=V1,V2,...\"");
    o.zip = zip;
    o.runs = to_long(runs, "sweep: --runs", 0, kMaxCampaignRuns, " (0 = one run per point)");
    o.seed = to_seed(seed, "sweep: --seed");
    o.threads = static_cast<int>(to_long(threads, "sweep: --threads", 0, 1024, " (0 = all cores)"));
    o.method = method;
    check_method(method, io::load_scenario(o.file));
    const std::string text = without_gil([&](SignalPoll& poll) {
        std::atomic<bool> stop{false};
        // polled on the calling thread; a Ctrl-C stops the workers before their next point
        // (or the campaign after its runs in flight), then becomes KeyboardInterrupt
        const auto progress = [&](long, long) {
            try {
                poll.check();
            } catch (const Interrupted&) {
                stop = true;
            }
        };
        const auto j = io::run_sweep(o, progress, [&stop] { return stop.load(); });
        if (stop) throw Interrupted{};
        return j.dump();
    });
    return json_loads(text);
}

py::object noise(py::handle log, py::handle config, const std::string& data_format, double from_s,
                 double to_s, py::handle window) {
    io::NoiseInput in;
    in.log = path_of(log, "noise: log");
    if (!config.is_none()) in.config = path_of(config, "noise: config");
    in.format = io::parse_log_format(data_format);
    in.from_s = from_s;
    in.to_s = to_s;
    if (!window.is_none()) {
        const std::string w = py::str(window).cast<std::string>();
        if (w != "auto")
            throw io::InputError("noise: window = " + w +
                                 ": allowed: \"auto\" (the longest static stretch) or None");
        in.auto_window = true;
    }
    const std::string text =
        without_gil([&](SignalPoll&) { return io::noise_json(io::measure_noise(in)).dump(); });
    return json_loads(text);
}

py::dict check(py::handle scenario) {
    const Loaded L = load(scenario);
    py::dict d;
    d["scenario_file"] = L.name;
    d["valid"] = true;
    d["summary"] = io::check_summary(L.s);
    py::list lines;
    for (const std::string& l : io::check_set_up_lines(L.s))
        lines.append(l.size() > 2 && l.compare(0, 2, "  ") == 0 ? l.substr(2) : l);
    d["set_up"] = lines;
    const ResolvedTimeLine t = resolve_time_line(L.s.observer, L.s.timing);
    py::dict tl;
    tl["filter_start_s"] = t.filter_start_s;
    tl["coarse_from_s"] = t.coarse_from_s;
    tl["start_s"] = t.start_s;
    d["observer_time_line"] = tl;
    return d;
}

/// frame(result): a result's table as a pandas DataFrame.
py::object frame(py::handle result) {
    py::object pd;
    try {
        pd = py::module_::import("pandas");
    } catch (py::error_already_set&) {
        throw py::import_error("frame: needs pandas (Debian: apt-get install python3-pandas)");
    }
    if (!is_mapping(result))
        throw py::type_error("frame: expected a result dict of align, compare, sweep or noise");
    py::dict r = py::reinterpret_borrow<py::dict>(result);
    if (r.contains("history")) {  // align(..., history=True): one row per T step
        py::dict h = r["history"];
        py::dict cols;
        cols["t_s"] = h["t_s"];
        static const char* est[6] = {"alpha_x_rad",  "alpha_y_rad",  "alpha_z_rad",
                                     "eps_x5_radps", "eps_y5_radps", "delta_ay0_mps2"};
        static const char* rate[6] = {"omega_x_radps", "omega_y_radps", "omega_z_radps",
                                      "a_x_mps2",      "a_y_mps2",      "a_z_mps2"};
        for (const char* part : {"chi", "chi_f", "mean"})
            for (int j = 0; j < 6; ++j)
                cols[py::str(std::string(part) + "." + est[j])] = h[part].attr("__getitem__")(
                    py::make_tuple(py::slice(py::none(), py::none(), py::none()), j));
        for (int j = 0; j < 6; ++j)
            cols[py::str(std::string("rate.") + rate[j])] = h["rate"].attr("__getitem__")(
                py::make_tuple(py::slice(py::none(), py::none(), py::none()), j));
        return pd.attr("DataFrame")(cols);
    }
    if (r.contains("points"))  // sweep, compare(runs=): one row per point (per method)
        return pd.attr("json_normalize")(r["points"]);
    if (r.contains("command") && py::str(r["command"]).cast<std::string>() == "noise") {
        py::dict cols;  // one row per cluster time; each triad's curves share its taus
        for (const char* triad : {"gyro", "accel"}) {
            py::dict c = r[triad]["curves"];
            cols[py::str(std::string(triad) + ".tau_s")] = c["tau_s"];
            for (const char* ax : {"x", "y", "z"})
                cols[py::str(std::string(triad) + ".adev." + ax)] = c["adev"][ax];
        }
        return pd.attr("DataFrame")(cols);
    }
    throw io::InputError(
        "frame: no table in this result: expected align(..., history=True), sweep(), "
        "compare(runs=N) or noise()");
}

/// For the overhead measurement (python/bench_overhead.py): the seconds of each of `repeats`
/// plain C++ alignments of a scenario file as the CLI does them (load_scenario,
/// simulate_alignment, alignment_json, dump), with the GIL released.
std::vector<double> cpp_align_seconds(const std::string& path, int repeats) {
    py::gil_scoped_release release;
    std::vector<double> out;
    for (int i = 0; i < repeats; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        const Scenario s = io::load_scenario(path);
        AlignmentRun run = simulate_alignment(s);
        auto j = io::alignment_json(s, run, true);
        j["scenario_file"] = path;
        const std::string text = j.dump();
        out.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        if (text.empty()) out.back() = -1.0;
    }
    return out;
}

}  // namespace

namespace {

/// align(), simulate(), methods() and the overhead probe.
void def_alignment(py::module_& m) {
    m.def("_cpp_align_seconds", &cpp_align_seconds, py::arg("path"), py::arg("repeats"),
          "internal: timings of the plain C++ alignment of a file (python/bench_overhead.py)");

    m.def(
        "methods", [] { return method_names(); },
        "methods() -> list[str]\n\n"
        "The registered alignment methods, in the order compare() runs them; the first\n"
        "(luenberger, the seed's observers) is the default of every function.");

    m.def("align", &align, py::arg("scenario"), py::arg("method") = "luenberger",
          py::arg("seed") = 0, py::arg("run") = py::none(), py::arg("history") = false,
          R"(align(scenario, method="luenberger", seed=0, run=None, history=False) -> dict

Simulates the scenario's 1 kHz sensor pulses and aligns on them: `sinsalign align FILE --json`.

scenario: path to a TOML scenario file, or a dict with its structure.
method:   one of methods().
seed:     seed of the random sensor errors and sway, an int in [0, 2**64 - 1].
run:      None, or K in [0, 10**7]: replay run K of the Monte Carlo campaign `seed` (its
          dispersed values and random stream), as `--run K`.
history:  also return the 20 Hz history under "history": numpy arrays t_s (N,) in s and
          chi, chi_f, mean (N, 6) = (alpha_x, alpha_y, alpha_z in rad, eps_x5, eps_y5 in rad/s,
          delta_ay0 in m/s^2) raw (39), smoothed (40) and running mean (42), and rate (N, 6) =
          the 20 Hz outputs of (9) (rad/s, m/s^2).

Returns the JSON document of the CLI as a dict: "site", "truth", "analytic", "filter",
"scenario_file" (the path as given, or "<dict>"). Angles in arcmin, drifts in deg/h,
accelerations in m/s^2; "filter"/"minus_truth" is the estimate minus the truth.
Raises ValueError with the CLI's message for bad input.)");

    m.def("simulate", &simulate, py::arg("scenario"), py::arg("seed") = 0,
          py::arg("run") = py::none(),
          R"(simulate(scenario, seed=0, run=None) -> dict

The 1 kHz sensor stream of the scenario, as `sinsalign simulate FILE --raw LOG --raw-format
increments` writes it: per T1 tick the pulse-count increments times the nominal pulse weights,
in the body (instrument) axes.

Returns {"t_s": (N,) tick times n*T1 in s, "dtheta_rad": (N, 3) gyro angle increments in rad,
"dv_mps": (N, 3) accelerometer velocity increments in m/s}, N = duration_s / t1_s.
seed and run as for align().)");
}

/// The recorded-log functions: align_increments(), noise(), check().
void def_logs(py::module_& m) {
    m.def(
        "align_increments", &align_increments, py::arg("config"), py::arg("t_s"),
        py::arg("dtheta_rad"), py::arg("dv_mps"), py::arg("method") = "luenberger",
        py::arg("history") = false,
        R"(align_increments(config, t_s, dtheta_rad, dv_mps, method="luenberger", history=False) -> dict

Aligns on recorded increments (a real log), as `sinsalign align FILE --data LOG` does for a log of
the increments format: the site, timing and pulse weights come from the scenario `config` (path
or dict), the readings from the arrays.

t_s:        (N,) tick times in s; row i must be (i + 1) * t1_s to within 1e-6 * t1_s.
dtheta_rad: (N, 3) gyro angle increments in rad: body axes, or the IMU's own axes when the
            scenario has [imu] axes (mapped as the imu-text and psins logs are).
dv_mps:     (N, 3) accelerometer velocity increments in m/s, the same axes.
N must be the scenario's ticks (duration_s / t1_s); every value finite. The increments are
summed (Neumaier) into cumulative readings. Returns the dict of align() (truth and analytic
solution from the scenario). Raises ValueError on bad arrays.)");

    m.def("noise", &noise, py::arg("log"), py::arg("config") = py::none(),
          py::arg("data_format") = "auto", py::arg("from_s") = 0.0,
          py::arg("to_s") = std::numeric_limits<double>::infinity(), py::arg("window") = py::none(),
          R"(noise(log, config=None, data_format="auto", from_s=0, to_s=inf, window=None) -> dict

`sinsalign noise LOG [--config FILE] [--from S --to S] [--window auto] --json`: the overlapping
Allan deviation of each channel of a static log and its fitted noise (ARW, VRW, bias
instability, random walks; docs/noise.md). window="auto" takes the longest static stretch (needs
config). frame() makes a DataFrame of the Allan curves.)");

    m.def("check", &check, py::arg("scenario"),
          R"(check(scenario) -> dict

`sinsalign check FILE`: validates the scenario (path or dict; an invalid one raises ValueError
with every problem) and returns {"valid": True, "summary", "set_up": [lines in plain words:
site, rocket axis, what the biases leave, the information bound], "observer_time_line":
{filter_start_s, coarse_from_s, start_s} as resolved}.)");
}

/// montecarlo() and compare().
void def_campaigns(py::module_& m) {
    m.def("montecarlo", &montecarlo, py::arg("scenario"), py::arg("runs"), py::arg("seed"),
          py::arg("threads") = 1, py::arg("method") = "luenberger",
          R"(montecarlo(scenario, runs, seed, threads=1, method="luenberger") -> dict

A Monte Carlo campaign of the scenario's [dispersion] and random sensor errors:
`sinsalign montecarlo FILE --runs N --seed S --json`.

runs:    N in [1, 10**7].
seed:    campaign seed S in [0, 2**64 - 1]; run k depends on (S, k) only.
threads: worker threads in [0, 1024] (0 = all cores); never changes a number.

Returns the summary JSON as a dict (docs/montecarlo.md): "errors" (filter) and
"analytic_errors" as {mean, std, rms, max_abs} per error (alpha_*_arcmin, eps3_*_degph,
delta_ay0_mps2), the predictions and the chain's noise-equivalent times. Ctrl-C stops the
campaign after the runs in progress.)");

    m.def(
        "compare", &compare, py::arg("scenario"), py::arg("seed") = py::none(),
        py::arg("run") = py::none(), py::arg("history") = false, py::arg("runs") = py::none(),
        py::arg("threads") = 0, py::arg("set") = py::none(), py::arg("zip") = false,
        R"(compare(scenario, seed=0, run=None, history=False, runs=None, threads=0, set=None, zip=False) -> dict

Without runs: every method of methods() on the same simulated pulses (one simulation, one pass).
Returns {method: the dict of align(scenario, method, seed, run, history)}; with history=True
each holds "history" (numpy arrays t_s, chi, chi_f, mean, rate; see align()).

With runs=N (`sinsalign compare FILE --runs N --seed S [--set ...] [--zip]`): every method on the
same N Monte Carlo runs (seed defaults to 1), at each point of `set` (a list of
"KEY=V1,V2,..."; the grid, or the i-th values together with zip=True; scenario must then be a
path). Returns the JSON of compare --runs: "points", each with every method's heading, pitch and
roll spread, its 95 % interval and its own prediction, the best method and the paired
differences. frame() makes a DataFrame of the points. Ctrl-C is seen between points.)");
}

/// sweep() and frame().
void def_studies(py::module_& m) {
    m.def("sweep", &sweep, py::arg("scenario"), py::arg("set"), py::arg("zip") = false,
          py::arg("runs") = 0, py::arg("seed") = 0, py::arg("threads") = 0,
          py::arg("method") = "luenberger",
          R"(sweep(scenario, set, zip=False, runs=0, seed=0, threads=0, method="luenberger") -> dict

`sinsalign sweep FILE --set KEY=V1,V2,... [--zip] [--runs N --seed S] --json`: the scenario file
(a path) edited at every point of the grid of `set` (a list of "KEY=V1,V2,..." strings, or one),
or of the i-th values together (zip=True); at each point one alignment (runs=0) or a campaign of
N runs. Returns the sweep's JSON ("points" ...); frame() makes a DataFrame of it. Ctrl-C stops it
(the points in progress finish) and raises KeyboardInterrupt.)");

    m.def("frame", &frame, py::arg("result"),
          R"(frame(result) -> pandas.DataFrame

The table of a result: align(..., history=True) (one row per T step: t_s, chi.*, chi_f.*, mean.*,
rate.*, SI units), sweep() and compare(runs=N) (one row per point, nested keys flattened with
dots), noise() (the Allan curves: gyro.tau_s, gyro.adev.x ..., accel.*). Needs pandas.)");
}

}  // namespace

PYBIND11_MODULE(sinsalign, m) {
    m.doc() =
        "sinsalign: initial alignment of a strapdown INS of a rocket on an inclined launcher.\n\n"
        "Every function takes a scenario as a path to a TOML file (docs/scenario.md) or as a\n"
        "dict with the TOML's structure (what tomllib.load returns). Invalid input raises\n"
        "ValueError with the CLI's one-line message. Results are the CLI's JSON documents as\n"
        "dicts (units: arcmin, deg/h, m/s^2; docs/cli.md), numbers identical to the CLI's.\n"
        "Long calls release the GIL and stop on Ctrl-C (KeyboardInterrupt). docs/python.md.";
    m.attr("__version__") = SINSALIGN_VERSION;

    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const io::InputError& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        }
    });

    def_alignment(m);
    def_logs(m);
    def_campaigns(m);
    def_studies(m);
}
