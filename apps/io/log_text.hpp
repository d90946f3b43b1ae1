// The one reader of text logs (docs/raw_log.md): every row format (counts, increments, imu-text,
// psins) reads its lines through LineReader, its fields through split_fields() and its numbers
// through parse_real() / parse_integer(), and its "# key = value" comments through
// read_metadata(). One buffered block (1 MiB), one line limit (64 KiB), no allocation per line.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace sinsalign::io {

/// A `# key = value` comment line of a log (before its first row).
struct LogMeta {
    std::string key;
    std::string value;
    long line = 0;
};

/// Lines of a file (or of standard input, "-") from one fixed block: next() returns each line
/// without its "\n" or "\r\n"; a UTF-8 byte-order mark at the start of the first line is dropped.
/// Bounded on any input (a device such as /dev/zero included): a line longer than kMaxLine, a
/// last line without its newline and a read error are refused with InputError "path:line: ...".
class LineReader {
  public:
    static constexpr std::size_t kBlock = std::size_t{1} << 20;     ///< 1 MiB
    static constexpr std::size_t kMaxLine = std::size_t{64} << 10;  ///< 64 KiB, every format
    /// Zero bytes behind what the block holds: 8 bytes past any line's end are readable (the word
    /// scan). The block itself is not zeroed at construction (a 1 MiB memset per file opened
    /// was 26 % of the log fuzzer's time).
    static constexpr std::size_t kPad = 16;

    explicit LineReader(const std::string& path);
    ~LineReader();
    LineReader(const LineReader&) = delete;
    LineReader& operator=(const LineReader&) = delete;

    /// The next line [b, e); false at the end of the file. The byte at e is readable: the
    /// line's '\r' or '\n'.
    bool next(const char*& b, const char*& e) {
        if (line_ > 0 && pos_ < end_) {  // the common case: the line is in the block
            char* base = buf_.get();
            const std::size_t span = std::min(end_ - pos_, kMaxLine + 2);  // + "\r\n"
            if (const void* nl = std::memchr(base + pos_, '\n', span)) {
                last_ = pos_;
                b = base + pos_;
                e = static_cast<const char*>(nl);
                pos_ = static_cast<std::size_t>(e - base) + 1;
                ++line_;
                if (e > b && e[-1] == '\r') --e;
                return true;
            }
        }
        return next_slowly(b, e);
    }
    /// Gives the line last returned back: the next call of next() returns it again (once).
    void unread() noexcept;
    /// Number of the line last returned (1, 2, ...); after the end, of the last line.
    long line() const noexcept { return line_; }
    /// The path as messages show it ("standard input" for "-").
    const std::string& path() const noexcept { return path_; }
    /// True for a file that can be read a second time (rewind()): not standard input, not a pipe.
    bool seekable() const noexcept { return seekable_; }
    /// Back to the first line (a seekable file only; throws InputError otherwise).
    void rewind();
    /// Throws InputError "path:line: what" (line 0: "path: what").
    [[noreturn]] void fail(long line, const std::string& what) const;

  private:
    bool next_slowly(const char*& b, const char*& e);
    bool fill();

    std::string path_;
    std::FILE* file_ = nullptr;
    bool seekable_ = false;
    std::unique_ptr<char[]> buf_;
    std::size_t pos_ = 0, end_ = 0;
    std::size_t last_ = 0;  ///< where the line last returned starts
    bool eof_ = false;
    long line_ = 0;
};

/// How a number field failed.
enum class NumberError { none, syntax, range, not_finite };

/// The whole field [b, e) as a finite double (decimal or exponent form, an optional sign, no
/// spaces): the closest double, exactly as std::from_chars gives it (a short decimal takes the
/// exact fast path m·10^k with m ≤ 2^53, |k| ≤ 22; anything else goes to from_chars).
NumberError parse_real(const char* b, const char* e, double& v) noexcept;
/// The whole field as a 64-bit integer (an optional sign, decimal digits only).
NumberError parse_integer(const char* b, const char* e, std::int64_t& v) noexcept;

/// A field as a message quotes it: '...', at most 40 characters, control bytes as '?'.
std::string quoted(const char* b, const char* e);
/// Shortest text that reads back as the same double (std::to_chars).
std::string shortest(double v);

/// A comment line "# key = value" (or "% key = value"; `b` at the comment character): appends
/// {key, value, line} to `meta` when it has that form (key: letters, digits, '_' and '.').
void read_metadata(const char* b, const char* e, long line, std::vector<LogMeta>& meta);

