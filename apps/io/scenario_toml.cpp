// The TOML scenario contract (docs/scenario.md). One schema table below lists every table and
// key, its unit, whether it is required and where it goes in the Scenario; the reader walks the
// file against it, converts units once (units.hpp) and collects every problem before throwing.
#include "io/scenario_toml.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "io/scenario_limits.hpp"
#include "io/toml_show.hpp"
#include "sinsalign/units.hpp"

namespace sinsalign::io {

namespace {

using namespace sinsalign::units;

enum class Kind { Number, Vector, Flag };

using NumberSetter = void (*)(Scenario&, double);
using VectorSetter = void (*)(Scenario&, const Vec3&);
using FlagSetter = void (*)(Scenario&, bool);

/// One key of the contract.
struct Field {
    std::string_view key;
    Kind kind = Kind::Number;
    bool required = false;
    std::string_view what;  ///< symbol, unit and range, for "missing key" messages
    std::string_view unit;  ///< unit, for type messages
    NumberSetter number = nullptr;
    VectorSetter vector = nullptr;
    FlagSetter flag = nullptr;
};

Field req_num(std::string_view key, std::string_view what, std::string_view unit, NumberSetter f) {
    return Field{key, Kind::Number, true, what, unit, f, nullptr, nullptr};
}
Field opt_num(std::string_view key, std::string_view what, std::string_view unit, NumberSetter f) {
    return Field{key, Kind::Number, false, what, unit, f, nullptr, nullptr};
}
Field req_vec(std::string_view key, std::string_view what, std::string_view unit, VectorSetter f) {
    return Field{key, Kind::Vector, true, what, unit, nullptr, f, nullptr};
}
Field opt_vec(std::string_view key, std::string_view what, std::string_view unit, VectorSetter f) {
    return Field{key, Kind::Vector, false, what, unit, nullptr, f, nullptr};
}
Field opt_flag(std::string_view key, std::string_view what, FlagSetter f) {
    return Field{key, Kind::Flag, false, what, "true or false", nullptr, nullptr, f};
}

/// One table of the contract.
struct TableSpec {
    std::string_view name;
    bool required = false;
    std::vector<Field> fields;
    void (*on_present)(Scenario&) = nullptr;
};

Vec3 map3(const Vec3& v, double (*f)(double)) { return Vec3(f(v.x()), f(v.y()), f(v.z())); }

const std::vector<TableSpec>& schema() {
    static const std::vector<TableSpec> tables = {
        {"site",
         true,
         {
             req_num("latitude_deg", "phi, geocentric latitude, deg, |phi| <= 80", "deg",
                     [](Scenario& s, double v) { s.latitude_rad = deg_to_rad(v); }),
             req_num("azimuth_deg", "N, launch azimuth from north towards east, deg", "deg",
                     [](Scenario& s, double v) { s.azimuth_rad = deg_to_rad(v); }),
         }},
        {"body",
         true,
         {
             req_vec("alpha0_arcmin", "alpha(0) = (alpha_x, alpha_y, alpha_z), 3 numbers, arcmin",
                     "arcmin",
                     [](Scenario& s, const Vec3& v) { s.alpha0_rad = map3(v, arcmin_to_rad); }),
         }},
        {"accel",
         true,
         {
             req_vec("bias_mps2", "Delta a_1, 3 numbers, m/s^2, |.| < 0.5", "m/s^2",
                     [](Scenario& s, const Vec3& v) { s.accel.bias = v; }),
             req_vec("scale_error", "dK_m^W, 3 numbers, |.| < 0.1", "1",
                     [](Scenario& s, const Vec3& v) { s.accel.scale_error = v; }),
             req_num("quantum_mps", "Delta W_H1, velocity pulse weight, m/s, in (0, 1)", "m/s",
                     [](Scenario& s, double v) { s.accel.quantum = v; }),
             req_vec("disturbance_mps2", "A, 3 numbers, m/s^2, >= 0", "m/s^2",
                     [](Scenario& s, const Vec3& v) { s.accel.disturbance = v; }),
             opt_num(
                 "vrw_mps_rth", "velocity random walk, m/s/sqrt(h), >= 0", "m/s/sqrt(h)",
                 [](Scenario& s, double v) { s.random.accel_vrw_mpsprs = mps_rth_to_mps_rts(v); }),
             opt_num("bias_instability_mps2", "Gauss-Markov sigma, m/s^2, >= 0", "m/s^2",
                     [](Scenario& s, double v) { s.random.accel_bias_instability_mps2 = v; }),
             opt_num("bias_correlation_s", "Gauss-Markov tau, s", "s",
                     [](Scenario& s, double v) { s.random.accel_bias_correlation_s = v; }),
         }},
        {"gyro",
         true,
         {
             req_vec("drift_degph", "epsilon_1, 3 numbers, deg/h, |.| < 100", "deg/h",
                     [](Scenario& s, const Vec3& v) { s.gyro.bias = map3(v, degph_to_radps); }),
             req_vec("scale_error", "dK_m^phi, 3 numbers, |.| < 0.1", "1",
                     [](Scenario& s, const Vec3& v) { s.gyro.scale_error = v; }),
             req_num("quantum_arcsec", "Delta phi_H1, angle pulse weight, arcsec, in (0, 100)",
                     "arcsec", [](Scenario& s, double v) { s.gyro.quantum = arcsec_to_rad(v); }),
             req_vec(
                 "disturbance_degph", "B, 3 numbers, deg/h, >= 0", "deg/h",
                 [](Scenario& s, const Vec3& v) { s.gyro.disturbance = map3(v, degph_to_radps); }),
             opt_num(
                 "arw_deg_rth", "angle random walk, deg/sqrt(h), >= 0", "deg/sqrt(h)",
                 [](Scenario& s, double v) { s.random.gyro_arw_radprs = deg_rth_to_rad_rts(v); }),
             opt_num("bias_instability_degph", "Gauss-Markov sigma, deg/h, >= 0", "deg/h",
                     [](Scenario& s, double v) {
                         s.random.gyro_bias_instability_radps = degph_to_radps(v);
                     }),
             opt_num("bias_correlation_s", "Gauss-Markov tau, s", "s",
                     [](Scenario& s, double v) { s.random.gyro_bias_correlation_s = v; }),
         }},
        {"disturbance",
         true,
         {
             req_num("frequency_hz", "f, Hz, >= 0", "Hz",
                     [](Scenario& s, double v) { s.disturbance_frequency_hz = v; }),
             req_vec(
                 "phase_deg", "Phi, 3 numbers, deg", "deg",
                 [](Scenario& s, const Vec3& v) { s.disturbance_phase_rad = map3(v, deg_to_rad); }),
         }},
        {"timing",
         true,
         {
             req_num("t1_s", "T1, s, > 0", "s", [](Scenario& s, double v) { s.timing.t1_s = v; }),
             req_num("t_s", "T, s, > 0, a whole multiple of t1_s", "s",
                     [](Scenario& s, double v) { s.timing.t_s = v; }),
             req_num("duration_s", "whole alignment, s, a whole multiple of t_s", "s",
                     [](Scenario& s, double v) { s.timing.duration_s = v; }),
             req_num("average_from_s", "start of the averaging window (42), s, < duration_s", "s",
                     [](Scenario& s, double v) { s.timing.average_from_s = v; }),
         }},
        {"earth",
         false,
         {
             opt_num("g_equator_mps2", "g_e, m/s^2", "m/s^2",
                     [](Scenario& s, double v) { s.earth.g_equator_mps2 = v; }),
             opt_num("gravity_beta", "beta", "1",
                     [](Scenario& s, double v) { s.earth.gravity_beta = v; }),
             opt_num("omega_radps", "Omega, rad/s", "rad/s",
                     [](Scenario& s, double v) { s.earth.omega_radps = v; }),
             opt_num("eccentricity_sq", "e^2", "1",
                     [](Scenario& s, double v) { s.earth.eccentricity_sq = v; }),
             opt_num("semi_major_axis_m", "a, m", "m",
                     [](Scenario& s, double v) { s.earth.semi_major_axis_m = v; }),
         }},
        {"filters",
         false,
         {
             opt_num("t1_edge_hz", "edge of the T1 filter (6)-(7), Hz", "Hz",
                     [](Scenario& s, double v) { s.filters.t1.edge_hz = v; }),
             opt_num("t1_ripple_db", "ripple of the T1 filter, dB", "dB",
                     [](Scenario& s, double v) { s.filters.t1.ripple_db = v; }),
             opt_num("t_edge_hz", "edge of the T filter (9)-(10), Hz", "Hz",
                     [](Scenario& s, double v) { s.filters.t.edge_hz = v; }),
             opt_num("t_ripple_db", "ripple of the T filter, dB", "dB",
                     [](Scenario& s, double v) { s.filters.t.ripple_db = v; }),
             opt_num("chi_edge_hz", "edge of the chi filter (40)-(41), Hz", "Hz",
                     [](Scenario& s, double v) { s.filters.chi.edge_hz = v; }),
             opt_num("chi_ripple_db", "ripple of the chi filter, dB", "dB",
                     [](Scenario& s, double v) { s.filters.chi.ripple_db = v; }),
         }},
        {"observer",
         false,
         {
             opt_num("leveling_bandwidth_radps", "rad/s", "rad/s",
                     [](Scenario& s, double v) { s.observer.leveling_bandwidth_radps = v; }),
             opt_num("vertical_bandwidth_radps", "rad/s", "rad/s",
                     [](Scenario& s, double v) { s.observer.vertical_bandwidth_radps = v; }),
             opt_num("vertical_damping", "1", "1",
                     [](Scenario& s, double v) { s.observer.vertical_damping = v; }),
             opt_num("azimuth_bandwidth_radps", "rad/s", "rad/s",
                     [](Scenario& s, double v) { s.observer.azimuth_bandwidth_radps = v; }),
             opt_num("azimuth_damping", "1", "1",
                     [](Scenario& s, double v) { s.observer.azimuth_damping = v; }),
             opt_num("drift_bandwidth_radps", "rad/s", "rad/s",
                     [](Scenario& s, double v) { s.observer.drift_bandwidth_radps = v; }),
             opt_num("drift_damping", "1", "1",
                     [](Scenario& s, double v) { s.observer.drift_damping = v; }),
             opt_num("filter_start_s", "s", "s",
                     [](Scenario& s, double v) { s.observer.filter_start_s = v; }),
             opt_num("coarse_from_s", "s", "s",
                     [](Scenario& s, double v) { s.observer.coarse_from_s = v; }),
             opt_num("start_s", "s", "s", [](Scenario& s, double v) { s.observer.start_s = v; }),
         }},
        {"dispersion",
         false,
         {
             opt_vec("accel_bias_sigma_mps2", "3 numbers, m/s^2", "m/s^2",
                     [](Scenario& s, const Vec3& v) { s.dispersion.accel_bias_sigma_mps2 = v; }),
             opt_vec("gyro_drift_sigma_degph", "3 numbers, deg/h", "deg/h",
                     [](Scenario& s, const Vec3& v) {
                         s.dispersion.gyro_drift_sigma_radps = map3(v, degph_to_radps);
                     }),
             opt_vec("accel_scale_sigma", "3 numbers", "1",
                     [](Scenario& s, const Vec3& v) { s.dispersion.accel_scale_sigma = v; }),
             opt_vec("gyro_scale_sigma", "3 numbers", "1",
                     [](Scenario& s, const Vec3& v) { s.dispersion.gyro_scale_sigma = v; }),
             opt_vec("alpha0_sigma_arcmin", "3 numbers, arcmin", "arcmin",
                     [](Scenario& s, const Vec3& v) {
                         s.dispersion.alpha0_sigma_rad = map3(v, arcmin_to_rad);
                     }),
             opt_flag("phase_uniform", "true or false",
                      [](Scenario& s, bool v) { s.dispersion.phase_uniform = v; }),
         }},
        {"flight",
         false,
         {
             opt_num("thrust_mps2", "m/s^2", "m/s^2",
                     [](Scenario& s, double v) { s.flight.thrust_mps2 = v; }),
             opt_num("pitch_rate_degps", "deg/s", "deg/s",
                     [](Scenario& s, double v) { s.flight.pitch_rate_radps = deg_to_rad(v); }),
             opt_num("duration_s", "s", "s",
                     [](Scenario& s, double v) { s.flight.duration_s = v; }),
         },
         [](Scenario& s) { s.flight.present = true; }},
    };
    return tables;
}

/// A problem found while reading; line 0 = no line (missing keys), sorted after the others.
struct Problem {
    long line = 0;
    long column = 0;
    std::string text;  ///< without the "file:line: " prefix
};

std::string one_line(std::string s) {
    std::replace(s.begin(), s.end(), '\n', ' ');
    std::replace(s.begin(), s.end(), '\r', ' ');
    std::replace(s.begin(), s.end(), '\t', ' ');
    return s;
}

/// The node as it would be written in TOML, on one line and cut short if long.
std::string show(const toml::node& n) { return show_toml_value(n, 60); }

long line_of(const toml::node& n) { return static_cast<long>(n.source().begin.line); }

std::string join_names(const std::vector<std::string_view>& names) {
    std::string s;
    for (auto n : names) {
        if (!s.empty()) s += ", ";
        s += n;
    }
    return s;
}

/// Levenshtein distance, for "did you mean" on a typo.
std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diag = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diag = up;
        }
    }
    return row[b.size()];
}

