// phaselead-follower: the follower side — simulated Quanser HD² + viscoelastic wall + PD with
// local force feedback, and the two-port R-BMFLC decomposer when configured — on a 1 kHz
// real-time thread, talking LCM through a communication thread.
//   phaselead-follower scenarios/<name>.toml [--lcm-url URL] [--duration S] [--rt POLICY] ...
// Exit codes: 0 ok, 1 usage, 2 aborted for safety, 3 session (no peer / hash mismatch), 4 RT,
// 5 link lost (the peer's data stopped for longer than --link-timeout), 6 a log could not be
// written, 7 no data received, 8 stale beyond --max-stale-fraction,
// 9 security alarm (forged / unauthenticated / replayed / unbound messages were rejected).
#include <CLI/CLI.hpp>

#include "process/station.hpp"

int main(int argc, char** argv) {
  using namespace phaselead::tools;
  CLI::App app{"phaselead-follower: follower station (HD2 + wall + PD/ELFC + two-port decomposer) over LCM at 1 kHz"};
  StationOptions opt;
  add_station_options(app, StationRole::follower, opt);
  CLI11_PARSE(app, argc, argv);
  return run_station_process(StationRole::follower, opt);
}
