#pragma once
// What pipeflow study prints: the rows of a study and its fits, for people, as CSV or as JSON.
#include <ostream>

#include "output.h"
#include "pipeflow/v1/service.pb.h"

namespace pipeflow::client {

// JSON: the Study message, its rows and fits together. A table: the rows, then each fit under its law
// and its notes, within kTableWidth. CSV: the rows, or with a fit the fits alone, one row per parameter
// with its law in a column, and the notes on `err`. Rows' problems (a result file that cannot be read)
// go to `err` in every format.
void print_study(std::ostream& out, std::ostream& err, const v1::Study& study, bool with_fit, OutputFormat format);

}  // namespace pipeflow::client
