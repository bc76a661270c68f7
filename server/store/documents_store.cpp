// Store's revisioned documents: one implementation over any resource's table (its columns are named by
// RevisionedResource, server/revisioned/revisioned_resource.hpp, never by a request).
#include "server/store/sqlite.hpp"
#include "server/store/store.hpp"
#include "server/util/clock.hpp"

namespace gmdem::server {

using nlohmann::json;

namespace {

using Type = StoredColumn::Type;

std::string column_list(const RevisionedResource& resource, bool listed_only) {
    std::string out = "name, revision";
    for (const auto& c : resource.columns)
        if (c.listed || !listed_only) out += ", " + c.name;
    return out + ", created_at";
}

// Reads a row selected with column_list: name, revision, the columns, created_at.
DocumentRecord read_row(const sql::Statement& st, const RevisionedResource& resource, bool listed_only) {
    DocumentRecord r{st.text(0), static_cast<int>(st.integer(1)), json::object(), ""};
    int i = 2;
    for (const auto& c : resource.columns) {
        if (!c.listed && listed_only) {
            r.columns[c.name] = nullptr;
            continue;
        }
        if (c.type == Type::kInteger)
            r.columns[c.name] = st.integer(i);
        else if (c.type == Type::kJson)
            r.columns[c.name] = json::parse(st.text(i), nullptr, false);
        else
            r.columns[c.name] = st.text(i);
        ++i;
    }
    r.created_at = st.text(i);
    return r;
}

std::optional<DocumentRecord> select_revision(sql::Connection& db, const RevisionedResource& resource,
                                              const std::string& name, int revision) {
    sql::Statement st(db,
                      "SELECT " + column_list(resource, false) + " FROM " + resource.table +
                          " WHERE name = ?1 AND (?2 = 0 OR revision = ?2) ORDER BY revision DESC LIMIT 1");
    st.bind(1, name).bind(2, revision);
    if (!st.step()) return std::nullopt;
    return read_row(st, resource, false);
}

DocumentRecord insert_revision(sql::Connection& db, const RevisionedResource& resource,
                               const std::string& name, int revision, const json& body) {
    DocumentRecord r{name, revision, resource.columns_of(body), now_rfc3339()};
    std::string placeholders;
    for (std::size_t i = 0; i < resource.columns.size(); ++i) placeholders += ", ?" + std::to_string(i + 3);
    sql::Statement st(db, "INSERT INTO " + resource.table + " (" + column_list(resource, false) +
                              ") VALUES (?1, ?2" + placeholders + ", ?" +
                              std::to_string(resource.columns.size() + 3) + ")");
    st.bind(1, name).bind(2, revision);
    int i = 3;
    for (const auto& c : resource.columns) {
        const json& v = r.columns[c.name];
        if (c.type == Type::kInteger)
            st.bind(i++, v.get<std::int64_t>());
        else if (c.type == Type::kJson)
            st.bind(i++, v.dump());
        else
            st.bind(i++, v.get<std::string>());
    }
    st.bind(i, r.created_at).run();
    return r;
}

}  // namespace

DocumentPut Store::put_document(const RevisionedResource& resource, const std::string& name,
                                const json& body) {
    std::lock_guard lock(mutex_);
    sql::ImmediateTransaction tx(*db_);
    auto latest = select_revision(*db_, resource, name, 0);
    // The same body again (as parsed JSON: key order and number spelling do not matter) is no new revision
    // where the resource says so.
    if (latest && resource.same_body_adds_no_revision && latest->columns == resource.columns_of(body))
        return {*latest, false};
    auto r = insert_revision(*db_, resource, name, latest ? latest->revision + 1 : 1, body);
    tx.commit();
    return {r, true};
}

bool Store::seed_document(const RevisionedResource& resource, const std::string& name, const json& body) {
    std::lock_guard lock(mutex_);
    sql::ImmediateTransaction tx(*db_);
    if (select_revision(*db_, resource, name, 0)) return false;
    insert_revision(*db_, resource, name, 1, body);
    tx.commit();
    return true;
}

std::optional<DocumentRecord> Store::get_document(const RevisionedResource& resource, const std::string& name,
                                                  int revision) {
    std::lock_guard lock(mutex_);
    return select_revision(*db_, resource, name, revision);
}

std::vector<DocumentRecord> Store::list_documents(const RevisionedResource& resource) {
    std::lock_guard lock(mutex_);
    sql::Statement st(*db_, "SELECT " + column_list(resource, true) + " FROM " + resource.table +
                                " d WHERE revision = (SELECT MAX(revision) FROM " + resource.table +
                                " e WHERE e.name = d.name) ORDER BY name");
    std::vector<DocumentRecord> out;
    while (st.step()) out.push_back(read_row(st, resource, true));
    return out;
}

}  // namespace gmdem::server
