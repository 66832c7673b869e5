#pragma once
// A small RAII layer over the SQLite C API. Every failure is a Status whose message carries
// sqlite3_errmsg and the SQL; values reach SQL only through bound parameters.
#include <sqlite3.h>

#include <chrono>
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "status.h"

namespace pipeflow::server::sqlite {

class Statement;

// How hard a commit waits for the disk. FULL survives power loss; NORMAL (in WAL mode) may lose the
// last transactions on power loss but never corrupts the file.
enum class Synchronous { full, normal };

class Database {
 public:
  struct Options {
    int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
    Synchronous synchronous = Synchronous::full;
    std::chrono::milliseconds busy_timeout{5000};
  };

  // Opens (or creates) the file in WAL mode with foreign keys on. ":memory:" opens a private
  // in-memory database, which has no WAL.
  static Result<Database> open(const std::filesystem::path& path, const Options& options);

  // Compiles one statement.
  Result<Statement> prepare(std::string_view sql);
  // Runs SQL without parameters, possibly several statements (a schema, a pragma).
  Status execute(const std::string& sql);
  // PRAGMA integrity_check: ok, or INTERNAL with what it found.
  Status check_integrity();

  std::int64_t last_insert_rowid() const { return sqlite3_last_insert_rowid(db_.get()); }
  // Rows changed by the last INSERT, UPDATE or DELETE.
  int changes() const { return sqlite3_changes(db_.get()); }
  sqlite3* handle() const { return db_.get(); }

 private:
  struct Close {
    void operator()(sqlite3* db) const { sqlite3_close_v2(db); }
  };
  explicit Database(sqlite3* db) : db_(db) {}
  std::unique_ptr<sqlite3, Close> db_;
};

// Bytes stored as a BLOB (a serialized message), not as text.
struct Blob {
  std::string bytes;
};

// A prepared statement, finalized when destroyed. Binding methods return the statement so that
// bindings read as one expression; a binding error is kept and returned by the next step().
class Statement {
 public:
  Statement(Statement&&) = default;
  Statement& operator=(Statement&&) = default;

  template <std::integral T>
  Statement& bind(int index, T value) {
    return check_bind(sqlite3_bind_int64(stmt_.get(), index, static_cast<sqlite3_int64>(value)), index);
  }
  Statement& bind(int index, double value);
  Statement& bind(int index, std::string_view value);  // copied by SQLite
  Statement& bind(int index, const Blob& value);        // copied by SQLite
  Statement& bind(int index, std::nullopt_t);
  template <class T>
  Statement& bind(int index, const std::optional<T>& value) {
    return value ? bind(index, *value) : bind(index, std::nullopt);
  }
  // By name, including its prefix: bind(":job", 7).
  template <class T>
  Statement& bind(std::string_view name, const T& value) {
    return bind(parameter_index(name), value);
  }

  // Runs until the next row (true) or the end (false).
  Result<bool> step();
  // Runs to the end, ignoring rows (an INSERT, UPDATE or DELETE).
  Status run();
  // Makes the statement ready to run again with new bindings (the old ones are cleared).
  void reset();

  template <class T>
  T column(int index) const {
    if constexpr (std::same_as<T, std::string>) {
      const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt_.get(), index));
      return text ? std::string(text, sqlite3_column_bytes(stmt_.get(), index)) : std::string();
    } else if constexpr (std::same_as<T, Blob>) {
      const auto* bytes = static_cast<const char*>(sqlite3_column_blob(stmt_.get(), index));
      return Blob{bytes ? std::string(bytes, sqlite3_column_bytes(stmt_.get(), index)) : std::string()};
    } else if constexpr (std::same_as<T, double>) {
      return sqlite3_column_double(stmt_.get(), index);
    } else if constexpr (std::integral<T>) {
      return static_cast<T>(sqlite3_column_int64(stmt_.get(), index));
    } else {  // std::optional<U>: empty for NULL
      if (sqlite3_column_type(stmt_.get(), index) == SQLITE_NULL) return std::nullopt;
      return column<typename T::value_type>(index);
    }
  }

  std::string_view sql() const { return sqlite3_sql(stmt_.get()); }

 private:
  friend class Database;
  struct Finalize {
    void operator()(sqlite3_stmt* stmt) const { sqlite3_finalize(stmt); }
  };
  Statement(sqlite3* db, sqlite3_stmt* stmt) : db_(db), stmt_(stmt) {}
  Statement& check_bind(int rc, int index);
  int parameter_index(std::string_view name) const;

  sqlite3* db_;
  std::unique_ptr<sqlite3_stmt, Finalize> stmt_;
  Status bind_error_;
};

// BEGIN IMMEDIATE: takes the write lock at the start, so a transaction never fails halfway for
// want of it. Rolled back when destroyed without commit().
class Transaction {
 public:
  static Result<Transaction> begin_immediate(Database& db);
  Transaction(Transaction&& other) noexcept : db_(std::exchange(other.db_, nullptr)) {}
  Transaction& operator=(Transaction&&) = delete;
  ~Transaction();

  Status commit();

 private:
  explicit Transaction(Database& db) : db_(&db) {}
  Database* db_;  // null once committed or rolled back
};

// The error of the connection's last call, naming the SQL it ran.
Status error(sqlite3* db, std::string_view sql);

}  // namespace pipeflow::server::sqlite
