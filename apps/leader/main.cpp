// phaselead-leader: the leader side of the distributed teleoperator — simulated Quanser
// rehabilitation robot + simulated operator, compensator (one-port) or regenerator (two-port),
// M-TDPC — on a 1 kHz real-time thread, talking LCM through a communication thread.
//   phaselead-leader scenarios/<name>.toml [--lcm-url URL] [--duration S] [--rt POLICY]
//                    [--priority P] [--cpu C] [--log-dir DIR] [--abort-after-stale S] ...
// Exit codes: 0 ok, 1 usage, 2 aborted for safety, 3 session (no peer / hash mismatch), 4 RT,
// 5 link lost (the peer's data stopped for longer than --link-timeout), 6 a log could not be
// written, 7 no data received, 8 stale beyond --max-stale-fraction,
// 9 security alarm (forged / unauthenticated / replayed / unbound messages were rejected).
#include <CLI/CLI.hpp>

#include "process/station.hpp"

int main(int argc, char** argv) {
  using namespace phaselead::tools;
  CLI::App app{"phaselead-leader: leader station (operator + rehab robot + compensator + M-TDPC) over LCM at 1 kHz"};
  StationOptions opt;
  add_station_options(app, StationRole::leader, opt);
  CLI11_PARSE(app, argc, argv);
  return run_station_process(StationRole::leader, opt);
}
