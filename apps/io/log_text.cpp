#include "io/log_text.hpp"

#include <sys/stat.h>

#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>

#include "io/errors.hpp"

namespace sinsalign::io {

namespace {

bool is_blank(char c) noexcept { return c == ' ' || c == '\t'; }
bool is_digit(char c) noexcept { return static_cast<unsigned>(c - '0') < 10u; }

}  // namespace

// --- lines ------------------------------------------------------------------------------------

LineReader::LineReader(const std::string& path)
    : path_(path == "-" ? "standard input" : path),
      buf_(new char[kBlock + kPad]) {  // not zeroed: fill() zeroes the pad
    std::memset(buf_.get(), 0, kPad);
    if (path == "-") {
        file_ = stdin;
    } else {
        file_ = std::fopen(path.c_str(), "rb");
        if (file_ == nullptr)
            fail(0, std::string("cannot open file (") + std::strerror(errno) + ")");
        struct stat st {};
        seekable_ = ::fstat(::fileno(file_), &st) == 0 && S_ISREG(st.st_mode);
    }
}

LineReader::~LineReader() {
    if (file_ != nullptr && file_ != stdin) std::fclose(file_);
}

void LineReader::fail(long line, const std::string& what) const {
    throw InputError(line > 0 ? path_ + ":" + std::to_string(line) + ": " + what
                              : path_ + ": " + what);
}

void LineReader::rewind() {
    if (!seekable_ || std::fseek(file_, 0, SEEK_SET) != 0)
        fail(0, "cannot read the log a second time (standard input or a pipe): give a file");
    std::clearerr(file_);
    pos_ = end_ = last_ = 0;
    eof_ = false;
    line_ = 0;
}

void LineReader::unread() noexcept {
    pos_ = last_;
    --line_;
}

bool LineReader::fill() {
    char* base = buf_.get();
    if (pos_ > 0) {  // keep the partial line, refill behind it
        std::memmove(base, base + pos_, end_ - pos_);
        end_ -= pos_;
        pos_ = 0;
    }
    const std::size_t got = std::fread(base + end_, 1, kBlock - end_, file_);
    if (got == 0) {
        if (std::ferror(file_)) fail(0, std::string("read error (") + std::strerror(errno) + ")");
        eof_ = true;
        return false;
    }
    end_ += got;
    std::memset(base + end_, 0, kPad);  // the word scan's 8 bytes past a line end read zeros
    return true;
}

bool LineReader::next_slowly(const char*& b, const char*& e) {
    for (;;) {
        char* base = buf_.get();
        const std::size_t span = std::min(end_ - pos_, kMaxLine + 2);  // + "\r\n"
        const void* nl = span > 0 ? std::memchr(base + pos_, '\n', span) : nullptr;
        if (nl != nullptr) {
            last_ = pos_;
            b = base + pos_;
            e = static_cast<const char*>(nl);
            pos_ = static_cast<std::size_t>(e - base) + 1;
            if (++line_ == 1 && e - b >= 3 && std::memcmp(b, "\xEF\xBB\xBF", 3) == 0) b += 3;
            if (e > b && e[-1] == '\r') --e;
            return true;
        }
        if (span == kMaxLine + 2)
            fail(line_ + 1, "line longer than " + std::to_string(kMaxLine >> 10) +
                                " KiB: expected rows of numbers");
        if (eof_ || !fill()) {
            if (pos_ < end_)
                fail(line_ + 1,
                     "the last line has no newline: the log is cut short; expected every line to "
                     "end with a newline");
            return false;
        }
    }
}

// --- numbers ----------------------------------------------------------------------------------

namespace {

constexpr double kPow10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                               1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                               1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

/// Digits from p on into m (m·10 + d each); returns the end of the digits.
inline const char* digits(const char* p, const char* e, std::uint64_t& m) noexcept {
    for (; p < e; ++p) {
        const auto d = static_cast<unsigned>(*p) - static_cast<unsigned>('0');
        if (d > 9u) break;
        m = m * 10u + d;
    }
    return p;
}

}  // namespace

NumberError parse_real(const char* b, const char* e, double& v) noexcept {
    const char* p = b;
    const bool neg = p < e && *p == '-';
    if (p < e && (*p == '-' || *p == '+')) ++p;
    const char* const start = p;  // std::from_chars takes no '+'
    if (p < e && (*p == '-' || *p == '+')) return NumberError::syntax;  // "+-1", "--1"
    std::uint64_t m = 0;
    const char* q = digits(p, e, m);
    long nd = q - p;  // digits read (leading zeros included: ≤ 19 cannot overflow m)
    int exp10 = 0;
    if (q < e && *q == '.') {
        const char* f = q + 1;
        q = digits(f, e, m);
        nd += q - f;
        exp10 = -static_cast<int>(q - f);
    }
    if (nd > 0 && nd <= 19 && q < e && (*q == 'e' || *q == 'E')) {
        const char* x = q + 1;
        const bool xneg = x < e && *x == '-';
        if (x < e && (*x == '-' || *x == '+')) ++x;
        std::uint64_t ev = 0;
        const char* xe = x;
        if (e - x <= 4) xe = digits(x, e, ev);  // up to 4 exponent digits on the fast path
        if (xe > x && xe == e) {
            exp10 += xneg ? -static_cast<int>(ev) : static_cast<int>(ev);
            q = e;
        }
    }
    // Clinger's fast path: m and 10^|k| are exact doubles, so one multiplication or division
    // rounds correctly, to the double std::from_chars returns.
    if (q == e && nd > 0 && nd <= 19 && m <= (std::uint64_t{1} << 53) && exp10 >= -22 &&
        exp10 <= 22) {
        const double d = static_cast<double>(m);
        v = exp10 >= 0 ? d * kPow10[exp10] : d / kPow10[-exp10];
        if (neg) v = -v;
        return NumberError::none;
    }
    const auto r = std::from_chars(start, e, v);
    if (r.ec == std::errc::result_out_of_range) return NumberError::range;
    if (r.ec != std::errc() || r.ptr != e || start == e) return NumberError::syntax;
    if (!std::isfinite(v)) return NumberError::not_finite;
    if (neg) v = -v;
    return NumberError::none;
}

NumberError parse_integer(const char* b, const char* e, std::int64_t& v) noexcept {
    const char* p = b;
    bool neg = false;
    if (p < e && (*p == '-' || *p == '+')) neg = *p++ == '-';
    if (p == e) return NumberError::syntax;
    std::uint64_t m = 0;
    constexpr std::uint64_t kLimit = std::uint64_t{1} << 63;  // |INT64_MIN|
    for (; p < e; ++p) {
        if (!is_digit(*p)) return NumberError::syntax;
        const auto d = static_cast<unsigned>(*p - '0');
        if (m > (kLimit - d) / 10) {  // would pass 2^63
            for (++p; p < e; ++p)
                if (!is_digit(*p)) return NumberError::syntax;
            return NumberError::range;
        }
        m = m * 10 + d;
    }
    if (!neg && m == kLimit) return NumberError::range;
    v = neg ? static_cast<std::int64_t>(0 - m) : static_cast<std::int64_t>(m);
    return NumberError::none;
}

std::string quoted(const char* b, const char* e) {
    trim_blanks(b, e);
    const bool cut = e - b > 40;
    std::string s(b, cut ? b + 40 : e);
    for (char& c : s)
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
    return "'" + s + (cut ? "...'" : "'");
}

std::string shortest(double v) {
    char buf[32];
    return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

// --- the fast path of a row ----------------------------------------------------------------------

namespace {

/// Digits up to the first non-digit (the line's sentinel ends every run).
inline const char* run(const char* p, std::uint64_t& m) noexcept {
    for (;;) {
        const auto d = static_cast<unsigned>(static_cast<unsigned char>(*p)) - 48u;
        if (d > 9u) return p;
        m = m * 10u + d;
        ++p;
    }
}

/// 8 bytes from p as one word, the first byte lowest (LineReader::kPad keeps 8 readable bytes
/// past every line).
inline std::uint64_t load8(const char* p) noexcept {
    static_assert(std::endian::native == std::endian::little, "the first byte is the lowest");
    std::uint64_t w = 0;
    std::memcpy(&w, p, sizeof w);
    return w;
}

/// How many of w's bytes, the lowest first, are digits before the first other byte (0..8): a
/// byte is a digit when neither byte + 0x46 nor byte - 0x30 sets its top bit (a carry or borrow
/// only starts at a non-digit and runs upwards, so the bytes below it are exact).
inline unsigned digit_count(std::uint64_t w) noexcept {
    const std::uint64_t other =
        ((w + 0x4646464646464646u) | (w - 0x3030303030303030u)) & 0x8080808080808080u;
    return other == 0 ? 8u : static_cast<unsigned>(__builtin_ctzll(other)) >> 3;
}

/// The value of w's k (1..8) lowest bytes, all digits, the lowest the leading one: the digits
/// moved to the top (zeros in front), then summed in pairs, fours and eights.
inline std::uint64_t digits_value(std::uint64_t w, unsigned k) noexcept {
    w = (w & 0x0F0F0F0F0F0F0F0Fu) << (8 * (8 - k));
    w = w * 10 + (w >> 8);
    constexpr std::uint64_t kPairs = 0x000000FF000000FFu;
    return ((w & kPairs) * (100 + (std::uint64_t{1000000} << 32)) +
            ((w >> 16) & kPairs) * (1 + (std::uint64_t{10000} << 32))) >>
           32;
}

/// The common short decimal in the word at p (after the sign): at most 7 digits and a point,
/// its end inside the word, no exponent ("600", "0.007", "123.456": the time field). Its end,
/// or nullptr (the digit loops decide). m < 10^7 and 10^frac (frac <= 6) are exact: the one
/// division rounds correctly, as in the loops.
inline const char* short_real(const char* p, double& v) noexcept {
    const std::uint64_t w = load8(p);
    const unsigned whole = digit_count(w);
    if (whole == 0 || whole > 6) return nullptr;
    const char after = static_cast<char>(w >> (8 * whole));
    if (after != '.') {
        if ((after | 0x20) == 'e') return nullptr;
        v = static_cast<double>(digits_value(w, whole));
        return p + whole;
    }
    const unsigned frac = digit_count(w >> (8 * whole + 8));  // zeros shifted in: no digits
    if (frac == 0 || whole + 1 + frac > 7) return nullptr;    // the byte after it is in w
    const std::uint64_t low = (std::uint64_t{1} << (8 * whole)) - 1;
    const std::uint64_t digits = (w & low) | ((w >> 8) & ~low);  // the point taken out
    const char* q = p + whole + 1 + frac;
    if ((*q | 0x20) == 'e') return nullptr;
    v = static_cast<double>(digits_value(digits, whole + frac)) / kPow10[frac];
    return q;
}

/// A plain decimal at p: its end, or nullptr when the fast path cannot convert it exactly.
inline const char* fast_real(const char* p, double& v) noexcept {
    const bool neg = *p == '-';
    p += neg;
    if (const char* q = short_real(p, v)) {
        if (neg) v = -v;
        return q;
    }
    std::uint64_t m = 0;
    const char* q = run(p, m);
    long nd = q - p;
    if (nd == 0) return nullptr;
    int exp10 = 0;
    if (*q == '.') {
        const char* f = q + 1;
        q = run(f, m);
        if (q == f) return nullptr;
        nd += q - f;
        exp10 = -static_cast<int>(q - f);
    }
    if (nd > 19 || m > (std::uint64_t{1} << 53)) return nullptr;
    if ((*q | 0x20) == 'e') {
        const char* x = q + 1;
        const bool xneg = *x == '-';
        x += (*x == '-' || *x == '+');
        std::uint64_t ev = 0;
        const char* xe = run(x, ev);
        if (xe == x || xe - x > 3) return nullptr;
        exp10 += xneg ? -static_cast<int>(ev) : static_cast<int>(ev);
        if (exp10 < -22 || exp10 > 22) return nullptr;
        q = xe;
    }
    // Clinger: m and 10^|k| are exact, one operation rounds correctly (= std::from_chars)
    const double d = static_cast<double>(m);
    v = exp10 >= 0 ? d * kPow10[exp10] : d / kPow10[-exp10];
    if (neg) v = -v;
    return q;
}

inline const char* fast_integer(const char* p, std::int64_t& v) noexcept {
    const bool neg = *p == '-';
    p += neg;
    std::uint64_t m = 0;
    const char* q = run(p, m);
    if (q == p || q - p > 18) return nullptr;
    v = neg ? -static_cast<std::int64_t>(m) : static_cast<std::int64_t>(m);
    return q;
}

inline bool blank(char c) noexcept { return c == ' ' || c == '\t'; }

/// The top bit of each byte of w below '-' (a separator, a blank, the line's end, a '+'): exact
/// up to the first such byte (a borrow only starts there and runs upwards).
inline std::uint64_t stop_bytes(std::uint64_t w) noexcept {
    return (w - 0x2D2D2D2D2D2D2D2Du) & ~w & 0x8080808080808080u;
}

/// The text of a field: its bytes from p up to the first byte below '-', in words.
struct FieldText {
    std::uint64_t words[3] = {0, 0, 0};
    std::size_t length = 0;
};

/// The field's text at p, or false when it is empty or longer than FieldMemo::kMaxText. A word
/// past the first is read only when the one before holds no stop byte, so before e.
bool field_text(const char* p, const char* e, FieldText& t) noexcept {
    for (std::size_t k = 0; k < 3; ++k) {
        if (p + 8 * k > e) return false;
        const std::uint64_t w = load8(p + 8 * k);
        if (const std::uint64_t stop = stop_bytes(w); stop != 0) {
            const auto n = static_cast<unsigned>(__builtin_ctzll(stop)) >> 3;  // its bytes here
            t.words[k] = n == 0 ? 0 : w & (~std::uint64_t{0} >> (64 - 8 * n));
            t.length = 8 * k + n;
            return t.length > 0;
        }
        t.words[k] = w;
    }
    return false;
}

std::size_t slot(std::uint64_t key) noexcept {
    static_assert(FieldMemo::kEntries == 16, "the hash takes the top 4 bits");
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15u) >> 60);
}

/// A real field whose text was not seen before (or is longer than FieldMemo::kMaxText): the
/// fast path, remembered when it took exactly the text. A column that misses more than a quarter of
/// its lookups (a noisy log) stops remembering.
[[gnu::noinline]] const char* memo_miss(const char* p, const char* e, FieldMemo::Column& c,
                                        double& v) noexcept {
    FieldText t;
    if (!field_text(p, e, t)) return fast_real(p, v);
    const char* q = fast_real(p, v);
    if (q == p + t.length && t.length < 8)
        c.shorts[slot(t.words[0])] = {t.words[0], v};
    else if (q == p + t.length)
        c.longs[slot(t.words[0] ^ t.words[1] ^ t.words[2])] = {
            {t.words[0], t.words[1], t.words[2]}, t.length, v};
    constexpr long kMinMisses = 1024;
    if (++c.misses > kMinMisses && 4 * c.misses > c.lookups) c.off = true;
    return q;
}

/// The bytes of w below its first stop byte, the rest zero; n: how many (0..7). stop != 0.
inline std::uint64_t text_bytes(std::uint64_t w, std::uint64_t stop, unsigned& n) noexcept {
    n = static_cast<unsigned>(__builtin_ctzll(stop)) >> 3;
    return w & ((stop ^ (stop - 1)) >> 8);  // the bits below the first stop byte
}

/// A text of 8 to 23 bytes at p (first word w, no stop byte in it, so p + 8 <= e) seen before:
/// its end, with v its value; else nullptr.
inline const char* long_hit(const char* p, std::uint64_t w, const FieldMemo::Column& c,
                            double& v) noexcept {
    unsigned n = 0;
    const std::uint64_t w1 = load8(p + 8);
    std::uint64_t w2 = 0;
    std::size_t length = 8;
    if (const std::uint64_t stop1 = stop_bytes(w1); stop1 != 0) {
        const std::uint64_t t1 = text_bytes(w1, stop1, n);
        const FieldMemo::Long& x = c.longs[slot(w ^ t1)];
        if (x.length != length + n || x.words[0] != w || x.words[1] != t1 || x.words[2] != 0)
            return nullptr;
        v = x.value;
        return p + x.length;
    }
    w2 = load8(p + 16);  // p + 16 <= e likewise
    const std::uint64_t stop2 = stop_bytes(w2);
    if (stop2 == 0) return nullptr;
    const std::uint64_t t2 = text_bytes(w2, stop2, n);
    length = 16 + n;
    const FieldMemo::Long& x = c.longs[slot(w ^ w1 ^ t2)];
    if (x.length != length || x.words[0] != w || x.words[1] != w1 || x.words[2] != t2)
        return nullptr;
    v = x.value;
    return p + length;
}

/// A real field through its column's memo: a text seen before takes the value it had. A text of
/// 1 to 7 bytes is its word (the bytes past it zero: no text byte is zero, so the word says the
/// length too); a longer one its three words and length.
inline const char* memo_real(const char* p, const char* e, FieldMemo::Column& c,
                             double& v) noexcept {
    if (c.off) return fast_real(p, v);
    ++c.lookups;
    const std::uint64_t w = load8(p);
    const std::uint64_t stop = stop_bytes(w);
    if ((stop & 0xFF) == 0 && stop != 0) {
        unsigned n = 0;
        const std::uint64_t text = text_bytes(w, stop, n);
        if (const FieldMemo::Short& x = c.shorts[slot(text)]; x.text == text) {
            v = x.value;
            return p + n;
        }
    } else if (stop == 0) {
        if (const char* q = long_hit(p, w, c, v)) return q;
    }
    return memo_miss(p, e, c, v);
}

/// A lone "0" (half the fields of a quantized log): no conversion.
inline bool lone_zero(const char* p) noexcept {
    return p[0] == '0' && (p[1] == ',' || static_cast<unsigned char>(p[1]) <= ' ');
}

/// One field at p (no blank before it): its end, or nullptr. A real field with a memo column
/// looks there first.
inline const char* fast_field(const char* p, const char* e, bool integer, double& real,
                              std::int64_t& whole, FieldMemo::Column* memo) {
    if (lone_zero(p)) {
        real = 0.0;
        whole = 0;
        return p + 1;
    }
    if (integer) return fast_integer(p, whole);
    return memo != nullptr ? memo_real(p, e, *memo, real) : fast_real(p, real);
}

/// The fields of a row at p; the byte at e ends any number (LineReader's '\r' or '\n', a comment
/// character or a blank), so no field runs past it.
template <Separators S, int kN = 0>
bool scan_fields(const char* p, const char* e, int count, const bool* integer, double* reals,
                 std::int64_t* ints, FieldMemo* memo) noexcept {
    const int n = kN > 0 ? kN : count;  // the rows of every format but psins: 7, unrolled
    FieldMemo::Column* const columns = memo != nullptr ? memo->columns : nullptr;
#pragma GCC unroll 8
    for (int i = 0; i < n; ++i) {
        if (static_cast<unsigned char>(*p) <= ' ') {  // a blank (or the line's end)
            while (p < e && blank(*p)) ++p;
            if (p >= e) return false;
        }
        p = fast_field(p, e, integer[i], reals[i], ints[i],
                       columns != nullptr && i > 0 ? columns + i : nullptr);
        if (p == nullptr) return false;
        if (S != Separators::blank && *p == ',' && i + 1 < n) {  // the common case
            ++p;
            continue;
        }
        const char* s = p;
        if (static_cast<unsigned char>(*p) <= ' ')
            while (p < e && blank(*p)) ++p;
        if (i + 1 == n) return p == e;
        if constexpr (S == Separators::blank) {
            if (p == s || p == e) return false;  // one or more blanks between two fields
        } else if (p < e && *p == ',') {
            ++p;
        } else if (S == Separators::comma || p == s || p == e) {
            return false;
        }
    }
    return false;
}

}  // namespace

