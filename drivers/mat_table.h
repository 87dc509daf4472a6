// MATLAB `table` objects in MAT v5 files, read from the format (libmatio shows them only as
// opaque variables). A table is an MCOS object: the variable holds a reference (object id and
// class id); the object's properties live in the file's subsystem data (the unnamed
// __function_workspace__ uint8 variable), itself a MAT v5 stream whose one struct field "MCOS"
// is a FileWrapper__ object holding a cell: cell 0 is the metadata (names, classes, objects,
// property lists), the others the property values. The table's "data" property is a cell of
// column arrays and "varnames" a cell of column names; string and categorical columns are
// objects again and are resolved the same way.
//
// The columns come back ready for FieldPicker: names flattened by MATLAB's ROS tools
// ("IMUangular_velocityx") are split into "IMU.angular_velocity.x", and date-time text columns
// are turned into Unix seconds, with the time zone worked out against the header stamps (Unix
// seconds, or UTC seconds of day as some GPS drivers write).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/status.h"

namespace navfuse {

struct MatTableColumn {
  std::string name;
  std::vector<double> numbers;     // rows entries, or empty if text
  std::vector<std::string> texts;  // rows entries, or empty if numeric
};

struct MatTable {
  std::string var;  // MATLAB variable name
  size_t rows = 0;
  std::vector<MatTableColumn> columns;
  std::vector<std::string> notes;  // time axis found, columns skipped (for Drive::notes)
};

struct MatTableOptions {
  // Inflated bytes allowed for the whole file (a guard against zip bombs), bytes.
  size_t max_inflated_bytes = size_t{1} << 30;
  // Nesting of MAT data elements allowed (cells in structs in objects ...), levels.
  int max_depth = 16;
  // Largest lag accepted between a UTC-of-day stamp and the receive time, seconds.
  double max_stamp_lag_s = 5.0;
};

// The table objects of a MAT v5 file. An error names the file and what could not be read; a
// file without table objects gives an empty list.
Status ReadMatTables(const std::string& path, const MatTableOptions& options,
                     std::vector<MatTable>* tables);
// The same from the file's bytes; path is for messages only.
Status ParseMatTables(std::string_view bytes, const std::string& path,
                      const MatTableOptions& options, std::vector<MatTable>* tables);

// The structure of a little-endian MAT v5 file checked before libmatio reads it: libmatio
// allocates what an array's dimensions and its data elements claim before it reads them, so a
// damaged header can ask for gigabytes. Every top-level element is walked (compressed ones
// inflated, within options.max_inflated_bytes and options.max_depth) and every array must be
// backed by the bytes it claims: a value for each element of a numeric or char array (real and
// imaginary part), an entry for each cell and struct field, data elements within their parent.
struct MatV5Check {
  size_t good_bytes = 0;     // the 128-byte header and the sound elements before a damaged one
  size_t good_elements = 0;  // top-level data elements within good_bytes
  size_t damaged_at = 0;     // byte offset of the first damaged element, if problem is set
  std::string problem;       // empty: the whole file is sound; else which element and why
};
MatV5Check CheckMatV5(std::string_view bytes, const MatTableOptions& options);

}  // namespace navfuse
