// Helpers for the calibdb tests: a temporary directory removed afterwards, and direct SQLite
// access for looking at a database file the way another program would.
#pragma once

#include <sqlite3.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fdm/calibdb/database.h"
#include "fdm/calibdb/fitting.h"

namespace fdm::calibdb::testing {

class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "calibdb-test-XXXXXX").string();
    path_ = ::mkdtemp(pattern.data()) ? pattern : std::string();
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string File(const std::string& name) const { return path_ + "/" + name; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// A plain SQLite connection to a database file, independent of CalibrationDb.
class RawDb {
 public:
  explicit RawDb(const std::string& path, bool create = false) {
    sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0),
                    nullptr);
  }
  ~RawDb() { sqlite3_close_v2(db_); }
  RawDb(const RawDb&) = delete;
  RawDb& operator=(const RawDb&) = delete;

  // Runs statements; returns SQLite's message, empty on success.
  std::string Exec(const std::string& sql) {
    char* err = nullptr;
    int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err);
    std::string out = rc == SQLITE_OK ? "" : (err ? err : sqlite3_errstr(rc));
    sqlite3_free(err);
    return out;
  }
  // The first column of the first row as text ("" when there is none).
  std::string Text(const std::string& sql) {
    sqlite3_stmt* s = nullptr;
    std::string out;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr) == SQLITE_OK &&
        sqlite3_step(s) == SQLITE_ROW && sqlite3_column_text(s, 0)) {
      out = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
    }
    sqlite3_finalize(s);
    return out;
  }
  int64_t Int(const std::string& sql) {
    const std::string t = Text(sql);
    return t.empty() ? -1 : std::stoll(t);
  }

 private:
  sqlite3* db_ = nullptr;
};

// A fixed clock, so recorded times are predictable.
inline OpenOptions FixedClockOptions() {
  OpenOptions o;
  o.clock = [] {
    return std::chrono::system_clock::time_point(std::chrono::seconds(1'800'000'000));
  };
  return o;
}

// The continuous model's width, for generating synthetic measurements.
inline double TrueWidth(const ContinuousCoefficients& k, double h_mm, double v, double q) {
  return q / (h_mm * v) * (k.k0 + k.k1_per_mm * h_mm) + k.c0_mm + k.c1 * h_mm;
}

// Synthetic measurements from `k` at the four block thicknesses, `per_thickness` flows each,
// spread over widths 0.33 (or 0.03 mm above the layer) to 0.95 mm, with a deterministic +-noise_mm
// pattern.
std::vector<FitPoint> SyntheticPoints(const ContinuousCoefficients& k, double v, int per_thickness,
                                      double noise_mm);

// Measurement records for the same points.
std::vector<Measurement> AsMeasurements(const std::vector<FitPoint>& points);

}  // namespace fdm::calibdb::testing