bool scan_row(const char* b, const char* e, Separators s, int n, const bool* integer, double* reals,
              std::int64_t* ints, FieldMemo* memo) noexcept {
    if (n <= 0) return false;
    if (n > FieldMemo::kColumns) memo = nullptr;
    constexpr int k7 = 7;
    switch (s) {
        case Separators::comma:
            return n == k7 ? scan_fields<Separators::comma, k7>(b, e, n, integer, reals, ints, memo)
                           : scan_fields<Separators::comma>(b, e, n, integer, reals, ints, memo);
        case Separators::blank:
            return scan_fields<Separators::blank>(b, e, n, integer, reals, ints, memo);
        case Separators::blank_or_comma:
            break;
    }
    return n == k7
               ? scan_fields<Separators::blank_or_comma, k7>(b, e, n, integer, reals, ints, memo)
               : scan_fields<Separators::blank_or_comma>(b, e, n, integer, reals, ints, memo);
}

// --- whole rows
// -----------------------------------------------------------------------------------

RowMemo::RowMemo() : table_(new Entry[kEntries]) {}

bool RowMemo::key(const char* b, const char* e, std::uint64_t* words, std::size_t& slot) noexcept {
    const auto length = static_cast<std::size_t>(e - b);
    if (length == 0 || length > kMaxText) return false;
    std::uint64_t h = length;
    for (std::size_t k = 0; k < kMaxText / 8; ++k) {
        const std::size_t at = 8 * k;
        std::uint64_t w = 0;
        if (at < length) {
            w = load8(b + at);
            if (length - at < 8) w &= ~std::uint64_t{0} >> (64 - 8 * (length - at));
        }
        words[k] = w;
        h = (h ^ w) * 0x9E3779B97F4A7C15u;
    }
    slot = static_cast<std::size_t>(h >> 54);  // 10 bits: kEntries
    static_assert(kEntries == 1024, "the slot takes the top 10 bits");
    return true;
}

