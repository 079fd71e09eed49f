#include "engine/recorder.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "engine/interface.h"
#include "engine/path_kind.h"
#include "engine/questionnaire.h"
#include "engine/task.h"

namespace mimi {

namespace {
// The first line of SQLite's integrity report that names a problem, and how many more follow:
// the error stays one line.
std::string first_problem(const std::string& report) {
  std::istringstream lines(report);
  std::string line, first;
  int more = 0;
  while (std::getline(lines, line)) {
    if (line.empty() || line.starts_with("***")) continue;  // "*** in database main ***"
    if (first.empty())
      first = line;
    else
      ++more;
  }
  if (first.empty()) return report;
  return more ? first + "; and " + std::to_string(more) + " more" : first;
}

constexpr const char* kSchema = R"sql(
CREATE TABLE session(
  id INTEGER PRIMARY KEY CHECK (id = 1), task TEXT NOT NULL, config TEXT NOT NULL,
  seed INTEGER NOT NULL, participant INTEGER NOT NULL, phase_order TEXT NOT NULL,
  source TEXT NOT NULL, app_version TEXT NOT NULL, started_at TEXT NOT NULL, ended_at TEXT,
  status TEXT NOT NULL);
CREATE TABLE blocks(
  id INTEGER PRIMARY KEY, phase TEXT NOT NULL, phase_index INTEGER NOT NULL,
  params TEXT NOT NULL, acquisition TEXT NOT NULL, predicted_mean REAL, predicted_std REAL,
  optimizer_state TEXT, proposal_seconds REAL NOT NULL, mi REAL, mi_std REAL, true_reward REAL,
  wait_seconds REAL, scored_at TEXT);
CREATE TABLE episodes(
  id INTEGER PRIMARY KEY, block_id INTEGER NOT NULL REFERENCES blocks(id), idx INTEGER NOT NULL,
  seed INTEGER NOT NULL, goal TEXT NOT NULL, success INTEGER NOT NULL, true_reward REAL NOT NULL,
  length INTEGER NOT NULL, final_state TEXT NOT NULL, source_state TEXT,
  started_at TEXT NOT NULL, ended_at TEXT NOT NULL, UNIQUE (block_id, idx));
CREATE TABLE steps(
  episode_id INTEGER NOT NULL REFERENCES episodes(id), t INTEGER NOT NULL,
  wall_time REAL NOT NULL, state TEXT NOT NULL, command TEXT NOT NULL, action TEXT NOT NULL, device TEXT,
  PRIMARY KEY (episode_id, t)) WITHOUT ROWID;
CREATE TABLE questionnaire(
  phase TEXT NOT NULL, item INTEGER NOT NULL, question TEXT NOT NULL, likert INTEGER, text TEXT,
  PRIMARY KEY (phase, item));
CREATE TABLE events(id INTEGER PRIMARY KEY, time TEXT NOT NULL, kind TEXT NOT NULL, detail TEXT);
)sql";

// The first words of every RecordingWriteError.
std::string cannot_write(const std::string& file, const std::string& why) {
  return "cannot write " + file + " (sqlite: " + why + ")";
}

// SQLite's last error on db as an exception, naming the file: the environment's failures (a full
// disk, an I/O error, a read-only or vanished file) are RecordingWriteErrors, anything else a bug.
[[noreturn]] void throw_sqlite_error(sqlite3* db, std::string message) {
  // SQLite quotes what it could not parse, which in a damaged file are damaged bytes.
  for (char& c : message)
    if (c < 0x20 || c > 0x7e) c = '?';
  const char* file = sqlite3_db_filename(db, "main");
  const std::string where = file && *file ? std::string(file) : std::string("the recording");
  switch (sqlite3_errcode(db) & 0xff) {
    case SQLITE_FULL:
    case SQLITE_IOERR:
    case SQLITE_READONLY:
    case SQLITE_CANTOPEN:
    case SQLITE_PERM:
      throw RecordingWriteError(cannot_write(where, message) + "; what was committed before stays");
    default:
      throw std::runtime_error("sqlite: " + message + " in " + where);
  }
}

// One prepared statement; binds by position from 1, steps, resets.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK)
      throw_sqlite_error(db, sqlite3_errmsg(db));
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;

