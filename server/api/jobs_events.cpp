#include <algorithm>
#include <charconv>
#include <chrono>

#include "server/api/handlers.hpp"
#include "server/api/json_views.hpp"

namespace gmdem::server::api {

namespace {
struct EventCursor {
    std::int64_t last_seq = 0;
    std::chrono::steady_clock::time_point last_write = std::chrono::steady_clock::now();
};

std::string format_event(const EventRecord& e) {
    nlohmann::json data = e.data;
    data["time"] = e.time;
    return "id: " + std::to_string(e.seq) + "\nevent: " + e.type + "\ndata: " + data.dump() + "\n\n";
}
}  // namespace

// GET /v1/jobs/{id}/events: text/event-stream of the job's events (status, progress) from the start (or
// after Last-Event-ID), until the status event that ends the job; then the stream closes.
Response jobs_events(ApiContext& c, const Request& req, const PathParams& p) {
    Response error;
    auto job = find_job(c.store, p.at("id"), error);
    if (!job) return error;
    auto cursor = std::make_shared<EventCursor>();
    if (const auto last = req.header("last-event-id"); !last.empty())
        std::from_chars(last.data(), last.data() + last.size(), cursor->last_seq);
    Store& store = c.store;
    const std::string id = job->id;
    const auto heartbeat = c.events_heartbeat;
    Response r;
    r.content_type = "text/event-stream";
    r.headers.emplace_back("Cache-Control", "no-cache");
    r.events = std::make_shared<http::EventStream>();
    r.events->poll = [&store, id, cursor, heartbeat]() {
        http::EventStream::Chunk chunk;
        constexpr int kBatch = 100;
        const auto batch = store.events_after(id, cursor->last_seq, kBatch);
        chunk.more = batch.size() == static_cast<std::size_t>(kBatch);
        for (const auto& e : batch) {
            cursor->last_seq = e.seq;
            chunk.text += format_event(e);
            if (e.type == "status" && is_terminal_status(e.data.value("status", ""))) {
                chunk.done = true;
                chunk.more = false;
                break;
            }
        }
        if (!chunk.done && chunk.text.empty()) {
            // A job that ended before its terminal event existed (older rows): stop on the stored status.
            auto now = store.get_job(id);
            if (!now || is_terminal_status(now->status)) {
                chunk.text = "event: status\ndata: {\"status\":\"" +
                             (now ? now->status : std::string("gone")) + "\"}\n\n";
                chunk.done = true;
            }
        }
        const auto t = std::chrono::steady_clock::now();
        if (!chunk.text.empty())
            cursor->last_write = t;
        else if (t - cursor->last_write > heartbeat) {
            chunk.text = ": keep-alive\n\n";
            cursor->last_write = t;
        }
        return chunk;
    };
    // Woken by the store when the job has a new event, not by polling it: streams cost nothing while idle.
    r.events->subscribe = [&store, id](std::function<void()> wake) {
        return store.watch_events(id, std::move(wake));
    };
    r.events->idle_poll = std::max(std::chrono::milliseconds(100), heartbeat / 3);
    return r;
}

}  // namespace gmdem::server::api