std::string suggestion(std::string_view word, const std::vector<std::string_view>& names) {
    if (word.size() > kMaxSuggestedKey) return "";
    std::string_view best;
    std::size_t best_d = std::numeric_limits<std::size_t>::max();
    for (auto n : names) {
        const std::size_t d = edit_distance(word, n);
        if (d < best_d) {
            best_d = d;
            best = n;
        }
    }
    if (best_d <= 2 && best_d < word.size()) return "did you mean '" + std::string(best) + "'? ";
    return "";
}

class Reader {
  public:
    Scenario scenario;
    std::vector<Problem> problems;
    std::map<std::string, long> key_lines;  ///< "table.key" and "table.key[i]" -> line

    void read(const toml::table& root) {
        std::vector<std::string_view> table_names;
        for (const auto& t : schema()) table_names.push_back(t.name);

        for (const auto& [k, node] : root) {
            const std::string name = printable(k.str());
            const auto it = std::find_if(schema().begin(), schema().end(),
                                         [&](const TableSpec& t) { return t.name == name; });
            if (it == schema().end()) {
                if (node.is_table()) {
                    add(node, "unknown table [" + name + "] (" + suggestion(name, table_names) +
                                  "allowed: " + join_names(table_names) + ")");
                } else {
                    add(node, "unknown key '" + name + "' = " + show(node) +
                                  " outside any table (keys belong in the tables " +
                                  join_names(table_names) + ")");
                }
                continue;
            }
            if (!node.is_table()) {
                add(node, "'" + name + "' = " + show(node) + ": must be the table [" + name + "]");
                continue;
            }
            read_table(*it, *node.as_table());
        }
        for (const auto& t : schema()) {
            if (!t.required || root.contains(t.name)) continue;
            std::vector<std::string_view> keys;
            for (const auto& f : t.fields) {
                if (f.required) keys.push_back(f.key);
            }
            problems.push_back({0, 0,
                                "missing table [" + std::string(t.name) +
                                    "] (required keys: " + join_names(keys) + ")"});
        }
    }

