#pragma once
// The request and response the pure handler sees: no sockets, no Beast. session.cpp converts to and
// from Beast messages; tests and the fuzz target build these directly.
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

// Server-Sent Events: the session calls poll() every ~250 ms and writes what it returns; `done` ends the
// response (the connection closes: the stream is close-delimited).
struct EventStream {
    struct Chunk {
        std::string text;
        bool done = false;
    };
    std::function<Chunk()> poll;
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
std::string_view reason_phrase(int status);

}  // namespace gmdem::server::http