  Statement& bind(int i, long long v) { return check(sqlite3_bind_int64(stmt_, i, v)); }
  Statement& bind(int i, double v) { return check(sqlite3_bind_double(stmt_, i, v)); }
  Statement& bind(int i, const std::string& v) {
    return check(
        sqlite3_bind_text(stmt_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  Statement& bind_null(int i) { return check(sqlite3_bind_null(stmt_, i)); }
  Statement& bind(int i, const std::optional<double>& v) {
    return v ? bind(i, *v) : check(sqlite3_bind_null(stmt_, i));
  }
  // Returns true while there is a row to read.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc != SQLITE_DONE) throw_sqlite_error(db_, sqlite3_errmsg(db_));
    return false;
  }
  void run() {
    step();
    sqlite3_reset(stmt_);
  }
  void reset() { sqlite3_reset(stmt_); }
  // A stored number of another type (text where a number was, 2.5 for a count, an infinity) is
  // damage, read as 0 by SQLite's own getters; it is an error naming the column.
  long long integer(int col) const {
    if (sqlite3_column_type(stmt_, col) != SQLITE_INTEGER) throw damaged(col, "a whole number");
    return sqlite3_column_int64(stmt_, col);
  }
  double real(int col) const {
    const int type = sqlite3_column_type(stmt_, col);
    const double v = sqlite3_column_double(stmt_, col);
    if ((type != SQLITE_FLOAT && type != SQLITE_INTEGER) || !std::isfinite(v))
      throw damaged(col, "a finite number");
    return v;
  }
  bool is_null(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::optional<double> optional_real(int col) const {
    return is_null(col) ? std::nullopt : std::optional<double>(real(col));
  }
  std::string text(int col) const {
    const auto* p = sqlite3_column_text(stmt_, col);
    return p ? reinterpret_cast<const char*>(p) : "";
  }

 private:
  std::invalid_argument damaged(int col, const char* expected) const {
    const char* file = sqlite3_db_filename(db_, "main");
    const char* table = sqlite3_column_table_name(stmt_, col);
    const char* name = sqlite3_column_origin_name(stmt_, col);
    return std::invalid_argument(
        "recording " + std::string(file ? file : "") + " is damaged: its " +
        (table && name ? std::string(table) + "." + name : std::string("value")) + " is not " +
        expected);
  }
  Statement& check(int rc) {
    if (rc != SQLITE_OK) throw_sqlite_error(db_, sqlite3_errmsg(db_));
    return *this;
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

std::string vector_json(const Eigen::VectorXd& v) {
  return nlohmann::json(std::vector<double>(v.data(), v.data() + v.size())).dump();
}

// Stored values are read back as they were written; one that is not (a damaged file: a flipped
// byte passes SQLite's checks when it falls inside a value) is a clear error naming the recording
// and the column, never the damaged bytes.
std::invalid_argument damaged(const std::string& path, const char* column, const char* what) {
  return std::invalid_argument("recording " + path + " is damaged: its " + column + " " + what);
}

nlohmann::json parse_json(const std::string& text, const std::string& path, const char* column) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    throw damaged(path, column, "is not valid JSON");
  }
}

Eigen::VectorXd parse_vector(const std::string& text, const std::string& path, const char* column,
                             long size) {
  const nlohmann::json j = parse_json(text, path, column);
  if (!j.is_array() ||
      !std::all_of(j.begin(), j.end(), [](const auto& v) { return v.is_number(); }))
    throw damaged(path, column, "is not a list of numbers");
  if (static_cast<long>(j.size()) != size)
    throw damaged(path, column,
                  ("holds " + std::to_string(j.size()) + (j.size() == 1 ? " number" : " numbers") +
                   " where its task has " + std::to_string(size))
                      .c_str());
  const auto values = j.get<std::vector<double>>();
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<long>(values.size()));
}

nlohmann::json parse_json_or_null(const std::string& text, const std::string& path,
                                  const char* column) {
  return text.empty() ? nlohmann::json() : parse_json(text, path, column);
}

// Neither the file nor its folder can be written (a read-only mount, chattr +i): SQLite can then
// make no -shm index, which a WAL file needs even to be read.
bool on_unwritable_storage(const std::string& path) {
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  return ::access(path.c_str(), W_OK) != 0 ||
         ::access(folder.empty() ? "." : folder.c_str(), W_OK) != 0;
}

sqlite3* open_db(const std::string& path, int flags) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, flags, nullptr) != SQLITE_OK) {
    const std::string why = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    throw std::invalid_argument("cannot open recording " + path + ": " + why);
  }
  sqlite3_busy_timeout(db, 5000);
  return db;
}
}  // namespace

