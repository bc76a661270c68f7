#pragma once
// The request and response the pure handler sees: no sockets, no Beast. session.cpp converts to and
// from Beast messages; tests and the fuzz target build these directly.
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace gmdem::server::http {

struct Request {
    std::string method;                          // "GET", "POST", ...
    std::string target;                          // as received: path plus optional query
    std::map<std::string, std::string> headers;  // names lower-cased
    std::string body;
    std::string remote;  // peer address, for the log line

    std::string path() const;                                 // target without the query, percent-decoded
    std::map<std::string, std::string> query() const;         // decoded; a repeated key keeps the last value
    std::string header(const std::string& lower_name) const;  // "" if absent
};

// Server-Sent Events: the session calls poll() and writes what it returns; `done` ends the response (the
// connection closes: the stream is close-delimited), `more` asks for another poll at once (a full batch).
// With `subscribe`, the session polls when woken and otherwise every idle_poll (heartbeats); without it,
// every ~250 ms.
struct EventStream {
    struct Chunk {
        std::string text;
        bool done = false;
        bool more = false;
    };
    std::function<Chunk()> poll;
    // Registers wake (callable from any thread, cheap) to run when the stream may have something new; the
    // returned handle unregisters when destroyed.
    std::function<std::shared_ptr<void>(std::function<void()> wake)> subscribe;
    std::chrono::milliseconds idle_poll{15000};
};

struct Response {
    int status = 200;
    std::string content_type = "application/json";
    std::vector<std::pair<std::string, std::string>> headers;
    std::string body;
    std::optional<std::filesystem::path> file;  // stream this file as the body (Content-Length = its size)
    std::shared_ptr<EventStream> events;        // a text/event-stream body
    std::string route;                          // route pattern that answered (metrics, log)

    std::string header(const std::string& name) const;
};

std::string percent_decode(std::string_view s, bool plus_as_space);
// Well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, nothing above U+10FFFF); on false, *bad_at
// (when given) is the offset of the first byte that is not.
bool is_valid_utf8(std::string_view s, std::size_t* bad_at = nullptr);
std::string_view reason_phrase(int status);

}  // namespace gmdem::server::http