const double* RowMemo::find(const char* b, const char* e) noexcept {
    if (off_) return nullptr;
    ++lookups_;
    std::uint64_t words[kMaxText / 8];
    std::size_t slot = 0;
    if (key(b, e, words, slot)) {
        const Entry& x = table_[slot];
        bool same = x.length == static_cast<std::size_t>(e - b);
        for (std::size_t k = 0; k < kMaxText / 8; ++k) same &= x.words[k] == words[k];
        if (same) return x.values;
    }
    constexpr long kMinMisses = 1024;
    if (++misses_ > kMinMisses && 4 * misses_ > lookups_) off_ = true;
    return nullptr;
}

void RowMemo::store(const char* b, const char* e, const double* values) noexcept {
    if (off_) return;
    std::uint64_t words[kMaxText / 8];
    std::size_t slot = 0;
    if (!key(b, e, words, slot)) return;
    Entry& x = table_[slot];
    std::memcpy(x.words, words, sizeof words);
    x.length = static_cast<std::size_t>(e - b);
    std::memcpy(x.values, values, sizeof x.values);
}

bool fast_real_field(const char* b, const char* e, double& v) noexcept {
    return b < e && fast_real(b, v) == e;
}

const char* after_first_comma(const char* b, const char* e) noexcept {
    const std::uint64_t x = load8(b) ^ 0x2C2C2C2C2C2C2C2Cu;  // a comma: a zero byte
    const std::uint64_t zero = (x - 0x0101010101010101u) & ~x & 0x8080808080808080u;
    if (zero == 0) return nullptr;
    const char* comma = b + (static_cast<unsigned>(__builtin_ctzll(zero)) >> 3);
    return comma < e ? comma + 1 : nullptr;
}