  private:
    void add(const toml::node& n, std::string text) {
        problems.push_back({line_of(n), 0, std::move(text)});
    }

    void read_table(const TableSpec& spec, const toml::table& table) {
        if (spec.on_present) spec.on_present(scenario);
        std::vector<std::string_view> allowed;
        for (const auto& f : spec.fields) allowed.push_back(f.key);
        std::vector<bool> seen(spec.fields.size(), false);

        for (const auto& [k, node] : table) {
            const std::string key = printable(k.str());
            const std::string full = std::string(spec.name) + "." + key;
            const auto it = std::find_if(spec.fields.begin(), spec.fields.end(),
                                         [&](const Field& f) { return f.key == key; });
            if (it == spec.fields.end()) {
                add(node, "unknown key '" + full + "' (" + suggestion(key, allowed) +
                              "allowed in [" + std::string(spec.name) +
                              "]: " + join_names(allowed) + ")");
                continue;
            }
            seen[static_cast<std::size_t>(it - spec.fields.begin())] = true;
            key_lines[full] = line_of(node);
            read_field(*it, full, node);
        }
        for (std::size_t i = 0; i < spec.fields.size(); ++i) {
            const Field& f = spec.fields[i];
            if (f.required && !seen[i]) {
                problems.push_back({0, 0,
                                    "missing key '" + std::string(spec.name) + "." +
                                        std::string(f.key) + "' (" + std::string(f.what) + ")"});
            }
        }
    }

