// Scenario files edited from the command line (`sweep --set`, `compare --set`): a key as written
// in the file and its values; the grid of every combination or the zip of the i-th values; each
// point is the file's TOML with the values set and the keys that depend on them moved, parsed by
// the reader (every point validated with the reader's messages before any run).
#pragma once

#include <toml++/toml.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sinsalign/sim/scenario.hpp"

namespace sinsalign::io {

/// One edited key: the path of tables, the key, an optional element index, its values.
struct EditAxis {
    std::string name;  ///< as given, e.g. "body.alpha0_arcmin[1]"
    std::vector<std::string> path;
    long element = -1;
    std::vector<std::string> texts;  ///< the values as given
};

/// "KEY=V1,V2,..." -> EditAxis; `command` names the command in messages ("sweep: --set ...").
EditAxis parse_edit_axis(const std::string& spec, const std::string& command);

/// Sets `axis` = `text` in `root`; a float key given an integer stays a float. The value as it
/// goes into the JSON goes into `set[axis.name]`.
void set_edit_value(toml::table& root, const EditAxis& axis, const std::string& text,
                    nlohmann::ordered_json& set, const std::string& command);

/// One point: the values set, the keys moved with them, its scenario, a label for messages.
struct EditedPoint {
    nlohmann::ordered_json set = nlohmann::ordered_json::object();
    nlohmann::ordered_json moved = nlohmann::ordered_json::object();
    Scenario scenario;
    std::string label;
};

/// Points of the axes: every combination, the first axis varying slowest, or with `zip` the i-th
/// values of every axis (all axes must have as many values). The keys that depend on an edited
/// one move with it unless edited too: `timing.duration_s` moves `timing.average_from_s` to the
/// same fraction of the record (rounded to a whole number of T), so that the averaging window
/// keeps its share. Throws InputError (the reader's messages, naming the point).
std::vector<EditedPoint> edited_points(const std::string& file, const std::vector<EditAxis>& axes,
                                       bool zip, const std::string& command);

/// Number of points of the axes (grid or zip); throws InputError beyond 10^6 or for a zip of
/// unequal lengths.
long edited_point_count(const std::vector<EditAxis>& axes, bool zip, const std::string& command);

/// The index of point p in axis k's values.
std::size_t edited_choice(const std::vector<EditAxis>& axes, long p, std::size_t k, bool zip);

}  // namespace sinsalign::io