// --- fields and comments ------------------------------------------------------------------------

void trim_blanks(const char*& b, const char*& e) noexcept {
    while (b < e && is_blank(*b)) ++b;
    while (e > b && is_blank(e[-1])) --e;
}

void read_metadata(const char* b, const char* e, long line, std::vector<LogMeta>& meta) {
    const char* p = b + 1;  // after the comment character
    const char* q = e;
    trim_blanks(p, q);
    const char* k = p;
    while (p < q && (std::isalnum(static_cast<unsigned char>(*p)) || *p == '_' || *p == '.')) ++p;
    const char* ke = p;
    while (p < q && is_blank(*p)) ++p;
    if (ke == k || p == q || *p != '=') return;
    const char* v = p + 1;
    trim_blanks(v, q);
    meta.push_back({std::string(k, ke), std::string(v, q), line});
}

int split_fields(const char* b, const char* e, Separators s, Field* out, int max) noexcept {
    int n = 0;
    const auto put = [&](const char* fb, const char* fe) {
        if (n < max) out[n] = {fb, fe};
        ++n;
    };
    if (s == Separators::comma) {
        for (const char* p = b;;) {
            const void* c = std::memchr(p, ',', static_cast<std::size_t>(e - p));
            const char* fe = c != nullptr ? static_cast<const char*>(c) : e;
            const char* fb = p;
            const char* te = fe;
            trim_blanks(fb, te);
            put(fb, te);
            if (c == nullptr) return n;
            p = fe + 1;
        }
    }
    const char* p = b;
    while (p < e && is_blank(*p)) ++p;
    while (p < e) {
        const char* q = p;
        while (q < e && !is_blank(*q) && !(s == Separators::blank_or_comma && *q == ',')) ++q;
        put(p, q);
        while (q < e && is_blank(*q)) ++q;
        if (s == Separators::blank_or_comma && q < e && *q == ',') {
            ++q;
            while (q < e && is_blank(*q)) ++q;
            if (q == e) put(q, q);  // a trailing comma: an empty last field
        }
        p = q;
    }
    return n;
}

}  // namespace sinsalign::io
