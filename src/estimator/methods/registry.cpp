#include "sinsalign/estimator/methods/registry.hpp"

#include <stdexcept>

#include "sinsalign/estimator/methods/i0.hpp"
#include "sinsalign/estimator/methods/i0kf.hpp"
#include "sinsalign/estimator/methods/kalman.hpp"
#include "sinsalign/estimator/methods/luenberger.hpp"

namespace sinsalign {

namespace {
using Factory = std::unique_ptr<AlignmentMethod> (*)(const AlignmentConfig&, const Site&);
struct Entry {
    const char* name;
    Factory make;
};

template <class M>
std::unique_ptr<AlignmentMethod> make(const AlignmentConfig& c, const Site& s) {
    return std::make_unique<M>(c, s);
}

std::unique_ptr<AlignmentMethod> make_kalman(const AlignmentConfig& c, const Site& s) {
    return std::make_unique<KalmanAlignment>(s, c.kalman, c.pulses, c.timing.step_period_s);
}

std::unique_ptr<AlignmentMethod> make_i0(const AlignmentConfig& c, const Site& s) {
    return std::make_unique<I0Alignment>(s, c.timing.sample_period_s);
}

// One line per method; the first is the default.
constexpr Entry kMethods[] = {
    {"luenberger", &make<LuenbergerAlignment>},
    {"kalman", &make_kalman},
    {"i0", &make_i0},
    {"i0kf", &make<I0KfAlignment>},
};
}  // namespace

const std::vector<std::string>& method_names() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> v;
        for (const Entry& e : kMethods) v.emplace_back(e.name);
        return v;
    }();
    return names;
}

bool is_method(std::string_view name) {
    for (const Entry& e : kMethods)
        if (name == e.name) return true;
    return false;
}

std::unique_ptr<AlignmentMethod> make_method(std::string_view name, const AlignmentConfig& config,
                                             const Site& site) {
    for (const Entry& e : kMethods)
        if (name == e.name) return e.make(config, site);
    std::string known;
    for (const Entry& e : kMethods) known += (known.empty() ? "" : ", ") + std::string(e.name);
    throw std::invalid_argument("unknown method '" + std::string(name) + "' (known: " + known +
                                ")");
}

}  // namespace sinsalign
