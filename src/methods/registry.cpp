#include "sinsalign/methods/registry.hpp"

#include <stdexcept>

#include "sinsalign/methods/luenberger.hpp"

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

// One line per method; the first is the default.
constexpr Entry kMethods[] = {
    {"luenberger", &make<LuenbergerAlignment>},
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
    throw std::invalid_argument("unknown method '" + std::string(name) + "' (known: " + known + ")");
}

}  // namespace sinsalign
