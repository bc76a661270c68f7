#include "server/store/sqlite.hpp"
#include "server/store/store.hpp"
#include "server/util/clock.hpp"

namespace gmdem::server {

using nlohmann::json;

namespace {
ParameterSetRecord read_set(const sql::Statement& st) {
    return {st.text(0), static_cast<int>(st.integer(1)), st.text(2), json::parse(st.text(3), nullptr, false),
            st.text(4)};
}
constexpr const char* kSetColumns = "name, revision, description, parameters_json, created_at";

int latest_revision(sql::Connection& db, const std::string& name) {
    sql::Statement st(db, "SELECT COALESCE(MAX(revision), 0) FROM parameter_sets WHERE name = ?1");
    st.bind(1, name).step();
    return static_cast<int>(st.integer(0));
}

ParameterSetRecord insert_set(sql::Connection& db, const std::string& name, int revision,
                              const std::string& description, const json& parameters) {
    ParameterSetRecord r{name, revision, description, parameters, now_rfc3339()};
    sql::Statement st(db,
                      "INSERT INTO parameter_sets (name, revision, description, parameters_json, created_at) "
                      "VALUES (?1, ?2, ?3, ?4, ?5)");
    st.bind(1, name)
        .bind(2, revision)
        .bind(3, description)
        .bind(4, parameters.dump())
        .bind(5, r.created_at)
        .run();
    return r;
}
}  // namespace

ParameterSetRecord Store::put_parameter_set(const std::string& name, const std::string& description,
                                            const json& parameters) {
    std::lock_guard lock(mutex_);
    sql::ImmediateTransaction tx(*db_);
    auto r = insert_set(*db_, name, latest_revision(*db_, name) + 1, description, parameters);
    tx.commit();
    return r;
}

bool Store::seed_parameter_set(const std::string& name, const std::string& description,
                               const json& parameters) {
    std::lock_guard lock(mutex_);
    sql::ImmediateTransaction tx(*db_);
    if (latest_revision(*db_, name) > 0) return false;
    insert_set(*db_, name, 1, description, parameters);
    tx.commit();
    return true;
}

std::optional<ParameterSetRecord> Store::get_parameter_set(const std::string& name, int revision) {
    std::lock_guard lock(mutex_);
    sql::Statement st(*db_, std::string("SELECT ") + kSetColumns +
                                " FROM parameter_sets WHERE name = ?1 AND (?2 = 0 OR revision = ?2) "
                                "ORDER BY revision DESC LIMIT 1");
    st.bind(1, name).bind(2, revision);
    if (!st.step()) return std::nullopt;
    return read_set(st);
}

std::vector<ParameterSetRecord> Store::list_parameter_sets() {
    std::lock_guard lock(mutex_);
    sql::Statement st(*db_, std::string("SELECT ") + kSetColumns +
                                " FROM parameter_sets p WHERE revision = (SELECT MAX(revision) FROM "
                                "parameter_sets q WHERE q.name = p.name) ORDER BY name");
    std::vector<ParameterSetRecord> out;
    while (st.step()) out.push_back(read_set(st));
    return out;
}

}  // namespace gmdem::server
