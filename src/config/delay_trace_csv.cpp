#include "config/delay_trace_csv.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace phaselead::tools {

std::vector<std::pair<double, double>> load_delay_trace_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("delay trace: cannot open '" + path + "'");
  std::vector<std::pair<double, double>> rows;
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    double t = 0.0, d = 0.0;
    if (!(ss >> t >> d)) {
      if (rows.empty() && lineno == 1) continue;  // header
      throw std::invalid_argument("delay trace: bad row " + std::to_string(lineno) + " in " + path);
    }
    // Every number checked: finite times that increase, delays within the [delay] range.
    const std::string at = " (row " + std::to_string(lineno) + " in " + path + ")";
    if (!std::isfinite(t) || (!rows.empty() && !(t > rows.back().first)))
      throw std::invalid_argument("delay trace: time " + std::to_string(t) + " s is not finite and increasing" + at);
    if (!(d >= 0.0 && d <= kMaxTraceDelayMs))
      throw std::invalid_argument("delay trace: delay " + std::to_string(d) + " ms is outside [0, " +
                                  std::to_string(static_cast<int>(kMaxTraceDelayMs)) + "] ms" + at);
    rows.emplace_back(t, d);
  }
  return rows;
}

}  // namespace phaselead::tools
