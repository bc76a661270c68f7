#include "server/store/sqlite.hpp"
#include "server/store/store.hpp"
#include "server/util/clock.hpp"

namespace gmdem::server {

using nlohmann::json;

namespace {
int test_count_of(const json& document) {
    return document.is_object() && document.contains("tests") && document["tests"].is_array()
               ? static_cast<int>(document["tests"].size())
               : 0;
}

std::optional<DatasetRecord> select_dataset(sql::Connection& db, const std::string& name, int revision) {
    sql::Statement st(
        db,
        "SELECT name, revision, document_json, test_count, created_at FROM datasets WHERE name = ?1 "
        "AND (?2 = 0 OR revision = ?2) ORDER BY revision DESC LIMIT 1");
    st.bind(1, name).bind(2, revision);
    if (!st.step()) return std::nullopt;
    return DatasetRecord{st.text(0), static_cast<int>(st.integer(1)), json::parse(st.text(2), nullptr, false),
                         static_cast<int>(st.integer(3)), st.text(4)};
}

DatasetRecord insert_dataset(sql::Connection& db, const std::string& name, int revision,
                             const json& document) {
    DatasetRecord r{name, revision, document, test_count_of(document), now_rfc3339()};
    sql::Statement st(db,
                      "INSERT INTO datasets (name, revision, document_json, test_count, created_at) "
                      "VALUES (?1, ?2, ?3, ?4, ?5)");
    st.bind(1, name)
        .bind(2, revision)
        .bind(3, document.dump())
        .bind(4, r.test_count)
        .bind(5, r.created_at)
        .run();
    return r;
}
}  // namespace

DatasetPut Store::put_dataset(const std::string& name, const json& document) {
    std::lock_guard lock(mutex_);
    sql::ImmediateTransaction tx(*db_);
    auto latest = select_dataset(*db_, name, 0);
    // The same document again (as parsed JSON: key order and number spelling do not matter) is no new
    // revision.
    if (latest && latest->document == document) return {*latest, false};
    auto r = insert_dataset(*db_, name, latest ? latest->revision + 1 : 1, document);
    tx.commit();
    return {r, true};
}

bool Store::seed_dataset(const std::string& name, const json& document) {
    std::lock_guard lock(mutex_);
    sql::ImmediateTransaction tx(*db_);
    if (select_dataset(*db_, name, 0)) return false;
    insert_dataset(*db_, name, 1, document);
    tx.commit();
    return true;
}

std::optional<DatasetRecord> Store::get_dataset(const std::string& name, int revision) {
    std::lock_guard lock(mutex_);
    return select_dataset(*db_, name, revision);
}

std::vector<DatasetRecord> Store::list_datasets() {
    std::lock_guard lock(mutex_);
    sql::Statement st(*db_,
                      "SELECT name, revision, test_count, created_at FROM datasets d WHERE revision = "
                      "(SELECT MAX(revision) FROM datasets e WHERE e.name = d.name) ORDER BY name");
    std::vector<DatasetRecord> out;
    while (st.step())
        out.push_back({st.text(0), static_cast<int>(st.integer(1)), nullptr, static_cast<int>(st.integer(2)),
                       st.text(3)});
    return out;
}

}  // namespace gmdem::server