std::string utc_now() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, static_cast<int>(ms));
  return out;
}

void Recorder::exec(const char* sql) const {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string why = error ? error : "unknown error";
    sqlite3_free(error);
    throw_sqlite_error(db_, why);
  }
}

void Recorder::rollback() noexcept {
  if (!sqlite3_get_autocommit(db_)) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
}

std::optional<std::string> recording_path_in_use(const std::string& path) {
  if (std::filesystem::exists(path)) return "recording " + path + " already exists";
  // Those files hold the deleted recording's last pages: they are kept, and named.
  for (const char* suffix : {"-wal", "-journal"})
    if (std::filesystem::exists(path + suffix))
      return path + suffix + " is left from a recording deleted without it: " +
             "move it away (or delete it) to record to " + path;
  return std::nullopt;
}

void require_new_recording_path(const std::string& path) {
  if (const std::optional<std::string> why = recording_path_in_use(path))
    throw std::invalid_argument(*why);
}

Recorder Recorder::create(const std::string& path, const SessionRecord& s) {
  const VectorSizes sizes = task_vector_sizes(s.task);
  require_new_recording_path(path);
  std::filesystem::remove(path + "-shm");  // an index left beside no WAL holds nothing
  // The new file is built beside its final name and renamed once its session row is committed,
  // so a process killed meanwhile leaves no half-made recording under that name.
  const std::string building = path + ".creating";
  const auto remove_building = [&] {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(building + suffix);
  };
  remove_building();
  {
    Recorder r(open_db(building, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE), building);
    try {
      r.exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=FULL; PRAGMA foreign_keys=ON;");
      r.exec("BEGIN");
      r.exec(kSchema);
      r.exec(("PRAGMA user_version=" + std::to_string(kRecordingSchemaVersion)).c_str());
      Statement insert(
          r.db_,
          "INSERT INTO session(id, task, config, seed, participant, phase_order, source,"
          " app_version, started_at, status) VALUES (1, ?, ?, ?, ?, ?, ?, ?, ?, 'running')");
      insert.bind(1, s.task)
          .bind(2, s.config.dump())
          .bind(3, static_cast<long long>(s.seed))
          .bind(4, static_cast<long long>(s.participant))
          .bind(5, s.phase_order)
          .bind(6, s.source.dump())
          .bind(7, s.app_version)
          .bind(8, utc_now());
      insert.run();
      r.exec("COMMIT");
      // Checkpoint into the file itself before the rename (its WAL would stay under the old
      // name), and fail here if that cannot be written rather than rename an empty file.
      if (sqlite3_wal_checkpoint_v2(r.db_, nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr) !=
          SQLITE_OK)
        throw_sqlite_error(r.db_, sqlite3_errmsg(r.db_));
    } catch (...) {
      sqlite3_close(r.db_);
      r.db_ = nullptr;
      remove_building();
      throw;
    }
  }
  std::filesystem::rename(building, path);
  remove_building();
  Recorder r(open_db(path, SQLITE_OPEN_READWRITE), path);
  r.exec("PRAGMA synchronous=FULL; PRAGMA foreign_keys=ON;");
  r.sizes_ = sizes;
  return r;
}

Recorder Recorder::open(const std::string& path) {
  const PathKind kind = path_kind(path);
  if (kind == PathKind::nothing)
    throw std::invalid_argument("recording " + path + " does not exist");
  if (kind == PathKind::folder)
    throw std::invalid_argument("recording " + path + " is a folder, not a recording");
  if (kind != PathKind::regular_file)
    throw std::invalid_argument("recording " + path +
                                " is not a regular file (a device or a pipe)");
  if (on_unwritable_storage(path))
    throw std::invalid_argument("recording " + path +
                                " is on storage that cannot be written (read-only), so it cannot "
                                "take more: copy it to a writable folder");
  return open_checked(path, path, SQLITE_OPEN_READWRITE);
}