    /// A finite number from an integer or float node; records the problem otherwise.
    bool number(const toml::node& n, const std::string& key, std::string_view unit, double& out) {
        if (n.is_integer()) {
            out = static_cast<double>(n.as_integer()->get());
            return true;
        }
        if (n.is_floating_point()) {
            out = n.as_floating_point()->get();
            if (std::isfinite(out)) return true;
            add(n, key + " = " + show(n) + ": must be finite (" + std::string(unit) + ")");
            return false;
        }
        add(n, key + " = " + show(n) + ": must be a number (" + std::string(unit) + ")");
        return false;
    }

    void read_field(const Field& f, const std::string& full, const toml::node& node) {
        switch (f.kind) {
            case Kind::Number: {
                double v = 0.0;
                if (number(node, full, f.unit, v)) f.number(scenario, v);
                break;
            }
            case Kind::Flag: {
                if (node.is_boolean()) {
                    f.flag(scenario, node.as_boolean()->get());
                } else {
                    add(node, full + " = " + show(node) + ": must be true or false");
                }
                break;
            }
            case Kind::Vector: {
                const toml::array* a = node.as_array();
                if (a == nullptr || a->size() != 3) {
                    add(node, full + " = " + show(node) +
                                  ": must be an array of exactly 3 numbers (" +
                                  std::string(f.unit) + ")");
                    break;
                }
                Vec3 v;
                bool ok = true;
                for (std::size_t i = 0; i < 3; ++i) {
                    const std::string element = full + "[" + std::to_string(i) + "]";
                    key_lines[element] = line_of((*a)[i]);
                    double x = 0.0;
                    ok = number((*a)[i], element, f.unit, x) && ok;
                    v[static_cast<Eigen::Index>(i)] = x;
                }
                if (ok) f.vector(scenario, v);
                break;
            }
        }
    }
};

