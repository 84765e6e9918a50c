// phaselead-leader: the leader side of the distributed teleoperator — simulated Quanser
// rehabilitation robot + simulated operator, compensator (one-port) or regenerator (two-port),
// M-TDPC — on a 1 kHz real-time thread, talking LCM through a communication thread.
//   phaselead-leader scenarios/<name>.toml [--lcm-url URL] [--duration S] [--rt POLICY]
//                    [--priority P] [--cpu C] [--log-dir DIR] [--abort-after-stale S] ...
// Exit codes: 0 ok, 1 usage, 2 aborted for safety, 3 session (no peer / hash mismatch), 4 RT,
// 5 link lost (the peer's data stopped for longer than --link-timeout), 6 a log could not be
// written, 7 no data received, 8 stale beyond --max-stale-fraction,
// 9 security alarm (forged / unauthenticated / replayed / unbound messages were rejected).
#include "config/cli_checks.hpp"
#include "station/station_process.hpp"

int main(int argc, char** argv) {
  using namespace phaselead::tools;
  CLI::App app{"phaselead-leader: leader station (operator + rehab robot + compensator + M-TDPC) over LCM at 1 kHz"};
  StationOptions opt;
  opt.common.add_to(app);
  opt.common.add_auth_to(app);
  app.add_option("--phase-offset-us", opt.phase_offset_us, "loop phase after each tick boundary [us]")
      ->check(finite_in(0, 900));
  app.add_option("--link-timeout", opt.link_timeout_s,
                 "stop when the peer's data stays away this many seconds (0: never): exit 5, or 7 if none ever came")
      ->check(finite_in(0, 3600));
  app.add_option("--abort-after-stale", opt.abort_after_stale_s,
                 "abort (exit 2) after this many seconds without fresh follower input (0: never; the "
                 "leader stays in its zero-force safe state and resumes when the follower returns)")
      ->check(finite_in(0, 86400));
  app.add_option("--start-delay", opt.start_delay_s, "seconds between the handshake and tick 0")
      ->check(finite_in(0.05, 60));
  app.add_option("--max-stale-fraction", opt.max_stale_fraction,
                 "exit 8 when the peer's input was stale for more than this fraction of the ticks")
      ->check(finite_in(0, 1));
  CLI11_PARSE(app, argc, argv);
  return run_station_process(StationRole::leader, opt);
}
