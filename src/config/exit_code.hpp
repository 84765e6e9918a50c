#pragma once
// The exit codes of every phaselead executable (README "Exit codes"): one meaning per number.
namespace phaselead::tools {

enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 1,          ///< bad command line, input file or scenario, or a failed run (one line on stderr)
  kExitSafetyAbort = 2,    ///< station processes: aborted for safety (stale beyond the abort limit, non-finite state)
  kExitSession = 3,        ///< station processes: peer never appeared / configuration hash mismatch
  kExitRealtime = 4,       ///< --rt require (or phaselead-latency) and a real-time step failed
  kExitLinkLost = 5,       ///< station processes: the peer's data stopped for longer than --link-timeout (7 if it never came)
  // 6-8: the run produced no trustworthy result even though nothing crashed.
  kExitWrite = 6,          ///< a log, statistics or output file could not be written completely
  kExitNoData = 7,         ///< station processes: no data message received from the peer (e.g. no netshim)
  kExitStale = 8,          ///< station processes: input stale for more than --max-stale-fraction of the ticks
  kExitSecurity = 9,       ///< security alarm: forged, unauthenticated, replayed or unbound messages were
                           ///< received (all rejected; counted by reason in the statistics)
  kExitBeyondTolerance = 10,  ///< phaselead-report: an index differs from the simulator's beyond the tolerance
  kExitInterrupted = 130,  ///< stopped by SIGINT/SIGTERM before finishing (phaselead-tune keeps finished cells)
};

}  // namespace phaselead::tools
