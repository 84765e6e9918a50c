#pragma once
// Reads a delay trace file for the trace profile of a DelayModel (the library takes the trace
// as data, DelayParams::trace; only the tools open files).
#include <string>
#include <utility>
#include <vector>

namespace phaselead::tools {

/// Largest delay a trace row may give [ms] (the [delay] keys' range, config/key_ranges.cpp).
inline constexpr double kMaxTraceDelayMs = 10'000.0;

/// Rows `t_s,delay_ms` (commas or blanks); a non-numeric first line is a header, empty lines and
/// lines starting with '#' are skipped. Throws std::invalid_argument "delay trace: ..." when the
/// file cannot be opened, a row is not two numbers, the times are not finite and strictly
/// increasing, or a delay is outside [0, kMaxTraceDelayMs].
std::vector<std::pair<double, double>> load_delay_trace_csv(const std::string& path);

}  // namespace phaselead::tools
