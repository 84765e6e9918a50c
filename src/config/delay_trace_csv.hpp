#pragma once
// Reads a delay trace file for the trace profile of a DelayModel (the library takes the trace
// as data, DelayParams::trace; only the tools open files).
#include <string>
#include <utility>
#include <vector>

namespace phaselead::tools {

/// Rows `t_s,delay_ms` (commas or blanks); a non-numeric first line is a header, empty lines and
/// lines starting with '#' are skipped. Throws std::invalid_argument "delay trace: ..." when the
/// file cannot be opened or a row is not two numbers.
std::vector<std::pair<double, double>> load_delay_trace_csv(const std::string& path);

}  // namespace phaselead::tools
