// Errors of the input layer (scenario files, command-line values): the message is complete and
// fits on one line, e.g. "scen.toml:7: accel.quantum_mps = -0.001: must be > 0 (m/s)", so a
// caller prints what() as it is and exits non-zero.
//
// Every InputError is printable by construction: control characters (a NUL, an escape, a
// newline) are shown as \xNN and a very long problem is shortened in the middle, whatever the
// caller put into it. Code that echoes a user's value should still pass it through printable()
// with a small bound, so that one long key does not fill the message.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace sinsalign::io {

/// Longest problem an InputError keeps (in characters, see printable()).
inline constexpr std::size_t kMaxProblemChars = 2000;

/// `text` safe to print on one line of a terminal: valid UTF-8 is kept, except that every
/// control character (C0, DEL, C1, the line/paragraph separators and the bidirectional
/// overrides) and every byte that is not part of valid UTF-8 is written as \xNN (one per byte);
/// when the result would be longer than `max` characters (an escape counts as one), its middle
/// is replaced by "…" so that the result has exactly `max` characters. Backslashes are kept as
/// they are, so printable(printable(s, n), n) == printable(s, n).
std::string printable(std::string_view text, std::size_t max = 200);

/// The one line a command prints for an error: "sinsalign: error: " + printable(message,
/// kMaxProblemChars * 4) (no newline). `kind` replaces "error" (e.g. "internal error").
std::string error_line(std::string_view message, std::string_view kind = "error");

class InputError : public std::runtime_error {
  public:
    /// One problem: the message is the whole what().
    explicit InputError(const std::string& message)
        : InputError(std::vector<std::string>{message}) {}

    /// Several problems: what() joins them with "; " (each already names its file and line).
    explicit InputError(std::vector<std::string> problems)
        : InputError(Clean{clean(std::move(problems))}) {}

    /// The problems one by one, in file order where known (each printable()).
    const std::vector<std::string>& problems() const noexcept { return problems_; }

  private:
    struct Clean {
        std::vector<std::string> parts;
    };
    explicit InputError(Clean c)
        : std::runtime_error(join(c.parts)), problems_(std::move(c.parts)) {}

    static std::vector<std::string> clean(std::vector<std::string> parts) {
        for (auto& p : parts) p = printable(p, kMaxProblemChars);
        return parts;
    }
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