std::string prefix(const std::string& source, long line, long column = 0) {
    std::string s = source;
    if (line > 0) {
        s += ':';
        s.append(std::to_string(line));
        if (column > 0) {
            s += ':';
            s.append(std::to_string(column));
        }
    }
    s.append(": ");
    return s;
}

[[noreturn]] void throw_problems(const std::string& source, std::vector<Problem> problems) {
    std::stable_sort(problems.begin(), problems.end(), [](const Problem& a, const Problem& b) {
        const long la = a.line > 0 ? a.line : std::numeric_limits<long>::max();
        const long lb = b.line > 0 ? b.line : std::numeric_limits<long>::max();
        return la < lb;
    });
    std::vector<std::string> lines;
    lines.reserve(problems.size());
    for (const auto& p : problems) {
        lines.push_back(one_line(prefix(source, p.line, p.column) + p.text));
    }
    throw InputError(std::move(lines));
}

/// The line of a validate() key in the file: "t.k[i]" falls back to "t.k"; 0 = not written.
long violation_line(const std::map<std::string, long>& key_lines, const std::string& key) {
    if (auto it = key_lines.find(key); it != key_lines.end()) return it->second;
    if (const auto bracket = key.find('['); bracket != std::string::npos) {
        if (auto it = key_lines.find(key.substr(0, bracket)); it != key_lines.end()) {
            return it->second;
        }
    }
    return 0;
}

/// The observers' time line defaults (60 s start, 2 s filter and coarse start) suit the seed's
/// ten-minute run; for a shorter run whose averaging window starts before 150 s they shrink with
/// it (start at 40 % of average_from_s, the filter and the coarse mean at 1/30 of that), so a
/// valid short scenario is not refused for a default it never wrote. Keys written in the file
/// are kept as written.
void adapt_observer_time_line(Scenario& s, const std::map<std::string, long>& key_lines) {
    const auto written = [&](const char* k) { return key_lines.count(k) > 0; };
    ObserverDesign& o = s.observer;
    if (!written("observer.start_s") && std::isfinite(s.timing.average_from_s) &&
        s.timing.average_from_s < 2.5 * o.start_s) {
        o.start_s = 0.4 * s.timing.average_from_s;
        if (!written("observer.coarse_from_s")) o.coarse_from_s = o.start_s / 30.0;
        if (!written("observer.filter_start_s")) o.filter_start_s = o.start_s / 30.0;
    }
}

}  // namespace

Scenario parse_scenario(std::string_view toml_text, const std::string& source_name) {
    toml::table root;
    check_toml_limits(toml_text, source_name);
    try {
        root = toml::parse(toml_text, std::string_view(source_name));
    } catch (const toml::parse_error& e) {
        const auto& b = e.source().begin;
        throw InputError(
            one_line(prefix(source_name, static_cast<long>(b.line), static_cast<long>(b.column)) +
                     "not TOML: " + std::string(e.description())));
    }

    Reader reader;
    reader.read(root);
    if (!reader.problems.empty()) throw_problems(source_name, std::move(reader.problems));
    adapt_observer_time_line(reader.scenario, reader.key_lines);

    const std::vector<Violation> violations = attribute_defaults(validate(reader.scenario), reader.key_lines, reader.scenario);
    if (!violations.empty()) {
        std::vector<Problem> problems;
        for (const auto& v : violations) {
            const long line = violation_line(reader.key_lines, v.key);
            const std::string value = line > 0 ? v.value : v.value + " (default)";
            problems.push_back({line, 0, v.key + " = " + value + ": " + v.allowed});
        }
        throw_problems(source_name, std::move(problems));
    }
    return reader.scenario;
}

Scenario load_scenario(const std::string& path) {
    return parse_scenario(read_scenario_text(path), path);
}

}  // namespace sinsalign::io
