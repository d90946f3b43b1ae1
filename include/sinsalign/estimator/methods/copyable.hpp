// The base of every method: AlignmentMethod with clone() written once, as a copy of the method.
#pragma once

#include <memory>

#include "sinsalign/estimator/method.hpp"

namespace sinsalign {

/// `class M final : public CopyableMethod<M>`: M's clone() is a copy of M (methods hold values
/// only, docs/architecture.md).
template <class Method>
class CopyableMethod : public AlignmentMethod {
  public:
    std::unique_ptr<AlignmentMethod> clone() const final {
        return std::make_unique<Method>(static_cast<const Method&>(*this));
    }
};

}  // namespace sinsalign
