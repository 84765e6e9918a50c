#include "config/delay_trace_csv.hpp"

#include <algorithm>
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
    rows.emplace_back(t, d);
  }
  return rows;
}

}  // namespace phaselead::tools
