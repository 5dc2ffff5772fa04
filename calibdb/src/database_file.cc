#include "database_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string_view>

#include <fmt/format.h>

#include "fdm/sqlite/sqlite.h"
#include "schema.h"

namespace fdm::calibdb {
namespace {

constexpr std::string_view kSqliteMagic{"SQLite format 3\0", 16};
constexpr size_t kHeaderBytes = 100;

uint32_t BigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

bool Exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

std::string FolderOf(const std::string& path) {
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

Status Foreign(const std::string& path, const std::string& what) {
  return Status::DataError(fmt::format(
      "{}: not an fdmd calibration database: {}; the file was left as it is", path, what));
}

// The tables of an SQLite file that has no application id, read without a lock or a side file.
Result<std::string> TableSummary(const std::string& path, int64_t& tables) {
  FDM_ASSIGN_OR_RETURN(sql::Connection db,
                       sql::Connection::Open(SqliteFileUri(path, "immutable=1"),
                                             SQLITE_OPEN_READONLY | SQLITE_OPEN_URI));
  FDM_ASSIGN_OR_RETURN(tables,
                       db.QueryInt("SELECT count(*) FROM sqlite_schema WHERE type = 'table'"));
  FDM_ASSIGN_OR_RETURN(sql::Statement s,
                       db.Prepare("SELECT name FROM sqlite_schema WHERE type = 'table' "
                                  "ORDER BY rowid LIMIT 3"));
  std::string names;
  for (;;) {
    FDM_ASSIGN_OR_RETURN(bool row, s.Step());
    if (!row) break;
    names += names.empty() ? "" : ", ";
    names += s.Text(0);
  }
  if (tables > 3) names += ", ...";
  return names;
}

}  // namespace

std::string SqliteFileUri(const std::string& path, const std::string& query) {
  std::string uri = "file:";
  for (char c : path) {
    if (c == '%' || c == '?' || c == '#') {
      uri += fmt::format("%{:02x}", static_cast<unsigned char>(c));
    } else {
      uri += c;
    }
  }
  return uri + "?" + query;
}

Result<DatabaseFile> InspectDatabaseFile(const std::string& path) {
  DatabaseFile out;
  // O_NONBLOCK: a FIFO at the path must not block the open (it is refused below).
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    if (errno == ENOENT) return out;
    return Status::NotFound(fmt::format("{}: cannot be read: {}", path, std::strerror(errno)));
  }
  struct stat st {};
  unsigned char header[kHeaderBytes] = {};
  ssize_t got = 0;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
    while (got < static_cast<ssize_t>(kHeaderBytes)) {
      const ssize_t n = ::read(fd, header + got, kHeaderBytes - static_cast<size_t>(got));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      got += n;
    }
  }
  const int read_errno = errno;
  ::close(fd);
  if (S_ISDIR(st.st_mode)) return Status::NotFound(path + ": is a directory, not a database file");
  if (!S_ISREG(st.st_mode)) return Status::NotFound(path + ": is not a regular file");
  if (got < 0 || (got < static_cast<ssize_t>(kHeaderBytes) && got < st.st_size)) {
    return Status::NotFound(fmt::format("{}: cannot be read: {}", path, std::strerror(read_errno)));
  }
  out.reader_may_create_wal_files =
      st.st_uid == ::geteuid() && ::access(FolderOf(path).c_str(), W_OK) == 0;
  out.wal_files = Exists(path + "-wal") && Exists(path + "-shm");
  if (st.st_size == 0) {
    out.kind = DatabaseFile::Kind::kEmpty;
    return out;
  }
  if (got < static_cast<ssize_t>(kHeaderBytes) ||
      std::string_view(reinterpret_cast<const char*>(header), kSqliteMagic.size()) !=
          kSqliteMagic) {
    return Foreign(path, fmt::format("it is a {}-byte file without the SQLite header",
                                     static_cast<int64_t>(st.st_size)));
  }
  out.wal_mode = header[18] == 2;
  out.user_version = static_cast<int32_t>(BigEndian32(header + 60));
  const uint32_t application_id = BigEndian32(header + 68);
  if (application_id == static_cast<uint32_t>(kApplicationId)) {
    out.kind = DatabaseFile::Kind::kCalibration;
    return out;
  }
  if (application_id != 0) {
    return Foreign(path, fmt::format("it is another program's SQLite database (application id "
                                     "0x{:08x}, user version {})",
                                     application_id, out.user_version));
  }
  // No application id in the header. A calibration database being created, or one whose last
  // writer died before a checkpoint, has its schema in the WAL only: the connection decides.
  struct stat wal {};
  if (out.wal_mode && ::stat((path + "-wal").c_str(), &wal) == 0 && wal.st_size > 0) {
    out.kind = DatabaseFile::Kind::kCalibration;
    return out;
  }
  int64_t tables = 0;
  Result<std::string> names = TableSummary(path, tables);
  if (!names) {
    return Foreign(path, "it has the SQLite header but cannot be read as a database (" +
                             names.error().message() + ")");
  }
  if (tables > 0 || out.user_version != 0) {
    return Foreign(path, fmt::format("it is another program's SQLite database (application id 0, "
                                     "user version {}, {} table{}{}{})",
                                     out.user_version, tables, tables == 1 ? "" : "s",
                                     tables > 0 ? ": " : "", *names));
  }
  out.kind = DatabaseFile::Kind::kEmpty;
  return out;
}

}  // namespace fdm::calibdb