/// The separators of a row format.
enum class Separators {
    comma,           ///< counts, increments: "a,b,c" (spaces around fields allowed)
    blank,           ///< psins: spaces or tabs
    blank_or_comma,  ///< imu-text: spaces, tabs or commas ("a, b" is one separator)
};

struct Field {
    const char* b = nullptr;
    const char* e = nullptr;
};

/// Splits [b, e) into fields (spaces trimmed); fills at most `max` of them and returns how many
/// there are (more than `max` when the row is too long). An empty field between two commas
/// counts as a field.
int split_fields(const char* b, const char* e, Separators s, Field* out, int max) noexcept;

/// The values of the real fields read so far, by their exact text (at most 23 bytes), a few per
/// column: a log of quantized increments (count × weight) repeats a handful of texts in each
/// column, and a text seen before takes its value without a conversion. The same bytes give the
/// same double however they are read, so the values are those of parse_real(). Fixed size, no
/// allocation; a column whose texts rarely repeat (a noisy real log) stops looking.
struct FieldMemo {
    static constexpr int kColumns = 8;
    static constexpr int kEntries = 16;  ///< per column, direct-mapped by a hash of the text
    static constexpr std::size_t kMaxText = 23;
    struct Short {  ///< a text of 1 to 7 bytes: its word (zero past the text), its value
        std::uint64_t text = 0;
        double value = 0.0;
    };
    struct Long {  ///< a text of 8 to 24 bytes
        std::uint64_t words[3] = {0, 0, 0};
        std::size_t length = 0;
        double value = 0.0;
    };
    struct Column {
        Short shorts[kEntries];
        Long longs[kEntries];
        long lookups = 0, misses = 0;
        bool off = false;
    };
    Column columns[kColumns];
};

/// The values of whole rows by the text after their time field: a log of quantized increments
/// at rest repeats a few hundred such texts in 600 000 rows (the seed's), and a text seen before
/// takes the six values it had, with no field scanned. Exact like FieldMemo (the same bytes, the
/// same doubles); one table allocated once (1024 entries, direct-mapped), no allocation per
/// row; a log whose rows rarely repeat stops looking.
class RowMemo {
  public:
    static constexpr std::size_t kEntries = 1024;
    static constexpr std::size_t kMaxText = 48;  ///< longer texts are not remembered
    static constexpr int kValues = 6;

    RowMemo();
    /// The values remembered for the text [b, e) (8 bytes past e readable), or nullptr.
    const double* find(const char* b, const char* e) noexcept;
    /// Remembers the values of the text [b, e).
    void store(const char* b, const char* e, const double* values) noexcept;

  private:
    struct Entry {
        std::uint64_t words[kMaxText / 8] = {};
        std::size_t length = 0;  ///< 0: empty
        double values[kValues] = {};
    };
    /// The text's words (the bytes past e zero) and its slot; false when it is too long.
    static bool key(const char* b, const char* e, std::uint64_t* words, std::size_t& slot) noexcept;

    std::unique_ptr<Entry[]> table_;
    long lookups_ = 0, misses_ = 0;
    bool off_ = false;
};

/// The fast path of one field [b, e) of a LineReader line (8 bytes past e readable, the byte at
/// e not part of a number): true when it is a plain decimal that converts exactly, into v (the
/// value parse_real() gives); false for anything else (then parse_real() decides).
bool fast_real_field(const char* b, const char* e, double& v) noexcept;

/// After the first comma of a row when it is within its first 8 bytes (a time field "599.999,"),
/// else nullptr. 8 bytes past e readable.
const char* after_first_comma(const char* b, const char* e) noexcept;

/// The fast path of one row: a line [b, e) from LineReader (8 bytes past e readable), whose end
/// is followed by a byte that is not a digit (its '\r' or '\n', or the comment character the
/// caller cut at), split as `s` says into exactly `n` numbers, field i an integer when
/// integer[i] (into ints[i]) and a real otherwise (into reals[i]). True when every field is a
/// plain decimal ("-12", "0.007", "4.84813681109536e-07") that converts exactly by the fast path:
/// the same values as parse_real() / parse_integer(). False for anything else (a field count, a
/// sign '+', an exponent of 4 digits, more than 19 digits, "nan", damage): the caller then takes
/// the exact path (split_fields() and parse_real()), which gives the value or the message. With
/// `memo`, the real fields after the first (the time, which never repeats) are looked up in it
/// first. No allocation.
bool scan_row(const char* b, const char* e, Separators s, int n, const bool* integer, double* reals,
              std::int64_t* ints, FieldMemo* memo = nullptr) noexcept;

/// Spaces and tabs off both ends.
void trim_blanks(const char*& b, const char*& e) noexcept;

}  // namespace sinsalign::io
