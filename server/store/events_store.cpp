#include "server/store/sqlite.hpp"
#include "server/store/store.hpp"
#include "server/util/clock.hpp"

namespace gmdem::server {

using nlohmann::json;

void Store::append_event(const std::string& job_id, const std::string& type, const json& data) {
    std::lock_guard lock(mutex_);
    sql::ImmediateTransaction tx(*db_);
    append_event_locked(job_id, type, data);
    tx.commit();
}

// Caller holds mutex_ and an open IMMEDIATE transaction.
void Store::append_event_locked(const std::string& job_id, const std::string& type, const json& data) {
    sql::Statement st(*db_,
                      "INSERT INTO events (job_id, seq, time, type, data_json) VALUES (?1, "
                      "(SELECT COALESCE(MAX(seq), 0) + 1 FROM events WHERE job_id = ?1), ?2, ?3, ?4) "
                      "RETURNING seq");
    st.bind(1, job_id).bind(2, now_rfc3339()).bind(3, type).bind(4, data.dump());
    const std::int64_t seq = st.step() ? st.integer(0) : 0;
    st.run();
    // Streams are woken now; they read under mutex_, so not before this transaction commits (or rolls back,
    // and they find nothing new).
    notifier_.notify(job_id, seq);
}

std::int64_t Store::latest_event_seq(const std::string& job_id) {
    std::lock_guard lock(mutex_);
    sql::Statement st(*db_, "SELECT COALESCE(MAX(seq), 0) FROM events WHERE job_id = ?1");
    st.bind(1, job_id);
    st.step();
    return st.integer(0);
}

std::shared_ptr<void> Store::watch_events(const std::string& job_id, std::function<void()> on_event) {
    return notifier_.subscribe(job_id, std::move(on_event));
}

std::vector<EventRecord> Store::events_after(const std::string& job_id, std::int64_t after_seq, int limit) {
    std::lock_guard lock(mutex_);
    sql::Statement st(*db_,
                      "SELECT job_id, seq, time, type, data_json FROM events WHERE job_id = ?1 AND seq > ?2 "
                      "ORDER BY seq LIMIT ?3");
    st.bind(1, job_id).bind(2, after_seq).bind(3, limit);
    std::vector<EventRecord> out;
    while (st.step())
        out.push_back(
            {st.text(0), st.integer(1), st.text(2), st.text(3), json::parse(st.text(4), nullptr, false)});
    return out;
}

}  // namespace gmdem::server
