// Output text built fast: numbers appended to a string as printf would write them, and the
// string written to its file in one go. Every CSV, GPX, KML and GeoJSON writer goes through
// these, so that a file of millions of numbers costs milliseconds, not printf's seconds.
#pragma once

#include <string>

#include "drivers/status.h"

namespace navfuse {

// Appends v as printf("%.*f", decimals, v) writes it: the same characters (correctly rounded,
// "-0.000" for small negatives, "nan", "-nan", "inf", "-inf").
void AppendFixed(std::string* out, double v, int decimals);
// Appends v as printf("%.*g", digits, v) writes it.
void AppendGeneral(std::string* out, double v, int digits);

// Writes text to path, replacing the file; the error names the path.
Status WriteTextFile(const std::string& path, const std::string& text);

}  // namespace navfuse
