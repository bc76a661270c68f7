// Bytes as a POST /v1/jobs body: JSON parsing, schema validation, semantic checks, parameter resolution.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_app.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto& app = gmdem::fuzz::FuzzApp::get();
    gmdem::server::http::Request req;
    req.method = "POST";
    req.target = "/v1/jobs";
    req.headers["content-type"] = "application/json";
    req.body.assign(reinterpret_cast<const char*>(data), size);
    app.handler->handle(req);
    req.target = "/v1/parameter-sets";
    app.handler->handle(req);
    return 0;
}
