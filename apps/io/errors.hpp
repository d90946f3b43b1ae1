// Errors of the input layer (scenario files, command-line values): the message is complete and
// fits on one line, e.g. "scen.toml:7: accel.quantum_mps = -0.001: must be > 0 (m/s)", so a
// caller prints what() as it is and exits non-zero.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace sinsalign::io {

class InputError : public std::runtime_error {
  public:
    /// One problem: the message is the whole what().
    explicit InputError(const std::string& message)
        : std::runtime_error(message), problems_{message} {}

    /// Several problems: what() joins them with "; " (each already names its file and line).
    explicit InputError(std::vector<std::string> problems)
        : std::runtime_error(join(problems)), problems_(std::move(problems)) {}

    /// The problems one by one, in file order where known.
    const std::vector<std::string>& problems() const noexcept { return problems_; }

  private:
    static std::string join(const std::vector<std::string>& parts) {
        std::string s;
        for (const auto& p : parts) {
            if (!s.empty()) s += "; ";
            s += p;
        }
        return s;
    }
    std::vector<std::string> problems_;
};

}  // namespace sinsalign::io
