// Where the alignment methods are registered: one line per method in
// src/estimator/methods/registry.cpp (docs/architecture.md, "Adding a method").
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "sinsalign/estimator/config.hpp"
#include "sinsalign/estimator/method.hpp"

namespace sinsalign {

/// The methods' names, in the order `compare` runs them; the first is the default.
const std::vector<std::string>& method_names();
/// True for a registered name.
bool is_method(std::string_view name);
/// A new method of that name for the configuration; throws std::invalid_argument for an
/// unknown name (listing the known ones).
std::unique_ptr<AlignmentMethod> make_method(std::string_view name, const AlignmentConfig& config,
                                             const Site& site);

}  // namespace sinsalign
