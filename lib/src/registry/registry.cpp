#include "knotmark/registry.h"

#include <SQLiteCpp/SQLiteCpp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <map>

namespace knotmark {

StructureKey structure_key(PrimitiveKind kind, int degree_u, std::size_t poles_u, int degree_v, std::size_t poles_v) {
  // Directions in canonical order (a net may be seen with u and v exchanged); 16 bits a field.
  std::pair<std::uint64_t, std::uint64_t> a{std::uint64_t(degree_u), poles_u}, b{std::uint64_t(degree_v), poles_v};
  if (kind == PrimitiveKind::surface && b < a) std::swap(a, b);
  const std::uint64_t field = 0xffff;
  const std::uint64_t key = (std::uint64_t(kind == PrimitiveKind::curve) << 62) | ((a.first & 0xff) << 48) |
                            ((a.second & field) << 32) | ((b.first & 0xff) << 16) | (b.second & field);
  return StructureKey(key);
}

StructureKey structure_key(const PrimitiveRecord& p) {
  if (p.kind == PrimitiveKind::curve) return structure_key(p.kind, p.u.degree, p.u.pole_count());
  return structure_key(p.kind, p.u.degree, p.u.pole_count() - std::size_t(p.repeated_u), p.v.degree,
                       p.v.pole_count() - std::size_t(p.repeated_v));
}

namespace {

// Several batch workers may write at once; each waits this long for the lock before failing.
// Writes take the lock up front (BEGIN IMMEDIATE): a deferred transaction that reads first and then
// writes can meet another writer and fail with SQLITE_BUSY at once, without waiting.
constexpr int busy_timeout_ms = 30000;

// The schema's version, in SQLite's user_version: 0 is a registry from before marks had a state
// (migrated on open), a newer version than this one is refused rather than half understood.
constexpr int schema_version = 2;

constexpr const char* schema_sql = R"sql(
CREATE TABLE IF NOT EXISTS covers (
  id          INTEGER PRIMARY KEY,
  fingerprint BLOB NOT NULL UNIQUE,
  source_name TEXT NOT NULL,
  source_hash TEXT NOT NULL,
  slot_count  INTEGER NOT NULL,
  record      BLOB NOT NULL,
  created     TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS cover_primitives (
  cover_id    INTEGER NOT NULL REFERENCES covers(id),
  fingerprint BLOB NOT NULL
);
CREATE INDEX IF NOT EXISTS cover_primitives_by_fingerprint ON cover_primitives(fingerprint);
CREATE TABLE IF NOT EXISTS cover_structures (
  cover_id    INTEGER NOT NULL REFERENCES covers(id),
  structure   INTEGER NOT NULL,
  count       INTEGER NOT NULL
);
CREATE INDEX IF NOT EXISTS cover_structures_by_key ON cover_structures(structure);
CREATE TABLE IF NOT EXISTS marks (
  id          INTEGER PRIMARY KEY,
  cover_id    INTEGER NOT NULL REFERENCES covers(id),
  key_id      TEXT NOT NULL,
  recipient   TEXT NOT NULL,
  payload     BLOB NOT NULL,
  output_name TEXT NOT NULL,
  output_hash TEXT NOT NULL,
  created     TEXT NOT NULL,
  state       TEXT NOT NULL DEFAULT 'issued'
);
CREATE INDEX IF NOT EXISTS marks_by_cover ON marks(cover_id, key_id);
CREATE INDEX IF NOT EXISTS marks_by_output ON marks(output_hash);
)sql";

std::string utc_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

std::vector<std::uint8_t> blob(const SQLite::Column& column) {
  const auto* data = static_cast<const std::uint8_t*>(column.getBlob());
  return {data, data + column.getBytes()};
}

/// The rows (cover id, shared, total) of a cover lookup query.
std::vector<CoverMatch> cover_matches(SQLite::Statement& query) {
  std::vector<CoverMatch> matches;
  while (query.executeStep())
    matches.push_back({query.getColumn(0).getInt64(), std::size_t(query.getColumn(1).getInt64()),
                       std::size_t(query.getColumn(2).getInt64())});
  return matches;
}

Unexpected db_error(const char* what, const std::exception& e) {
  return fail(Errc::io_error, std::string("registry: ") + what + ": " + e.what());
}

/// A failed write (disk full, read-only, locked too long): nothing of it was recorded.
Unexpected write_error(const char* what, const std::exception& e) {
  return fail(Errc::write_failed, std::string("registry: ") + what + ": " + e.what());
}

/// Refuses, before anything is written to it, a database that is not a knotmark registry or is
/// of a newer schema. Errors: io_error.
Result<void> check_schema(SQLite::Database& db, const std::filesystem::path& path) {
  const int version = db.execAndGet("PRAGMA user_version").getInt();
  if (version > schema_version)
    return fail(Errc::io_error, path.string() + ": registry schema version " + std::to_string(version) +
                                    " is newer than this knotmark reads (" + std::to_string(schema_version) + ")");
  const int tables = db.execAndGet("SELECT COUNT(*) FROM sqlite_master WHERE type = 'table'").getInt();
  if (tables > 0 && !db.tableExists("covers"))
    return fail(Errc::io_error, path.string() + ": a database that is not a knotmark registry");
  return {};
}

/// Brings a registry of an older schema to this one (inside the caller's transaction).
void migrate(SQLite::Database& db) {
  bool has_state = false;
  SQLite::Statement columns(db, "PRAGMA table_info(marks)");
  while (columns.executeStep()) has_state |= columns.getColumn(1).getString() == "state";
  columns.reset();
  if (!has_state) db.exec("ALTER TABLE marks ADD COLUMN state TEXT NOT NULL DEFAULT 'issued'");
  db.exec("PRAGMA user_version = " + std::to_string(schema_version));
}

/// Whether a stored record has the slot table of `record`: the same primitives with the same
/// knots and weights, and the same slots. A record that differs (damaged, or made with another
/// offset code) would make every new mark of the cover unreadable by registry.
bool same_slot_table(const CoverRecord& stored, const CoverRecord& record) {
  auto same_knots = [](const KnotVector& a, const KnotVector& b) {
    return a.degree == b.degree && a.knots == b.knots && a.mults == b.mults;
  };
  if (stored.primitives.size() != record.primitives.size() || stored.slots.size() != record.slots.size()) return false;
  for (std::size_t i = 0; i < record.primitives.size(); ++i) {
    const PrimitiveRecord &a = stored.primitives[i], &b = record.primitives[i];
    if (a.fingerprint != b.fingerprint || a.kind != b.kind || !same_knots(a.u, b.u) || !same_knots(a.v, b.v) ||
        a.weights.rows != b.weights.rows || a.weights.cols != b.weights.cols || a.weights.w != b.weights.w)
      return false;
  }
  for (std::size_t i = 0; i < record.slots.size(); ++i)
    if (stored.slots[i].kind != record.slots[i].kind || stored.slots[i].primitive != record.slots[i].primitive)
      return false;
  return true;
}

void add_structures(SQLite::Database& db, std::int64_t cover_id, const CoverRecord& record) {
  std::map<StructureKey, std::int64_t> counts;
  for (const PrimitiveRecord& p : record.primitives) ++counts[structure_key(p)];
  SQLite::Statement insert(db, "INSERT INTO cover_structures (cover_id, structure, count) VALUES (?, ?, ?)");
  for (const auto& [key, count] : counts) {
    insert.bind(1, cover_id);
    insert.bind(2, key);
    insert.bind(3, count);
    insert.exec();
    insert.reset();
  }
}

}  // namespace

struct Registry::Impl {
  Impl(const std::filesystem::path& file, int flags) : path(file), db(file.string(), flags, busy_timeout_ms) {}
  std::filesystem::path path;
  SQLite::Database db;
};

Registry::Registry(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Registry::Registry(Registry&&) noexcept = default;
Registry& Registry::operator=(Registry&&) noexcept = default;
Registry::~Registry() = default;

namespace {
const int create_if_absent = SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE;
const int must_exist = SQLite::OPEN_READWRITE;
}  // namespace

Result<Registry> Registry::open(const std::filesystem::path& path) { return open_with(path, create_if_absent); }

Result<Registry> Registry::open_existing(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return fail(Errc::io_error, path.string() + ": no such registry");
  return open_with(path, must_exist);
}

Result<Registry> Registry::open_with(const std::filesystem::path& path, int sqlite_flags) {
  try {
    auto impl = std::make_unique<Impl>(path, sqlite_flags);
    if (auto ok = check_schema(impl->db, path); !ok) return Unexpected(ok.error());
    impl->db.exec("PRAGMA journal_mode=WAL");
    impl->db.exec("PRAGMA foreign_keys=ON");
    SQLite::Transaction transaction(impl->db, SQLite::TransactionBehavior::IMMEDIATE);
    impl->db.exec(schema_sql);
    migrate(impl->db);
    // A registry written before cover_structures existed: fill it from the stored records.
    SQLite::Statement missing(impl->db,
        "SELECT id, record FROM covers WHERE id NOT IN (SELECT cover_id FROM cover_structures)");
    while (missing.executeStep()) {
      auto record = deserialize_record(blob(missing.getColumn(1)));
      if (record) add_structures(impl->db, missing.getColumn(0).getInt64(), *record);
    }
    transaction.commit();
    return Registry(std::move(impl));
  } catch (const std::exception& e) {
    return db_error(("cannot open " + path.string()).c_str(), e);
  }
}

const std::filesystem::path& Registry::path() const noexcept { return impl_->path; }

Result<std::int64_t> Registry::add_cover(const Fingerprint& fingerprint, const std::string& source_name,
                                         const std::string& source_hash, const CoverRecord& record) {
  try {
    SQLite::Transaction transaction(impl_->db, SQLite::TransactionBehavior::IMMEDIATE);
    SQLite::Statement find(impl_->db, "SELECT id, record FROM covers WHERE fingerprint = ?");
    find.bind(1, fingerprint.data(), int(fingerprint.size()));
    if (find.executeStep()) {
      // A cover stored before face prints existed gets them now, so that verify can judge faces;
      // an assembly stored before instance locations existed gets them (moved copies pair).
      const std::int64_t id = find.getColumn(0).getInt64();
      auto stored = deserialize_record(blob(find.getColumn(1)));
      find.reset();
      if (!stored)
        return fail(Errc::parse_error, "registry: the stored record of cover " + std::to_string(id) +
                                           " is damaged (" + stored.error().message + "); no mark can be recorded against it");
      if (!read_alike(stored->settings, record.settings))
        return fail(Errc::invalid_argument, "registry: cover " + std::to_string(id) +
                                                " is recorded with other settings (--bits, --offset-range or --mac-bits); "
                                                "a mark made now could not be read back by registry");
      if (!same_slot_table(*stored, record))
        return fail(Errc::invalid_argument, "registry: cover " + std::to_string(id) +
                                                " is recorded with another slot table (damaged, or marked with other "
                                                "--bits or --offset-range); a mark made now could not be read back by registry");
      auto has_instances = [](const CoverRecord& r) {
        return std::any_of(r.primitives.begin(), r.primitives.end(),
                           [](const PrimitiveRecord& p) { return !p.instances.empty(); });
      };
      if ((record.faces && !stored->faces) || (has_instances(record) && !has_instances(*stored))) {
        const std::vector<std::uint8_t> bytes = serialize(record);
        SQLite::Statement update(impl_->db, "UPDATE covers SET record = ? WHERE id = ?");
        update.bind(1, bytes.data(), int(bytes.size()));
        update.bind(2, id);
        update.exec();
        transaction.commit();
      }
      return id;
    }

    const std::vector<std::uint8_t> bytes = serialize(record);
    SQLite::Statement insert(impl_->db,
        "INSERT INTO covers (fingerprint, source_name, source_hash, slot_count, record, created) "
        "VALUES (?, ?, ?, ?, ?, ?)");
    insert.bind(1, fingerprint.data(), int(fingerprint.size()));
    insert.bind(2, source_name);
    insert.bind(3, source_hash);
    insert.bind(4, static_cast<std::int64_t>(record.slots.size()));
    insert.bind(5, bytes.data(), int(bytes.size()));
    insert.bind(6, utc_now());
    insert.exec();
    const std::int64_t id = impl_->db.getLastInsertRowid();
    SQLite::Statement primitive(impl_->db, "INSERT INTO cover_primitives (cover_id, fingerprint) VALUES (?, ?)");
    for (const PrimitiveRecord& p : record.primitives) {
      primitive.bind(1, id);
      primitive.bind(2, p.fingerprint.data(), int(p.fingerprint.size()));
      primitive.exec();
      primitive.reset();
    }
    add_structures(impl_->db, id, record);
    transaction.commit();
    return id;
  } catch (const std::exception& e) {
    return write_error("adding a cover", e);
  }
}

Result<std::int64_t> Registry::add_mark(const MarkEntry& mark) {
  try {
    SQLite::Transaction transaction(impl_->db, SQLite::TransactionBehavior::IMMEDIATE);
    SQLite::Statement insert(impl_->db,
        "INSERT INTO marks (cover_id, key_id, recipient, payload, output_name, output_hash, created, state) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
    insert.bind(1, mark.cover_id);
    insert.bind(2, mark.key_id);
    insert.bind(3, mark.recipient);
    insert.bind(4, mark.payload.data(), int(mark.payload.size()));
    insert.bind(5, mark.output_name);
    insert.bind(6, mark.output_hash);
    insert.bind(7, utc_now());
    insert.bind(8, mark.pending ? "pending" : "issued");
    insert.exec();
    const std::int64_t id = impl_->db.getLastInsertRowid();
    transaction.commit();
    return id;
  } catch (const std::exception& e) {
    return write_error("adding a mark", e);
  }
}

namespace {

/// Runs `sql` (one statement on `id`, restricted to pending marks); exactly one row must change.
Result<void> change_pending_mark(SQLite::Database& db, const char* sql, std::int64_t id, const char* what) {
  try {
    SQLite::Statement change(db, sql);
    change.bind(1, id);
    if (change.exec() != 1) return fail(Errc::invalid_argument, "registry: no pending mark " + std::to_string(id));
    return {};
  } catch (const std::exception& e) {
    return write_error(what, e);
  }
}

}  // namespace

Result<void> Registry::confirm_mark(std::int64_t id) {
  return change_pending_mark(impl_->db, "UPDATE marks SET state = 'issued' WHERE id = ? AND state = 'pending'", id,
                             "confirming a mark");
}

Result<void> Registry::remove_pending_mark(std::int64_t id) {
  return change_pending_mark(impl_->db, "DELETE FROM marks WHERE id = ? AND state = 'pending'", id,
                             "removing a pending mark");
}

Result<std::vector<CoverMatch>> Registry::find_covers(std::span<const Fingerprint> suspect, std::size_t limit) {
  try {
    // A temporary table keeps the query one statement whatever the number of fingerprints.
    impl_->db.exec("CREATE TEMP TABLE IF NOT EXISTS suspect (fingerprint BLOB PRIMARY KEY)");
    impl_->db.exec("DELETE FROM temp.suspect");
    SQLite::Statement add(impl_->db, "INSERT OR IGNORE INTO temp.suspect VALUES (?)");
    for (const Fingerprint& f : suspect) {
      add.bind(1, f.data(), int(f.size()));
      add.exec();
      add.reset();
    }
    SQLite::Statement query(impl_->db,
        "SELECT p.cover_id, COUNT(*) AS shared, "
        "  (SELECT COUNT(*) FROM cover_primitives q WHERE q.cover_id = p.cover_id) AS total "
        "FROM cover_primitives p JOIN temp.suspect s ON s.fingerprint = p.fingerprint "
        "GROUP BY p.cover_id ORDER BY shared DESC, total ASC, p.cover_id ASC LIMIT ?");
    query.bind(1, static_cast<std::int64_t>(limit));
    return cover_matches(query);
  } catch (const std::exception& e) {
    return db_error("looking up covers", e);
  }
}

Result<std::vector<CoverMatch>> Registry::find_covers_by_structure(std::span<const StructureKey> suspect,
                                                                   std::size_t limit) {
  try {
    std::map<StructureKey, std::int64_t> counts;
    for (StructureKey k : suspect) ++counts[k];
    impl_->db.exec("CREATE TEMP TABLE IF NOT EXISTS suspect_structures (structure INTEGER PRIMARY KEY, count INTEGER)");
    impl_->db.exec("DELETE FROM temp.suspect_structures");
    SQLite::Statement add(impl_->db, "INSERT INTO temp.suspect_structures VALUES (?, ?)");
    for (const auto& [key, count] : counts) {
      add.bind(1, key);
      add.bind(2, count);
      add.exec();
      add.reset();
    }
    SQLite::Statement query(impl_->db,
        "SELECT c.cover_id, SUM(MIN(c.count, s.count)) AS shared, "
        "  (SELECT SUM(count) FROM cover_structures q WHERE q.cover_id = c.cover_id) AS total "
        "FROM cover_structures c JOIN temp.suspect_structures s ON s.structure = c.structure "
        "GROUP BY c.cover_id ORDER BY shared DESC, total ASC, c.cover_id ASC LIMIT ?");
    query.bind(1, static_cast<std::int64_t>(limit));
    return cover_matches(query);
  } catch (const std::exception& e) {
    return db_error("looking up covers by structure", e);
  }
}

Result<CoverEntry> Registry::cover(std::int64_t id) {
  try {
    SQLite::Statement query(impl_->db,
        "SELECT fingerprint, source_name, source_hash, record FROM covers WHERE id = ?");
    query.bind(1, id);
    if (!query.executeStep()) return fail(Errc::invalid_argument, "registry: no cover " + std::to_string(id));
    CoverEntry entry;
    entry.id = id;
    const auto fingerprint = blob(query.getColumn(0));
    if (fingerprint.size() != entry.fingerprint.size())
      return fail(Errc::parse_error, "registry: damaged cover fingerprint");
    std::copy(fingerprint.begin(), fingerprint.end(), entry.fingerprint.begin());
    entry.source_name = query.getColumn(1).getString();
    entry.source_hash = query.getColumn(2).getString();
    auto record = deserialize_record(blob(query.getColumn(3)));
    if (!record) return Unexpected(record.error());
    entry.record = std::move(*record);
    return entry;
  } catch (const std::exception& e) {
    return db_error("reading a cover", e);
  }
}

Result<std::vector<MarkEntry>> Registry::marks(std::int64_t cover_id, const std::string& key_id) {
  try {
    SQLite::Statement query(impl_->db,
        "SELECT id, recipient, payload, output_name, output_hash, created, state FROM marks "
        "WHERE cover_id = ? AND key_id = ? ORDER BY id DESC");
    query.bind(1, cover_id);
    query.bind(2, key_id);
    std::vector<MarkEntry> out;
    while (query.executeStep()) {
      MarkEntry m;
      m.id = query.getColumn(0).getInt64();
      m.cover_id = cover_id;
      m.key_id = key_id;
      m.recipient = query.getColumn(1).getString();
      m.payload = blob(query.getColumn(2));
      m.output_name = query.getColumn(3).getString();
      m.output_hash = query.getColumn(4).getString();
      m.created = query.getColumn(5).getString();
      m.pending = query.getColumn(6).getString() == "pending";
      out.push_back(std::move(m));
    }
    return out;
  } catch (const std::exception& e) {
    return db_error("reading marks", e);
  }
}

Result<bool> Registry::has_output(const std::string& output_hash) {
  try {
    SQLite::Statement query(impl_->db, "SELECT 1 FROM marks WHERE output_hash = ? LIMIT 1");
    query.bind(1, output_hash);
    return query.executeStep();
  } catch (const std::exception& e) {
    return db_error("reading marks", e);
  }
}

}  // namespace knotmark
