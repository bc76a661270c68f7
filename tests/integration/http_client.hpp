#pragma once
// A synchronous HTTP/1.1 client for the daemon tests (Boost.Beast, in http_client.cpp: compiled once, not in
// every test file), one connection per request.
#include <map>
#include <string>

#include <nlohmann/json.hpp>

namespace gmdem::test {

struct HttpResult {
    int status = 0;
    std::map<std::string, std::string> headers;  // lower-case names
    std::string body;
    nlohmann::json json() const { return nlohmann::json::parse(body); }
    std::string header(const std::string& lower) const {
        auto it = headers.find(lower);
        return it == headers.end() ? "" : it->second;
    }
};

class HttpClient {
  public:
    explicit HttpClient(unsigned short port, std::string token = "")
        : port_(port), token_(std::move(token)) {}

    HttpResult request(const std::string& method, const std::string& target, const std::string& body = "",
                       const std::map<std::string, std::string>& headers = {}) const;

    // Sends raw bytes and returns everything the server writes until it closes (event streams, 413s).
    std::string raw(const std::string& bytes) const;

    std::string get_stream(const std::string& target) const {
        std::string auth = token_.empty() ? "" : "Authorization: Bearer " + token_ + "\r\n";
        return raw("GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + auth +
                   "Accept: text/event-stream\r\n\r\n");
    }

  private:
    unsigned short port_;
    std::string token_;
};

}  // namespace gmdem::test
