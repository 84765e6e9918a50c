// Honest results (issue 12): outputs are written through a temporary file and renamed only after
// every byte is on disk; a write error (a full disk, simulated with RLIMIT_FSIZE) is an error and
// leaves the previous complete file in place; the tuner checks stored cells against the
// configuration that produced them.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/resource.h>
#include <unistd.h>

#include "io/json_file.hpp"
#include "io/atomic_write.hpp"
#include "io/csv.hpp"
#include "tune/grid_cells.hpp"

using namespace phaselead;
using namespace phaselead::tools;
namespace fs = std::filesystem;

namespace {
fs::path output_dir() {
  const fs::path d = fs::temp_directory_path() / ("phaselead_out_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
bool leftover_temporaries(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) return true;
  return false;
}

/// Limits the size of any file this process writes (a full disk, as far as the writer can tell).
struct FileSizeLimit {
  rlimit old{};
  explicit FileSizeLimit(rlim_t bytes) {
    std::signal(SIGXFSZ, SIG_IGN);  // writes beyond the limit fail with EFBIG instead
    getrlimit(RLIMIT_FSIZE, &old);
    rlimit l = old;
    l.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &l);
  }
  ~FileSizeLimit() { setrlimit(RLIMIT_FSIZE, &old); }
};
}  // namespace

TEST(SafeOutput, CompleteFileOrNothingUnderTheFinalName) {
  const fs::path p = output_dir() / "result.json";
  write_text_atomically(p.string(), "first complete result\n");
  EXPECT_EQ(slurp(p), "first complete result\n");
  // A writer that fails half-way: the earlier result stays, no temporary is left behind.
  EXPECT_THROW(write_file_atomically(p.string(), [](std::FILE* f) {
                 std::fputs("partial", f);
                 throw ToolError("simulated failure");
               }),
               ToolError);
  EXPECT_EQ(slurp(p), "first complete result\n");
  EXPECT_FALSE(leftover_temporaries(output_dir()));
}

TEST(SafeOutput, FullDiskIsAnErrorAndKeepsThePreviousFile) {
  const fs::path p = output_dir() / "big.csv";
  write_text_atomically(p.string(), "t,y\n0,1\n");
  const std::string big(1 << 20, 'x');
  {
    FileSizeLimit limit(64 * 1024);
    EXPECT_THROW(write_text_atomically(p.string(), big), ToolError);
    std::vector<double> t(100000, 1.0);
    EXPECT_THROW(write_csv(p.string(), {"t"}, {&t}), ToolError);
    std::string err;
    EXPECT_FALSE(write_json(p.string(), nlohmann::json{{"blob", big}}, &err));
    EXPECT_NE(err.find("write failed"), std::string::npos) << err;
  }
  EXPECT_EQ(slurp(p), "t,y\n0,1\n");
  EXPECT_FALSE(leftover_temporaries(output_dir()));
}

TEST(SafeOutput, UnwritableDirectoryIsAnError) {
  EXPECT_THROW(write_text_atomically("/proc/phaselead_no_such_dir/x.json", "x"), ToolError);
}

TEST(TuneCells, StoredCellsAreCheckedAgainstTheConfiguration) {
  SearchSpace sp;  // tau in [0.002, 10] s, delta in [1e-4, 10]
  const double dt = 1e-3;
  CellRow r;
  r.f_max = 3;
  r.delay_ms = 100;
  r.p.alpha = std::exp(-dt / 8.6);
  r.p.lambda = std::exp(-dt / 0.021);
  r.p.delta = 0.05;
  r.nc_steady = r.nc_exact_pooled = 0.3;
  r.rmse = 1e-3;
  r.evals = 100;
  r.near_best = 3;
  r.seconds = 2;
  r.nc_sig = {0.3, 0.31};
  CellMap good{{cell_key(3, 100), r}};
  EXPECT_NO_THROW(check_cells(good, "cells.csv", sp, dt, 8, 30));
  auto rejects = [&](auto mutate, const char* what) {
    CellRow b = r;
    mutate(b);
    try {
      check_cells(CellMap{{cell_key(3, 100), b}}, "cells.csv", sp, dt, 8, 30);
      ADD_FAILURE() << what << " was trusted";
    } catch (const ToolError& e) {
      EXPECT_NE(std::string(e.what()).find("cells.csv: cell f_max 3 Hz, delay 100 ms"), std::string::npos) << e.what();
    }
  };
  rejects([](CellRow& b) { b.p.alpha = 1.0; }, "alpha = 1");
  rejects([&](CellRow& b) { b.p.lambda = std::exp(-dt / 50.0); }, "tau_lambda 50 s outside [0.002, 10]");
  rejects([](CellRow& b) { b.p.delta = 100; }, "delta outside the range");
  rejects([](CellRow& b) { b.nc_sig[1] = -0.1; }, "negative NC");
  rejects([](CellRow& b) { b.evals = 1000; }, "more evaluations than starts x maxeval");
  rejects([](CellRow& b) { b.near_best = 9; }, "more starts near the best than starts");
  sp.tune_delta = false;
  sp.delta_fixed = 0.1;
  rejects([](CellRow&) {}, "delta 0.05 with a fixed delta of 0.1");
}
