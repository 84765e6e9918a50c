#include "transport/station_log_messages.hpp"

#include <chrono>
#include <cmath>
#include <map>
#include <thread>

#include <fmt/format.h>

#include "phaselead_lcm/lcmt_session.hpp"
#include "phaselead_lcm/lcmt_station_log.hpp"

namespace phaselead::tools {

std::string station_log_channel(const std::string& prefix, bool leader) {
  return prefix + (leader ? "LEADER_LOG" : "FOLLOWER_LOG");
}

int publish_station_log(LcmComm& comm, bool leader, const CsvTable& table, std::int64_t config_hash,
                        std::int64_t instance_id, int rows_per_chunk, int pause_us) {
  const std::string ch = station_log_channel(comm.prefix(), leader);
  const auto rows = static_cast<std::int64_t>(table.rows()), cols = static_cast<std::int64_t>(table.header.size());
  phaselead_lcm::lcmt_station_log m;
  m.config_hash = config_hash;
  m.instance_id = instance_id;
  m.role = leader ? phaselead_lcm::lcmt_session::ROLE_LEADER : phaselead_lcm::lcmt_session::ROLE_FOLLOWER;
  m.total_rows = rows;
  m.num_columns = static_cast<std::int32_t>(cols);
  m.columns = table.header;
  int chunks = 0;
  for (std::int64_t r0 = 0; r0 < rows || (rows == 0 && chunks == 0); r0 += rows_per_chunk) {
    const std::int64_t n = std::min<std::int64_t>(rows_per_chunk, rows - r0);
    m.utime = now_utime();
    m.first_row = r0;
    m.num_rows = static_cast<std::int32_t>(std::max<std::int64_t>(n, 0));
    m.values.assign(static_cast<std::size_t>(m.num_rows), std::vector<double>(static_cast<std::size_t>(cols)));
    for (std::int64_t i = 0; i < n; ++i)
      for (std::int64_t c = 0; c < cols; ++c)
        m.values[static_cast<std::size_t>(i)][static_cast<std::size_t>(c)] =
            table.columns[static_cast<std::size_t>(c)][static_cast<std::size_t>(r0 + i)];
    if (comm.publish(ch, m) != 0) throw ToolError(fmt::format("{}: publish failed", ch));
    ++chunks;
    std::this_thread::sleep_for(std::chrono::microseconds(pause_us));
    if (rows == 0) break;
  }
  return chunks;
}

namespace {

struct Assembly {
  std::vector<std::string> columns;
  std::int64_t total_rows = -1, config_hash = 0, covered = 0, order = 0;
  std::vector<std::vector<double>> rows;  // rows[r], empty = not received
};

CsvTable to_table(const std::string& where, const Assembly& a) {
  CsvTable t;
  t.path = where;
  t.header = a.columns;
  t.columns.assign(a.columns.size(), std::vector<double>(a.rows.size()));
  for (std::size_t r = 0; r < a.rows.size(); ++r)
    for (std::size_t c = 0; c < a.columns.size(); ++c) t.columns[c][r] = a.rows[r][c];
  return t;
}

}  // namespace

StationLogs read_station_logs(const std::string& path, const std::string& prefix, const MessageAuthenticator* auth) {
  lcm::LogFile log(path, "r");
  if (!log.good()) throw ToolError(fmt::format("{}: cannot open the LCM log", path));
  const std::string chl = station_log_channel(prefix, true), chf = station_log_channel(prefix, false);
  std::map<std::pair<bool, std::int64_t>, Assembly> by;  // (leader?, instance) -> chunks
  std::int64_t order = 0, events = 0, rejected = 0;
  std::string first;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    ++events;
    const bool leader = e->channel == chl;
    if (!leader && e->channel != chf) continue;
    if (auth) {  // the tag first, before anything of the event is decoded
      const Reject r = auth->check_encoded(e->data, static_cast<std::size_t>(e->datalen));
      if (r != Reject::accepted) {
        if (rejected++ == 0) first = fmt::format("event {} on {}: {}", e->eventnum, e->channel, to_string(r));
        continue;
      }
    }
    phaselead_lcm::lcmt_station_log m;
    if (m.decode(e->data, 0, e->datalen) != e->datalen)
      throw ToolError(fmt::format("{}: event {} on {} does not decode as lcmt_station_log", path, e->eventnum, e->channel));
    const auto cols = static_cast<std::size_t>(m.num_columns);
    if (m.total_rows < 0 || m.first_row < 0 || m.first_row + m.num_rows > m.total_rows || cols == 0 ||
        m.columns.size() != cols)
      throw ToolError(fmt::format("{}: event {} on {}: inconsistent chunk (rows {}+{} of {}, {} columns)", path,
                                  e->eventnum, e->channel, m.first_row, m.num_rows, m.total_rows, m.num_columns));
    Assembly& a = by[{leader, m.instance_id}];
    if (a.total_rows < 0) {
      a.columns = m.columns;
      a.total_rows = m.total_rows;
      a.config_hash = m.config_hash;
      a.rows.assign(static_cast<std::size_t>(m.total_rows), {});
    } else if (a.columns != m.columns || a.total_rows != m.total_rows) {
      throw ToolError(fmt::format("{}: event {} on {}: chunks of one log disagree on its columns or length", path,
                                  e->eventnum, e->channel));
    }
    a.order = ++order;
    for (std::int32_t i = 0; i < m.num_rows; ++i) {
      auto& row = a.rows[static_cast<std::size_t>(m.first_row + i)];
      const auto& v = m.values[static_cast<std::size_t>(i)];
      for (double x : v)
        if (!std::isfinite(x))
          throw ToolError(fmt::format("{}: event {} on {}: non-finite value in row {}", path, e->eventnum, e->channel,
                                      m.first_row + i));
      if (row.empty()) ++a.covered;
      row = v;
    }
  }
  StationLogs out;
  out.rejected_events = rejected;
  out.first_rejection = first;
  for (bool leader : {true, false}) {
    const Assembly* best = nullptr;
    std::int64_t seen = 0;
    for (const auto& [k, a] : by) {
      if (k.first != leader) continue;
      ++seen;
      if (a.covered == a.total_rows && a.total_rows > 0 && (!best || a.order > best->order)) best = &a;
    }
    const std::string& ch = leader ? chl : chf;
    if (!best) {
      std::string why = seen ? "its chunks do not cover every row (chunks lost by the logger?)"
                             : fmt::format("none of its {} events is on that channel", events);
      if (rejected) why += fmt::format("; {} log events failed authentication (first: {}; the run's key?)", rejected, first);
      throw ToolError(fmt::format("{}: no complete {} (the station publishes it when its run ends): {}", path, ch, why));
    }
    (leader ? out.leader : out.follower) = to_table(path + ":" + ch, *best);
    if (leader) out.config_hash = best->config_hash;
    else if (best->config_hash != out.config_hash)
      throw ToolError(fmt::format("{}: the newest complete leader and follower logs are from different sessions "
                                  "(configuration hashes {:016x} and {:016x})", path, out.config_hash, best->config_hash));
  }
  return out;
}

}  // namespace phaselead::tools