Recorder Recorder::open_checked(const std::string& path, const std::string& name, int flags) {
  Recorder r(open_db(name, flags), path);
  try {
    long long v = 0;
    {
      Statement version(r.db_, "PRAGMA user_version");
      version.step();
      v = version.integer(0);
    }
    if (v > kRecordingSchemaVersion)
      throw std::invalid_argument("recording " + path + " has schema version " + std::to_string(v) +
                                  ", newer than this mimi reads (" +
                                  std::to_string(kRecordingSchemaVersion) + ")");
    if (v < 1) throw std::invalid_argument(path + " is not a MIMI recording");
    {
      Statement check(r.db_, "PRAGMA quick_check");
      check.step();
      if (check.text(0) != "ok")
        throw std::invalid_argument("recording " + path + " is damaged (sqlite quick_check: " +
                                    first_problem(check.text(0)) + ")");
    }
    for (const char* table :
         {"session", "blocks", "episodes", "steps", "questionnaire", "events"}) {
      Statement has(r.db_, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?");
      has.bind(1, std::string(table));
      if (!has.step())
        throw std::invalid_argument("recording " + path + " is damaged: it has no " + table +
                                    " table");
    }
    {  // a row edited by hand to point at no block or episode: nothing could place it
      Statement orphan(r.db_, "PRAGMA foreign_key_check");
      if (orphan.step())
        throw std::invalid_argument("recording " + path + " is damaged: a row of its " +
                                    orphan.text(0) + " table refers to a row of " + orphan.text(2) +
                                    " that is not there");
    }
    if (v == 1)  // version 2 added the device reading of each step
      r.exec("BEGIN; ALTER TABLE steps ADD COLUMN device TEXT; PRAGMA user_version=2; COMMIT;");
    r.exec("PRAGMA foreign_keys=ON; PRAGMA synchronous=FULL;");
    Statement task(r.db_, "SELECT task FROM session WHERE id = 1");
    if (!task.step()) throw std::invalid_argument("recording " + path + " has no session row");
    try {
      r.sizes_ = task_vector_sizes(task.text(0));
    } catch (const std::invalid_argument&) {
      throw damaged(path, "session.task", "is not a task of this mimi (cursor, lander)");
    }
  } catch (const std::runtime_error& e) {
    // SQLite's own errors here mean the file is not a database (or is damaged).
    throw std::invalid_argument("recording " + path + " is damaged or not a MIMI recording (" +
                                e.what() + ")");
  }
  return r;
}

namespace {
// file:PATH?immutable=1, the path's bytes other than letters, digits, "/-._~" percent-encoded.
std::string immutable_uri(const std::string& path) {
  std::string uri = "file:";
  for (const unsigned char c : std::filesystem::absolute(path).string()) {
    if (std::isalnum(c) || std::strchr("/-._~", c)) {
      uri += static_cast<char>(c);
    } else {
      char hex[4];
      std::snprintf(hex, sizeof hex, "%%%02X", c);
      uri += hex;
    }
  }
  return uri + "?immutable=1";
}
}  // namespace

Recorder Recorder::open_to_read(const std::string& path) {
  const bool wal_left = std::filesystem::exists(path + "-wal");
  try {
    Recorder r = open(path);
    if (wal_left) sqlite3_db_config(r.db_, SQLITE_DBCONFIG_NO_CKPT_ON_CLOSE, 1, nullptr);
    return r;
  } catch (const std::invalid_argument&) {
    if (path_kind(path) != PathKind::regular_file || !on_unwritable_storage(path)) throw;
    std::error_code ec;
    if (wal_left && std::filesystem::file_size(path + "-wal", ec) > 0)
      throw std::invalid_argument("recording " + path +
                                  " is on storage that cannot be written, with its -wal beside "
                                  "it: copy the two to a writable folder to read it");
    // Nobody can write there, so nothing changes the file while it is read.
    return open_checked(path, immutable_uri(path), SQLITE_OPEN_READONLY | SQLITE_OPEN_URI);
  }
}

Recorder::~Recorder() {
  if (db_) sqlite3_close(db_);
}

Recorder::Recorder(Recorder&& other) noexcept
    : db_(other.db_),
      path_(std::move(other.path_)),
      sizes_(other.sizes_),
      write_guard_(std::move(other.write_guard_)) {
  other.db_ = nullptr;
}

Recorder::VectorSizes Recorder::task_vector_sizes(const std::string& task) {
  const std::unique_ptr<Task> t = make_task(task);  // throws for an unknown task
  const std::unique_ptr<Interface> iface = make_task_interface(task);
  t->reset(0);
  return {iface->space().size(), t->goal().size(), t->state().size(), iface->command_dim(),
          iface->action_dim()};
}

SessionRecord Recorder::session() const {
  Statement q(
      db_,
      "SELECT task, config, seed, participant, phase_order, source, app_version, started_at,"
      " ended_at, status FROM session WHERE id = 1");
  if (!q.step()) throw std::invalid_argument("recording " + path_ + " has no session row");
  SessionRecord s;
  s.task = q.text(0);
  s.config = parse_json(q.text(1), path_, "session.config");
  s.seed = static_cast<std::uint64_t>(q.integer(2));
  s.participant = static_cast<int>(q.integer(3));
  s.phase_order = q.text(4);
  s.source = parse_json(q.text(5), path_, "session.source");
  s.app_version = q.text(6);
  s.started_at = q.text(7);
  s.ended_at = q.text(8);
  s.status = q.text(9);
  if (s.phase_order != "AB" && s.phase_order != "BA")
    throw damaged(path_, "session.phase_order", "is not AB or BA");
  if (s.status != "running" && s.status != "aborted" && s.status != "finished")
    throw damaged(path_, "session.status", "is not running, aborted or finished");
  return s;
}

void Recorder::set_status(const std::string& status) {
  guard_write();
  Statement q(db_, "UPDATE session SET status = ?, ended_at = ? WHERE id = 1");
  q.bind(1, status);
  if (status == "running")
    q.bind(2, std::optional<double>());
  else
    q.bind(2, utc_now());
  q.run();
}

int Recorder::add_block(const BlockRecord& b) {
  guard_write();
  Statement q(db_,
              "INSERT INTO blocks(phase, phase_index, params, acquisition, predicted_mean,"
              " predicted_std, optimizer_state, proposal_seconds) VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
  q.bind(1, b.phase)
      .bind(2, static_cast<long long>(b.phase_index))
      .bind(3, vector_json(b.params))
      .bind(4, b.acquisition)
      .bind(5, b.predicted_mean)
      .bind(6, b.predicted_std)
      .bind(7, b.optimizer_state.is_null() ? std::string() : b.optimizer_state.dump())
      .bind(8, b.proposal_seconds);
  q.run();
  return static_cast<int>(sqlite3_last_insert_rowid(db_));
}

void Recorder::set_block_score(int block_id, std::optional<double> mi, std::optional<double> mi_std,
                               double true_reward, double wait_seconds) {
  guard_write();
  Statement q(
      db_,
      "UPDATE blocks SET mi = ?, mi_std = ?, true_reward = ?, wait_seconds = ?, scored_at = ?"
      " WHERE id = ?");
  q.bind(1, mi)
      .bind(2, mi_std)
      .bind(3, true_reward)
      .bind(4, wait_seconds)
      .bind(5, utc_now())
      .bind(6, static_cast<long long>(block_id));
  q.run();
}

void Recorder::add_episode(const EpisodeRecord& e) {
  guard_write();
  exec("BEGIN IMMEDIATE");
  try {
    Statement ep(db_,
                 "INSERT INTO episodes(block_id, idx, seed, goal, success, true_reward, length,"
                 " final_state, source_state, started_at, ended_at) VALUES (?, ?, ?, ?, ?, ?, ?, "
                 "?, ?, ?, ?)");
    ep.bind(1, static_cast<long long>(e.block_id))
        .bind(2, static_cast<long long>(e.index))
        .bind(3, static_cast<long long>(e.seed))
        .bind(4, vector_json(e.goal))
        .bind(5, static_cast<long long>(e.success))
        .bind(6, e.true_reward)
        .bind(7, static_cast<long long>(e.length))
        .bind(8, vector_json(e.final_state))
        .bind(9, e.source_state.is_null() ? std::string() : e.source_state.dump())
        .bind(10, e.started_at)
        .bind(11, e.ended_at);
    ep.run();
    const long long id = sqlite3_last_insert_rowid(db_);
    Statement st(db_,
                 "INSERT INTO steps(episode_id, t, wall_time, state, command, action, device)"
                 " VALUES (?, ?, ?, ?, ?, ?, ?)");
    for (const StepRecord& s : e.steps) {
      st.bind(1, id)
          .bind(2, static_cast<long long>(s.t))
          .bind(3, s.wall_time)
          .bind(4, vector_json(s.state))
          .bind(5, vector_json(s.command))
          .bind(6, vector_json(s.action));
      if (s.device.is_null())
        st.bind_null(7);
      else
        st.bind(7, s.device.dump());
      st.run();
    }
    exec("COMMIT");
  } catch (const RecordingWriteError&) {
    const std::string why = sqlite3_errmsg(db_);  // before the rollback resets it
    rollback();
    throw RecordingWriteError(cannot_write(path_, why) + ": episode " +
                              std::to_string(e.index + 1) + " of block " +
                              std::to_string(e.block_id) +
                              " was not committed; every episode before it is kept, and the "
                              "session resumes from there once the problem is fixed");
  } catch (...) {
    rollback();
    throw;
  }
}

std::string QuestionnaireRecord::question(std::size_t item) const {
  if (item < questions.size()) return questions[item];
  return item < kLikertItems.size() ? kLikertItems[item] : kStrategyQuestion;
}

void Recorder::add_questionnaire(const QuestionnaireRecord& a) {
  guard_write();
  exec("BEGIN IMMEDIATE");
  try {
    Statement q(db_,
                "INSERT OR REPLACE INTO questionnaire(phase, item, question, likert, text) VALUES "
                "(?, ?, ?, ?, ?)");
    for (std::size_t i = 0; i < a.likert.size() && i < 4; ++i) {
      q.bind(1, a.phase)
          .bind(2, static_cast<long long>(i))
          .bind(3, a.question(i))
          .bind(4, static_cast<long long>(a.likert[i]))
          .bind(5, std::string());
      q.run();
    }
    q.bind(1, a.phase)
        .bind(2, 4LL)
        .bind(3, a.question(4))
        .bind(4, std::optional<double>())
        .bind(5, a.text);
    q.run();
    exec("COMMIT");
  } catch (...) {
    rollback();
    throw;
  }
}

void Recorder::add_event(const std::string& kind, const std::string& detail,
                         const std::string& time) {
  guard_write();
  Statement q(db_, "INSERT INTO events(time, kind, detail) VALUES (?, ?, ?)");
  q.bind(1, time.empty() ? utc_now() : time).bind(2, kind).bind(3, detail);
  q.run();
}

std::string Recorder::merge_wal() {
  guard_write();
  int logged = 0, merged = 0;
  const int rc =
      sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_PASSIVE, &logged, &merged);
  if (rc == SQLITE_BUSY) return "";  // a reader is in the way: merged when the last one closes
  if (rc != SQLITE_OK) return sqlite3_errmsg(db_);
  return "";
}

std::vector<BlockRecord> Recorder::blocks() const {
  Statement q(db_,
              "SELECT id, phase, phase_index, params, acquisition, predicted_mean, predicted_std,"
              " optimizer_state, proposal_seconds, mi, mi_std, true_reward, wait_seconds"
              " FROM blocks ORDER BY id");
  std::vector<BlockRecord> out;
  while (q.step()) {
    BlockRecord b;
    b.id = static_cast<int>(q.integer(0));
    b.phase = q.text(1);
    if (b.phase != "practice" && b.phase != "A" && b.phase != "B")
      throw damaged(path_, "blocks.phase", "is not practice, A or B");
    b.phase_index = static_cast<int>(q.integer(2));
    b.params = parse_vector(q.text(3), path_, "blocks.params", sizes_.params);
    b.acquisition = q.text(4);
    b.predicted_mean = q.optional_real(5);
    b.predicted_std = q.optional_real(6);
    b.optimizer_state = parse_json_or_null(q.text(7), path_, "blocks.optimizer_state");
    b.proposal_seconds = q.real(8);
    b.mi = q.optional_real(9);
    b.mi_std = q.optional_real(10);
    b.true_reward = q.optional_real(11);
    b.wait_seconds = q.is_null(12) ? 0.0 : q.real(12);
    out.push_back(std::move(b));
  }
  return out;
}

int Recorder::episode_count() const {
  Statement q(db_, "SELECT count(*) FROM episodes");
  q.step();
  return static_cast<int>(q.integer(0));
}

std::vector<EpisodeRecord> Recorder::episodes(int block_id, bool with_steps) const {
  return read_episodes("block_id = ? ORDER BY idx", block_id, with_steps);
}

EpisodeRecord Recorder::episode(int episode_id, bool with_steps) const {
  std::vector<EpisodeRecord> found = read_episodes("id = ?", episode_id, with_steps);
  if (found.empty())
    throw std::invalid_argument("recording " + path_ + " has no episode " +
                                std::to_string(episode_id));
  return std::move(found.front());
}

std::vector<EpisodeRecord> Recorder::read_episodes(const char* where, long long key,
                                                   bool with_steps) const {
  Statement q(db_,
              (std::string("SELECT id, idx, seed, goal, success, true_reward, length, final_state,"
                           " source_state, started_at, ended_at, block_id FROM episodes WHERE ") +
               where)
                  .c_str());
  q.bind(1, key);
  Statement steps(db_,
                  "SELECT t, wall_time, state, command, action, device FROM steps WHERE episode_id "
                  "= ? ORDER BY t");
  std::vector<EpisodeRecord> out;
  while (q.step()) {
    EpisodeRecord e;
    e.id = static_cast<int>(q.integer(0));
    e.block_id = static_cast<int>(q.integer(11));
    e.index = static_cast<int>(q.integer(1));
    e.seed = static_cast<std::uint64_t>(q.integer(2));
    e.goal = parse_vector(q.text(3), path_, "episodes.goal", sizes_.goal);
    e.success = q.integer(4) != 0;
    e.true_reward = q.real(5);
    e.length = static_cast<int>(q.integer(6));
    e.final_state = parse_vector(q.text(7), path_, "episodes.final_state", sizes_.state);
    e.source_state = parse_json_or_null(q.text(8), path_, "episodes.source_state");
    e.started_at = q.text(9);
    e.ended_at = q.text(10);
    if (with_steps) {
      steps.bind(1, q.integer(0));
      while (steps.step())
        e.steps.push_back({static_cast<int>(steps.integer(0)), steps.real(1),
                           parse_vector(steps.text(2), path_, "steps.state", sizes_.state),
                           parse_vector(steps.text(3), path_, "steps.command", sizes_.command),
                           parse_vector(steps.text(4), path_, "steps.action", sizes_.action),
                           steps.is_null(5)
                               ? nlohmann::json()
                               : parse_json_or_null(steps.text(5), path_, "steps.device")});
      steps.reset();
      // A finished episode is committed with all its steps: a step missing, or one too many, is
      // damage (a transition across the gap would be scored as if the cursor had jumped).
      const auto damaged_episode = [&](const std::string& what) {
        return std::invalid_argument("recording " + path_ + " is damaged: episode " +
                                     std::to_string(e.id) + " of length " +
                                     std::to_string(e.length) + " has " + what);
      };
      if (static_cast<int>(e.steps.size()) != e.length)
        throw damaged_episode(std::to_string(e.steps.size()) + " step rows");
      for (std::size_t t = 0; t < e.steps.size(); ++t)
        if (e.steps[t].t != static_cast<int>(t))
          throw damaged_episode("no step " + std::to_string(t));
    }
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<QuestionnaireRecord> Recorder::questionnaires() const {
  Statement q(db_,
              "SELECT phase, item, likert, text, question FROM questionnaire ORDER BY phase, item");
  std::vector<QuestionnaireRecord> out;
  while (q.step()) {
    if (out.empty() || out.back().phase != q.text(0)) out.push_back({q.text(0), {}, "", {}});
    if (q.integer(1) < 4)
      out.back().likert.push_back(static_cast<int>(q.integer(2)));
    else
      out.back().text = q.text(3);
    out.back().questions.push_back(q.text(4));
  }
  return out;
}

std::vector<EventRecord> Recorder::event_records() const {
  Statement q(db_, "SELECT time, kind, detail FROM events ORDER BY id");
  std::vector<EventRecord> out;
  while (q.step()) out.push_back({q.text(0), q.text(1), q.text(2)});
  return out;
}

std::vector<std::pair<std::string, std::string>> Recorder::events() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (EventRecord& e : event_records()) out.emplace_back(std::move(e.kind), std::move(e.detail));
  return out;
}

}  // namespace mimi
