// Reports of a flight with the alignment's result (issue 5): the JSON document (the alignment's
// keys of io::alignment_json plus "flight"), the 10 Hz error history as CSV and a short text
// summary. Units at this edge: m/s, m, arcmin. Keys: docs/navigation.md.
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <vector>

#include "sinsalign/sim/flight.hpp"
#include "sinsalign/sim/simulation.hpp"

namespace sinsalign::io {

/// The "flight" object alone.
nlohmann::ordered_json flight_only_json(const Scenario& s, const FlightResult& f);

/// The whole document: io::alignment_json(s, run, true) with "flight" appended.
nlohmann::ordered_json flight_json(const Scenario& s, const AlignmentRun& run,
                                   const FlightResult& f);

/// The error history, one row per FlightSample: truth velocity and position, then navigator
/// minus truth of the ideal and the aligned navigators and of the prediction.
void write_flight_csv(std::ostream& os, const std::vector<FlightSample>& rows);

/// A few lines: ΔV, the ideal and the aligned errors, the prediction and its budget.
void print_flight_summary(std::ostream& os, const FlightResult& f);

}  // namespace sinsalign::io
