// Numbers as text for messages and tables: one formatter, so that no message ever cuts a number
// short (a fixed 64-byte buffer printed 1e65 with "%.1f" as 63 digits of it: issue 21).
#pragma once

#include <string>

namespace sinsalign {

/// `value` printed with the printf conversion `format` (one double conversion, e.g. "%.1f",
/// "%+.4f", "%12.5g"), into a string as long as it needs. A fixed-point conversion ('f' or 'F')
/// of a magnitude of 1e15 or more prints the same number with "%.6g" instead (1e+65, not 66
/// digits), keeping the field width; nan and inf print as printf prints them.
std::string format_number(const char* format, double value);

}  // namespace sinsalign
