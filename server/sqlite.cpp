#include "sqlite.h"

namespace pipeflow::server::sqlite {

Status error(sqlite3* db, std::string_view sql) {
  return Status(StatusCode::internal, std::string(sqlite3_errmsg(db)) + " (SQLite error " +
                                          std::to_string(sqlite3_extended_errcode(db)) + ") in: " + std::string(sql));
}

Result<Database> Database::open(const std::filesystem::path& path, const Options& options) {
  sqlite3* handle = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &handle, options.flags | SQLITE_OPEN_EXRESCODE, nullptr);
  Database db(handle);  // owns the handle even when opening failed
  if (rc != SQLITE_OK) {
    if (!handle) return Status(StatusCode::internal, "out of memory opening " + path.string());
    return error(handle, "open " + path.string());
  }
  sqlite3_busy_timeout(handle, static_cast<int>(options.busy_timeout.count()));

  PIPEFLOW_ASSIGN_OR_RETURN(auto journal_mode, db.prepare("PRAGMA journal_mode = WAL"));
  PIPEFLOW_ASSIGN_OR_RETURN(const bool has_row, journal_mode.step());
  const bool in_memory = *sqlite3_db_filename(handle, "main") == '\0';
  if (!has_row || (journal_mode.column<std::string>(0) != "wal" && !in_memory)) {
    return Status(StatusCode::internal, "cannot switch " + path.string() + " to WAL mode");
  }
  journal_mode.reset();
  PIPEFLOW_RETURN_IF_ERROR(db.execute(options.synchronous == Synchronous::full ? "PRAGMA synchronous = FULL"
                                                                               : "PRAGMA synchronous = NORMAL"));
  PIPEFLOW_RETURN_IF_ERROR(db.execute("PRAGMA foreign_keys = ON"));
  return db;
}

Result<Statement> Database::prepare(std::string_view sql) {
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db_.get(), sql.data(), static_cast<int>(sql.size()), &stmt, nullptr) != SQLITE_OK) {
    return error(db_.get(), sql);
  }
  return Statement(db_.get(), stmt);
}

Status Database::execute(const std::string& sql) {
  if (sqlite3_exec(db_.get(), sql.c_str(), nullptr, nullptr, nullptr) != SQLITE_OK) return error(db_.get(), sql);
  return Status();
}

Status Database::check_integrity() {
  PIPEFLOW_ASSIGN_OR_RETURN(auto check, prepare("PRAGMA integrity_check"));
  std::string problems;
  for (;;) {
    PIPEFLOW_ASSIGN_OR_RETURN(const bool has_row, check.step());
    if (!has_row) break;
    if (const auto line = check.column<std::string>(0); line != "ok") problems += line + "\n";
  }
  if (!problems.empty()) return Status(StatusCode::internal, "integrity_check: " + problems);
  return Status();
}

Statement& Statement::check_bind(int rc, int index) {
  if (rc != SQLITE_OK && bind_error_.ok()) {
    bind_error_ =
        Status(StatusCode::internal, "binding parameter " + std::to_string(index) + ": " + error(db_, sql()).message());
  }
  return *this;
}

Statement& Statement::bind(int index, double value) {
  return check_bind(sqlite3_bind_double(stmt_.get(), index, value), index);
}

Statement& Statement::bind(int index, std::string_view value) {
  return check_bind(sqlite3_bind_text64(stmt_.get(), index, value.data(), value.size(), SQLITE_TRANSIENT, SQLITE_UTF8),
                    index);
}

Statement& Statement::bind(int index, const Blob& value) {
  return check_bind(sqlite3_bind_blob64(stmt_.get(), index, value.bytes.data(), value.bytes.size(), SQLITE_TRANSIENT),
                    index);
}

Statement& Statement::bind(int index, std::nullopt_t) {
  return check_bind(sqlite3_bind_null(stmt_.get(), index), index);
}

int Statement::parameter_index(std::string_view name) const {
  // 0 for an unknown name, which the bind call then reports as out of range.
  return sqlite3_bind_parameter_index(stmt_.get(), std::string(name).c_str());
}

Result<bool> Statement::step() {
  if (!bind_error_.ok()) return bind_error_;
  switch (sqlite3_step(stmt_.get())) {
    case SQLITE_ROW:
      return true;
    case SQLITE_DONE:
      return false;
    default:
      return error(db_, sql());
  }
}

Status Statement::run() {
  for (;;) {
    PIPEFLOW_ASSIGN_OR_RETURN(const bool has_row, step());
    if (!has_row) return Status();
  }
}

void Statement::reset() {
  // sqlite3_reset repeats the last step's error, which step() has already reported.
  sqlite3_reset(stmt_.get());
  sqlite3_clear_bindings(stmt_.get());
  bind_error_ = Status();
}

Result<Transaction> Transaction::begin_immediate(Database& db) {
  PIPEFLOW_RETURN_IF_ERROR(db.execute("BEGIN IMMEDIATE"));
  return Transaction(db);
}

Status Transaction::commit() {
  Status status = db_->execute("COMMIT");
  if (status.ok()) db_ = nullptr;  // after a failed COMMIT the destructor rolls back
  return status;
}

Transaction::~Transaction() {
  // A rollback cannot fail in a way the caller could act on: SQLite rolls back anyway.
  if (db_) sqlite3_exec(db_->handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}

}  // namespace pipeflow::server::sqlite
