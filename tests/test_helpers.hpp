// Shared test helpers.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <sstream>

#include "sinsalign/sim/simulation.hpp"

namespace sinsalign::testing {

/// Run options that keep the 20 Hz history.
inline RunOptions with_history() {
    RunOptions o;
    o.keep_history = true;
    return o;
}

/// EXPECT that two Eigen objects agree element-wise within tol, printing both sides.
template <typename A, typename B>
::testing::AssertionResult eigen_near(const A& a, const B& b, double tol) {
    if (a.rows() != b.rows() || a.cols() != b.cols())
        return ::testing::AssertionFailure() << "shape mismatch";
    const double err = (a - b).cwiseAbs().maxCoeff();
    if (err <= tol) return ::testing::AssertionSuccess();
    std::ostringstream os;
    os << "max |a-b| = " << err << " > " << tol << "\n a = " << a.transpose()
       << "\n b = " << b.transpose();
    return ::testing::AssertionFailure() << os.str();
}

}  // namespace sinsalign::testing

#define EXPECT_EIGEN_NEAR(a, b, tol) EXPECT_TRUE(::sinsalign::testing::eigen_near((a), (b), (tol)))
