// Scenario files edited from the command line (scenario_edit.hpp).
#include "io/scenario_edit.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "io/errors.hpp"
#include "io/scenario_toml.hpp"

namespace sinsalign::io {

using nlohmann::ordered_json;

namespace {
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

}  // namespace

EditAxis parse_edit_axis(const std::string& spec, const std::string& command) {
    const auto eq = spec.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 >= spec.size())
        throw io::InputError(command + ": --set " + spec + ": must be KEY=V1,V2,...");
    EditAxis a;
    a.name = spec.substr(0, eq);
    std::string key = a.name;
    if (key.back() == ']') {
        const auto lb = key.rfind('[');
        const std::string idx =
            lb == std::string::npos ? "" : key.substr(lb + 1, key.size() - lb - 2);
        char* end = nullptr;
        const long v = idx.empty() ? -1 : std::strtol(idx.c_str(), &end, 10);
        if (idx.empty() || *end != '\0' || v < 0)
            throw io::InputError(command + ": --set " + spec +
                                 ": the element must be KEY[i], i >= 0");
        a.element = v;
        key = key.substr(0, lb);
    }
    std::stringstream ks(key);
    for (std::string part; std::getline(ks, part, '.');) {
        if (part.empty())
            throw io::InputError(command + ": --set " + spec + ": empty part in the key");
        a.path.push_back(part);
    }
    if (a.path.size() < 2)
        throw io::InputError(command + ": --set " + spec +
                             ": the key must name its table, e.g. site.latitude_deg");
    std::stringstream vs(spec.substr(eq + 1));
    for (std::string v; std::getline(vs, v, ',');) {
        if (v.empty()) throw io::InputError(command + ": --set " + spec + ": empty value");
        a.texts.push_back(v);
    }
    if (a.texts.empty()) throw io::InputError(command + ": --set " + spec + ": no values");
    return a;
}

void set_edit_value(toml::table& root, const EditAxis& axis, const std::string& text,
                    ordered_json& set, const std::string& command) {
    toml::table* t = &root;
    for (std::size_t i = 0; i + 1 < axis.path.size(); ++i) {
        toml::node* n = t->get(axis.path[i]);
        if (n == nullptr) {
            t->insert_or_assign(axis.path[i], toml::table{});
            n = t->get(axis.path[i]);
        }
        if (!n->is_table())
            throw io::InputError(command + ": --set " + axis.name + ": " + axis.path[i] +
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
            throw io::InputError(command + ": --set " + axis.name + ": the file has no element " +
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

long edited_point_count(const std::vector<EditAxis>& axes, bool zip, const std::string& command) {
    long count = 1;
    for (const EditAxis& a : axes) {
        if (zip && static_cast<long>(a.texts.size()) != static_cast<long>(axes[0].texts.size()))
            throw InputError(command + ": --zip: --set " + a.name + " has " +
                             std::to_string(a.texts.size()) + " values, --set " + axes[0].name +
                             " " + std::to_string(axes[0].texts.size()) +
                             ": expected as many values in every --set");
        count = zip ? static_cast<long>(a.texts.size()) : count * static_cast<long>(a.texts.size());
        if (count > 1000000) throw InputError(command + ": more than 10^6 points");
    }
    return count;
}

std::size_t edited_choice(const std::vector<EditAxis>& axes, long p, std::size_t k, bool zip) {
    if (zip) return static_cast<std::size_t>(p);
    long rest = p;
    for (std::size_t m = axes.size(); m-- > k + 1;) rest /= static_cast<long>(axes[m].texts.size());
    return static_cast<std::size_t>(rest % static_cast<long>(axes[k].texts.size()));
}

namespace {

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open file");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

double number_at(const toml::table& t, const char* table, const char* key) {
    const auto v = t[table][key].value<double>();
    return v ? *v : std::nan("");
}

bool edited(const std::vector<EditAxis>& axes, const std::string& name) {
    for (const EditAxis& a : axes)
        if (a.name == name) return true;
    return false;
}

// The keys that follow an edited one: the averaging start keeps its fraction of the record.
void move_dependent_keys(const toml::table& file, toml::table& t, const std::vector<EditAxis>& axes,
                         ordered_json& moved) {
    if (!edited(axes, "timing.duration_s") || edited(axes, "timing.average_from_s")) return;
    const double d0 = number_at(file, "timing", "duration_s");
    const double a0 = number_at(file, "timing", "average_from_s");
    const double d = number_at(t, "timing", "duration_s");
    const double step = number_at(t, "timing", "t_s");
    if (!(d0 > 0) || !std::isfinite(a0) || !(d > 0) || !(step > 0)) return;  // the reader says
    const double a = std::round(a0 / d0 * d / step) * step;
    t["timing"].as_table()->insert_or_assign("average_from_s", a);
    moved["timing.average_from_s"] = a;
}

}  // namespace

std::vector<EditedPoint> edited_points(const std::string& file, const std::vector<EditAxis>& axes,
                                       bool zip, const std::string& command) {
    const long count = edited_point_count(axes, zip, command);
    toml::table root;
    try {
        root = toml::parse(read_file(file), std::string_view(file));
    } catch (const toml::parse_error& e) {
        throw InputError(file + ": not TOML: " + std::string(e.description()));
    }
    std::vector<EditedPoint> points(static_cast<std::size_t>(count));
    for (long p = 0; p < count; ++p) {
        EditedPoint& pt = points[static_cast<std::size_t>(p)];
        toml::table t = root;
        for (std::size_t k = 0; k < axes.size(); ++k) {
            const std::string& v = axes[k].texts[edited_choice(axes, p, k, zip)];
            set_edit_value(t, axes[k], v, pt.set, command);
            pt.label += (k ? ", " : "") + axes[k].name + "=" + v;
        }
        move_dependent_keys(root, t, axes, pt.moved);
        std::ostringstream text;
        text << t;
        pt.scenario =
            parse_scenario(text.str(), file + " (" + command + " point " + pt.label + ")");
    }
    return points;
}

}  // namespace sinsalign::io
