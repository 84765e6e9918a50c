#include "process/station_logs.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "io/atomic_write.hpp"
#include "io/csv.hpp"
#include "io/input_file.hpp"
#include "io/log_csv.hpp"
#include "transport/station_log_messages.hpp"

namespace phaselead::tools {

template <class Row>
void write_rows(const std::string& path, const std::vector<Row>& rows, std::int64_t n) {
  write_file_atomically(path, [&](std::FILE* f) {
    LogCsvWriter<Row> w(f);  // shortest exact form: phaselead-report tells bit-identical ticks from close ones
    for (std::int64_t i = 0; i < n; ++i) w.add(rows[static_cast<std::size_t>(i)]);
  });
}

void write_leader_csv(const std::string& path, const std::vector<LeaderLogRow>& rows, std::int64_t n) {
  write_rows(path, rows, n);
}

void write_follower_csv(const std::string& path, const std::vector<FollowerLogRow>& rows, std::int64_t n) {
  write_rows(path, rows, n);
}

nlohmann::json stale_episodes(const std::vector<LeaderLogRow>& rows, std::int64_t n) {
  nlohmann::json eps = nlohmann::json::array();
  bool in = false;
  nlohmann::json cur;
  for (std::int64_t i = 0; i < n; ++i) {
    const auto& r = rows[static_cast<std::size_t>(i)];
    if (r.stale && !in) {
      in = true;
      cur = {{"stale_at_s", r.t}, {"zero_force_at_s", nullptr}, {"fresh_again_at_s", nullptr}};
    }
    if (in && r.stale_gain <= 0.0 && cur["zero_force_at_s"].is_null()) cur["zero_force_at_s"] = r.t;
    if (in && !r.stale) {
      cur["fresh_again_at_s"] = r.t;
      eps.push_back(cur);
      in = false;
    }
  }
  if (in) eps.push_back(cur);
  return eps;
}

std::string describe_stale_episode(const nlohmann::json& e) {
  const double at = e["stale_at_s"].get<double>();
  std::string out = fmt::format("stale input at {:.3f} s", at);
  if (!e["zero_force_at_s"].is_null())
    out += fmt::format(", force at zero {:.0f} ms later", (e["zero_force_at_s"].get<double>() - at) * 1e3);
  if (e["fresh_again_at_s"].is_null()) return out + ", never fresh again";
  const double fresh = e["fresh_again_at_s"].get<double>();
  return out + fmt::format(", fresh again at {:.3f} s ({:.2f} s stale)", fresh, fresh - at);
}

std::string publish_log_file(LcmComm& comm, bool leader, const std::string& path, std::int64_t config_hash,
                             std::int64_t instance_id) {
  const std::uintmax_t bytes = std::filesystem::file_size(path);
  if (bytes > kMaxCsvBytes)
    return fmt::format("{} not published on LCM: {} bytes, more than the {} MiB the tools read back", path, bytes,
                       kMaxCsvBytes >> 20);
  publish_station_log(comm, leader, read_csv(path), config_hash, instance_id);
  return "";
}

}  // namespace phaselead::tools
