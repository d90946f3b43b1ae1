#include "io/flight_report.hpp"

#include <cstdio>
#include <string>

#include "io/report.hpp"
#include "sinsalign/core/text.hpp"
#include "sinsalign/core/units.hpp"

namespace sinsalign::io {

using nlohmann::ordered_json;
using namespace sinsalign::units;

namespace {

const char* const kTermNames[kBudgetTerms] = {"attitude", "accel_bias", "accel_scale", "gyro_drift",
                                              "gyro_scale"};

ordered_json term_json(const ErrorTerm& e) {
    return {{"velocity_mps", vec_json(e.velocity_mps)},
            {"position_m", vec_json(e.position_m)},
            {"attitude_arcmin", vec_json(e.attitude_rad, kArcmin)}};
}

std::string fmt3(const char* f, const Vec3& v, double scale = 1.0) {
    std::string s = "(";
    for (int i = 0; i < 3; ++i) {
        s += format_number(f, v[i] * scale);
        s += i < 2 ? ", " : ")";
    }
    return s;
}
}  // namespace

ordered_json flight_only_json(const Scenario& s, const FlightResult& f) {
    ordered_json j;
    j["thrust_mps2"] = f.flight.thrust_mps2;
    j["pitch_rate_degps"] = rad_to_deg(f.flight.pitch_rate_radps);
    j["duration_s"] = f.flight.duration_s;
    j["t1_s"] = s.timing.sample_period_s;
    j["ticks"] = f.ticks;
    j["frame"] =
        "i: the launch frame 0 fixed at the end of the alignment; velocities inertial, positions "
        "from the launch point; errors are navigator minus truth";
    j["delta_v_mps"] = vec_json(f.delta_v_i);
    j["truth"] = {{"initial_velocity_mps", vec_json(f.truth_start.v_i)},
                  {"velocity_mps", vec_json(f.truth_end.v_i)},
                  {"position_m", vec_json(f.truth_end.p_i)}};
    j["ideal"] = {{"velocity_error_mps", vec_json(f.ideal.velocity_mps)},
                  {"position_error_m", vec_json(f.ideal.position_m)},
                  {"attitude_error_arcmin", vec_json(f.ideal.attitude_rad, kArcmin)}};
    ordered_json a;
    a["attitude_error_arcmin"] = vec_json(f.initial_attitude_error_rad, kArcmin);
    a["attitude_error_sign"] =
        "phi = rotation_vector(truth.q_0_1 * M_alpha^-1), frame i: true minus estimate; to first "
        "order it makes the velocity error Delta V x phi";
    a["final_attitude_error_arcmin"] = vec_json(f.aligned.attitude_rad, kArcmin);
    a["velocity_error_mps"] = vec_json(f.aligned.velocity_mps);
    a["position_error_m"] = vec_json(f.aligned.position_m);
    a["predicted_velocity_error_mps"] = vec_json(f.predicted.velocity_mps);
    a["predicted_position_error_m"] = vec_json(f.predicted.position_m);
    a["predicted_attitude_error_arcmin"] = vec_json(f.predicted.attitude_rad, kArcmin);
    a["velocity_minus_predicted_mps"] = vec_json(f.aligned.velocity_mps - f.predicted.velocity_mps);
    a["position_minus_predicted_m"] = vec_json(f.aligned.position_m - f.predicted.position_m);
    ordered_json b;
    for (int k = 0; k < kBudgetTerms; ++k)
        b[kTermNames[k]] = term_json(f.budget[static_cast<size_t>(k)]);
    b["attitude_second_order"] = term_json(f.attitude_second_order);
    b["attitude_sensor_cross"] = term_json(f.attitude_sensor_cross);
    a["budget"] = b;
    ordered_json src;
    src["accel_error_mps2"] =
        vec_json(f.sources[kAccelBiasTerm].df_1 + f.sources[kAccelScaleTerm].df_1);
    src["gyro_error_degph"] = vec_json(
        f.sources[kGyroDriftTerm].dw_1 + f.sources[kGyroScaleTerm].dw_1, 1.0 / kRadpsPerDegph);
    a["sensor_errors_body"] = src;
    a["velocity_quantum_mps"] = f.velocity_quantum_mps;
    j["aligned"] = a;
    return j;
}

ordered_json flight_json(const Scenario& s, const AlignmentRun& run, const FlightResult& f) {
    ordered_json j = alignment_json(s, run, true);
    j["flight"] = flight_only_json(s, f);
    return j;
}

void write_flight_csv(std::ostream& os, const std::vector<FlightSample>& rows) {
    os << "t_s";
    for (const char* ax : {"x", "y", "z"}) os << ",truth_v" << ax << "_mps";
    for (const char* ax : {"x", "y", "z"}) os << ",truth_p" << ax << "_m";
    for (const char* who : {"ideal", "aligned", "predicted"}) {
        for (const char* ax : {"x", "y", "z"}) os << ',' << who << "_dv" << ax << "_mps";
        for (const char* ax : {"x", "y", "z"}) os << ',' << who << "_dp" << ax << "_m";
        for (const char* ax : {"x", "y", "z"}) os << ',' << who << "_psi" << ax << "_arcmin";
    }
    os << '\n';
    char buf[64];
    const auto put = [&](const Vec3& v, double scale) {
        for (int i = 0; i < 3; ++i) {
            std::snprintf(buf, sizeof buf, ",%.10g", v[i] * scale);
            os << buf;
        }
    };
    for (const FlightSample& r : rows) {
        std::snprintf(buf, sizeof buf, "%.3f", r.t_s);
        os << buf;
        put(r.truth.v_i, 1.0);
        put(r.truth.p_i, 1.0);
        for (const ErrorTerm* e : {&r.ideal, &r.aligned, &r.predicted}) {
            put(e->velocity_mps, 1.0);
            put(e->position_m, 1.0);
            put(e->attitude_rad, kArcmin);
        }
        os << '\n';
    }
}

void print_flight_summary(std::ostream& os, const FlightResult& f) {
    char buf[256];
    std::snprintf(
        buf, sizeof buf,
        "Flight: %.6g m/s^2 along y1, %.6g deg/s about z1, %.6g s (%ld ticks of T1); frame "
        "i = launch frame at the end of the alignment\n",
        f.flight.thrust_mps2, rad_to_deg(f.flight.pitch_rate_radps), f.flight.duration_s, f.ticks);
    os << buf;
    const auto line = [&](const char* name, const std::string& value, const char* note = "") {
        std::snprintf(buf, sizeof buf, "  %-40s %-40s %s\n", name, value.c_str(), note);
        os << buf;
    };
    line("Delta V, m/s", fmt3("%.3f", f.delta_v_i));
    line("ideal: velocity error, m/s", fmt3("%.3e", f.ideal.velocity_mps), "error-free increments");
    line("ideal: position error, m", fmt3("%.3e", f.ideal.position_m));
    line("aligned: initial attitude error phi, arcmin",
         fmt3("%.4f", f.initial_attitude_error_rad, kArcmin), "true minus estimate");
    line("aligned: velocity error, m/s", fmt3("%.4f", f.aligned.velocity_mps));
    line("  Delta V x phi (first order), m/s", fmt3("%.4f", f.budget[kAttitudeTerm].velocity_mps));
    line("  predicted (whole budget), m/s", fmt3("%.4f", f.predicted.velocity_mps));
    line("aligned: position error, m", fmt3("%.3f", f.aligned.position_m));
    line("  predicted (whole budget), m", fmt3("%.3f", f.predicted.position_m));
    line("aligned: attitude error at the end, arcmin",
         fmt3("%.4f", f.aligned.attitude_rad, kArcmin));
    os << "  budget of the velocity error at the end, m/s:\n";
    for (int k = 0; k < kBudgetTerms; ++k)
        line((std::string("    ") + kTermNames[k]).c_str(),
             fmt3("%.5f", f.budget[static_cast<size_t>(k)].velocity_mps));
    line("    attitude_second_order", fmt3("%.5f", f.attitude_second_order.velocity_mps));
    line("    attitude_sensor_cross", fmt3("%.5f", f.attitude_sensor_cross.velocity_mps));
}

}  // namespace sinsalign::io
