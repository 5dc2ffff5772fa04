// The schema's rows as records: the SELECT lists the database reads with and the functions that
// turn a row into a Machine, Nozzle, Profile, CalibrationRun or Measurement, plus the small
// helpers every part of the database shares (times, uids, comparing stored numbers).
//
// Thread-safety: pure functions over one Statement, which the caller owns.
#pragma once

#include <chrono>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "fdm/calibdb/records.h"
#include "fdm/sqlite/sqlite.h"

namespace fdm::calibdb {

// "2026-12-13T12:56:08Z".
std::string FormatTime(std::chrono::system_clock::time_point t);
// 128 random bits as 32 hex digits.
std::string NewUid();
// Equal to within 1e-9 relative: a number read back from SQLite against the one written.
bool Same(double a, double b);

// SELECT lists; each reader below names the one it reads, and the caller appends WHERE/ORDER.
extern const std::string_view kMachineSelect;      // ReadMachine(s, 0)
extern const std::string_view kNozzleSelect;       // ReadNozzle(s, 0)
extern const std::string_view kMaterialSelect;     // ReadMaterial
extern const std::string_view kProfileSelect;      // ReadProfile
extern const std::string_view kRunSelect;          // ReadRun
extern const std::string_view kMeasurementSelect;  // ReadMeasurement; `m` is measurements

// Each reads its columns from `c` on. Stored enums that this program does not know are a
// DataError naming the value.
Machine ReadMachine(const sql::Statement& s, int c);
Nozzle ReadNozzle(const sql::Statement& s, int c);
Material ReadMaterial(const sql::Statement& s);
Result<Profile> ReadProfile(const sql::Statement& s);
Result<CalibrationRun> ReadRun(const sql::Statement& s);
Measurement ReadMeasurement(const sql::Statement& s);

// Every row of a prepared query through `read` (returning T or Result<T>).
template <typename T, typename F>
Result<std::vector<T>> Collect(sql::Statement& stmt, F read) {
  std::vector<T> out;
  for (;;) {
    FDM_ASSIGN_OR_RETURN(const bool row, stmt.Step());
    if (!row) return out;
    if constexpr (std::is_same_v<std::invoke_result_t<F, const sql::Statement&>, Result<T>>) {
      FDM_ASSIGN_OR_RETURN(T value, read(stmt));
      out.push_back(std::move(value));
    } else {
      out.push_back(read(stmt));
    }
  }
}

// The first row of a prepared query through `read`, or NotFound(`missing`).
template <typename T, typename F>
Result<T> One(sql::Statement& stmt, F read, const std::string& missing) {
  FDM_ASSIGN_OR_RETURN(const bool row, stmt.Step());
  if (!row) return Status::NotFound(missing);
  return read(stmt);
}

// A stored enum read back: DataError naming the column and value when the program does not know
// it (a newer program or another writer stored it).
template <typename T>
Result<T> StoredEnum(Result<T> (*parse)(std::string_view), std::string_view column,
                     const std::string& text) {
  Result<T> v = parse(text);
  if (!v) return Status::DataError("stored " + std::string(column) + ": " + v.error().message());
  return v;
}

}  // namespace fdm::calibdb
