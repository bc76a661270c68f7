#include "engine/io/schema_validator.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

// GCC 12 at -O3 reports a false -Wrestrict inside std::string::replace inlined from valijson's
// json_pointer.hpp (GCC bug 105329); middle-end warnings ignore the SYSTEM include, so silence it here.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wrestrict"
#endif
#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validation_results.hpp>
#include <valijson/validator.hpp>

#ifndef GMDEM_SCHEMA_DIR_DEFAULT
#define GMDEM_SCHEMA_DIR_DEFAULT ""
#endif

namespace gmdem::io {

namespace {

using nlohmann::json;
constexpr const char* kSchemaSuffix = ".schema.json";

json read_json_file(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("schema file " + path.string() + ": cannot be opened");
    try {
        return json::parse(in);
    } catch (const json::exception& e) {
        throw std::runtime_error("schema file " + path.string() + ": invalid JSON: " + e.what());
    }
}

// "https://x/y/parameters.schema.json#/a" -> "parameters.schema.json"
std::string document_file_name(const std::string& uri) {
    std::string s = uri.substr(0, uri.find('#'));
    const auto slash = s.find_last_of('/');
    if (slash != std::string::npos) s = s.substr(slash + 1);
    return s;
}

std::string format_number(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.15g", v);
    return buf;
}

std::string format_value(const json& v) {
    if (v.is_string()) return "'" + v.get<std::string>() + "'";
    if (v.is_number_float()) return format_number(v.get<double>());
    return v.dump();
}

std::string type_name(const json& v) {
    switch (v.type()) {
        case json::value_t::null:
            return "null";
        case json::value_t::boolean:
            return "a boolean";
        case json::value_t::number_integer:
        case json::value_t::number_unsigned:
            return "an integer";
        case json::value_t::number_float:
            return "a number";
        case json::value_t::string:
            return "a string";
        case json::value_t::array:
            return "an array";
        case json::value_t::object:
            return "an object";
        default:
            return "a value";
    }
}

std::string schema_type_phrase(const std::string& t) {
    if (t == "number") return "a number";
    if (t == "integer") return "an integer";
    if (t == "string") return "a string";
    if (t == "boolean") return "true or false";
    if (t == "object") return "an object";
    if (t == "array") return "an array";
    if (t == "null") return "null";
    return t;
}

std::string join_or(const std::vector<std::string>& items) {
    std::string out;
    for (std::size_t i = 0; i < items.size(); ++i) {
        if (i > 0) out += (i + 1 == items.size()) ? " or " : ", ";
        out += items[i];
    }
    return out;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
        }
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

std::string pointer_of(const std::vector<std::string>& tokens) {
    std::string p;
    for (const auto& t : tokens) p += "/" + json_pointer_escape(t);
    return p;
}

}  // namespace

struct SchemaRegistry::Impl {
    std::filesystem::path dir;
    std::map<std::string, json> documents;                              // file name -> raw schema document
    std::map<std::string, std::unique_ptr<valijson::Schema>> compiled;  // schema name -> compiled

    // A schema node and the file it sits in (for resolving "#/..." references).
    struct Node {
        const json* schema;
        std::string file;
    };

    const json* resolve_ref(const std::string& ref, const std::string& file, std::string& out_file) const {
        const auto hash = ref.find('#');
        const std::string doc_part = ref.substr(0, hash);
        const std::string fragment = hash == std::string::npos ? "" : ref.substr(hash + 1);
        out_file = doc_part.empty() ? file : document_file_name(doc_part);
        const auto it = documents.find(out_file);
        if (it == documents.end()) return nullptr;
        try {
            return &it->second.at(json::json_pointer(fragment));
        } catch (const json::exception&) {
            return nullptr;
        }
    }

    void check_refs(const std::string& file) const {
        std::function<void(const json&, const std::string&)> walk = [&](const json& node,
                                                                        const std::string& where) {
            if (node.is_object()) {
                if (const auto it = node.find("$ref"); it != node.end()) {
                    if (!it->is_string())
                        throw std::runtime_error("schema file " + (dir / file).string() + ": " + where +
                                                 "/$ref is not a string");
                    // Follow a chain of pure references; it must end at a real schema.
                    std::set<const json*> seen{&node};
                    const json* target = &node;
                    std::string target_file = file;
                    while (target->is_object() && target->contains("$ref")) {
                        const std::string ref = (*target)["$ref"].get<std::string>();
                        std::string next_file;
                        const json* next = resolve_ref(ref, target_file, next_file);
                        if (next == nullptr)
                            throw std::runtime_error(
                                "schema file " + (dir / file).string() + ": " + where + "/$ref '" + ref +
                                "' does not resolve (sibling files: " + (dir).string() + ")");
                        if (!seen.insert(next).second)
                            throw std::runtime_error("schema file " + (dir / file).string() + ": " + where +
                                                     "/$ref '" + ref + "' refers to itself");
                        target = next;
                        target_file = next_file;
                    }
                }
                for (const auto& [k, v] : node.items()) walk(v, where + "/" + json_pointer_escape(k));
            } else if (node.is_array()) {
                for (std::size_t i = 0; i < node.size(); ++i) walk(node[i], where + "/" + std::to_string(i));
            }
        };
        walk(documents.at(file), "");
    }

    // Every schema node that applies to the same instance: the node itself, its $ref target, the
    // branches of allOf/anyOf/oneOf and the then/else of if-then-else (transitively).
    void expand(const Node& node, std::vector<Node>& out, int depth = 0) const {
        if (depth > 32 || node.schema == nullptr || !node.schema->is_object()) return;
        out.push_back(node);
        const json& s = *node.schema;
        if (const auto it = s.find("$ref"); it != s.end() && it->is_string()) {
            std::string file;
            if (const json* target = resolve_ref(it->get<std::string>(), node.file, file))
                expand({target, file}, out, depth + 1);
        }
        for (const char* key : {"allOf", "anyOf", "oneOf"}) {
            if (const auto it = s.find(key); it != s.end() && it->is_array())
                for (const auto& sub : *it) expand({&sub, node.file}, out, depth + 1);
        }
        for (const char* key : {"then", "else"}) {
            if (const auto it = s.find(key); it != s.end()) expand({&*it, node.file}, out, depth + 1);
        }
    }

    // Schema nodes that apply at the instance location `tokens`, starting from the schema `name`.
    std::vector<Node> candidates(const std::string& name, const std::vector<std::string>& tokens) const {
        const std::string file = name + kSchemaSuffix;
        const auto it = documents.find(file);
        if (it == documents.end()) return {};
        std::vector<Node> current;
        expand({&it->second, file}, current);
        for (const auto& token : tokens) {
            std::vector<Node> next;
            for (const auto& n : current) {
                const json& s = *n.schema;
                if (const auto p = s.find("properties");
                    p != s.end() && p->is_object() && p->contains(token)) {
                    expand({&(*p)[token], n.file}, next);
                    continue;
                }
                if (const auto pp = s.find("patternProperties"); pp != s.end() && pp->is_object()) {
                    bool matched = false;
                    for (const auto& [pattern, sub] : pp->items()) {
                        try {
                            if (std::regex_search(token, std::regex(pattern))) {
                                expand({&sub, n.file}, next);
                                matched = true;
                            }
                        } catch (const std::regex_error&) {
                        }
                    }
                    if (matched) continue;
                }
                const bool index = !token.empty() && std::all_of(token.begin(), token.end(), ::isdigit);
                if (const auto i = s.find("items"); index && i != s.end() && i->is_object()) {
                    expand({&*i, n.file}, next);
                    continue;
                }
                if (const auto a = s.find("additionalProperties"); a != s.end() && a->is_object())
                    expand({&*a, n.file}, next);
            }
            current = std::move(next);
        }
        return current;
    }
};

std::string json_pointer_escape(const std::string& token) {
    std::string out;
    for (char c : token) {
        if (c == '~')
            out += "~0";
        else if (c == '/')
            out += "~1";
        else
            out += c;
    }
    return out;
}

std::string format_error(const ValidationError& error) {
    if (error.pointer.empty()) return error.message;
    return error.pointer + ": " + error.message;
}

SchemaRegistry SchemaRegistry::load(const std::filesystem::path& dir) {
    auto impl = std::make_shared<Impl>();
    impl->dir = dir;
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec))
        throw std::runtime_error("schema directory " + dir.string() + ": not a directory");
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        const std::string fname = entry.path().filename().string();
        if (entry.is_regular_file() && fname.size() > std::string(kSchemaSuffix).size() &&
            fname.ends_with(kSchemaSuffix))
            files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    if (files.empty())
        throw std::runtime_error("schema directory " + dir.string() + ": no *.schema.json files");
    for (const auto& path : files) impl->documents[path.filename().string()] = read_json_file(path);

    // Check every $ref before valijson sees it: valijson recurses without end on some unresolvable or
    // self-referencing references instead of throwing.
    for (const auto& path : files) impl->check_refs(path.filename().string());

    const Impl* raw = impl.get();
    // $ref to another document: read the sibling file (already parsed above); valijson owns the copy.
    auto fetch = [raw](const std::string& uri) -> const json* {
        const auto it = raw->documents.find(document_file_name(uri));
        if (it == raw->documents.end()) return nullptr;
        return new json(it->second);
    };
    auto free_doc = [](const json* doc) { delete doc; };

    for (const auto& path : files) {
        const std::string fname = path.filename().string();
        const std::string name = fname.substr(0, fname.size() - std::string(kSchemaSuffix).size());
        auto schema = std::make_unique<valijson::Schema>();
        try {
            valijson::SchemaParser parser(valijson::SchemaParser::kDraft7);
            valijson::adapters::NlohmannJsonAdapter adapter(impl->documents.at(fname));
            parser.populateSchema(adapter, *schema, fetch, free_doc);
        } catch (const std::exception& e) {
            throw std::runtime_error("schema file " + path.string() + ": " + e.what());
        }
        impl->compiled[name] = std::move(schema);
    }
    SchemaRegistry registry;
    registry.impl_ = std::move(impl);
    return registry;
}

bool SchemaRegistry::has(const std::string& schema_name) const {
    return impl_ && impl_->compiled.count(schema_name) > 0;
}

const std::filesystem::path& SchemaRegistry::dir() const {
    static const std::filesystem::path empty;
    return impl_ ? impl_->dir : empty;
}

std::vector<std::string> SchemaRegistry::names() const {
    std::vector<std::string> out;
    if (impl_)
        for (const auto& [name, _] : impl_->compiled) out.push_back(name);
    return out;
}

namespace {

using Impl = SchemaRegistry::Impl;

// The schema a document is checked against: NAME-KIND directly when that schema is the kind's.
std::string schema_for_kind(const Impl& impl, const std::string& schema_name, const json& doc) {
    if (!doc.is_object() || !doc.contains("kind") || !doc["kind"].is_string()) return schema_name;
    const std::string sub = schema_name + "-" + doc["kind"].get<std::string>();
    const auto it = impl.documents.find(sub + kSchemaSuffix);
    if (it == impl.documents.end() || !impl.compiled.count(sub)) return schema_name;
    const json* kind_const = nullptr;
    try {
        kind_const = &it->second.at(json::json_pointer("/properties/kind/const"));
    } catch (const json::exception&) {
    }
    return kind_const && *kind_const == doc["kind"] ? sub : schema_name;
}

// valijson's errors in the words of ValidationError: one line per field, naming the field and the reason,
// with the bounds, types and allowed values read from the schema nodes that apply at that place.
class ErrorWords {
  public:
    ErrorWords(const Impl& impl, const std::string& name, const json& doc)
        : impl_(impl), name_(name), doc_(doc) {}

    void add(const valijson::ValidationResults::Error& error) {
        std::vector<std::string> tokens;
        for (std::size_t i = 0; i < error.context.size(); ++i) {
            const std::string& c = error.context[i];
            if (i == 0 && c == "<root>") continue;
            if (c.size() >= 2 && c.front() == '[' && c.back() == ']')
                tokens.push_back(c.substr(1, c.size() - 2));
            else
                tokens.push_back(c);
        }
        const std::string pointer = pointer_of(tokens);
        const json* value = nullptr;
        try {
            value = &doc_.at(json::json_pointer(pointer));
        } catch (const json::exception&) {
        }
        describe(error.description, tokens, pointer, value);
    }

    // The errors, or when only wrappers ("failed to validate against child schema") came, those; then
    // merged per field.
    std::vector<ValidationError> finish() {
        if (out_.empty()) {
            for (const auto& w : wrappers_) add_line(w.pointer, w.message);
            if (out_.empty()) add_line("", "does not match schema '" + name_ + "'");
        }
        return merged_per_field(out_);
    }

  private:
    const Impl& impl_;
    const std::string& name_;
    const json& doc_;
    std::vector<ValidationError> out_;
    std::set<std::pair<std::string, std::string>> seen_;
    std::vector<ValidationError> wrappers_;

    void add_line(const std::string& pointer, const std::string& message) {
        if (seen_.insert({pointer, message}).second) out_.push_back({pointer, message});
    }
    std::vector<Impl::Node> nodes_at(const std::vector<std::string>& tokens) const {
        return impl_.candidates(name_, tokens);
    }
    // The first applicable node's value of key (formatted), or empty.
    std::string first_value_of(const std::vector<std::string>& tokens, const char* key) const {
        for (const auto& n : nodes_at(tokens))
            if (const auto v = n.schema->find(key); v != n.schema->end()) return format_value(*v);
        return "";
    }

    void describe(const std::string& d, const std::vector<std::string>& tokens, const std::string& pointer,
                  const json* value) {
        static const std::regex re_unknown(
            R"(^Object contains a property that could not be validated using 'properties' or 'additionalProperties' constraints: '(.*)'\.$)");
        static const std::regex re_required(R"(^Missing required property '(.*)'\.$)");
        static const std::regex re_compare(R"(^Expected number (greater|less) than (or equal to )?(.*)$)");
        static const std::regex re_count(
            R"(^(Array|String|Object) should (contain|be|have) no (more|fewer) than ([0-9]+) .*$)");
        std::smatch m;
        if (std::regex_match(d, m, re_unknown)) {
            unknown_keys(m[1].str(), tokens, pointer, value);
        } else if (std::regex_match(d, m, re_required)) {
            add_line(pointer + "/" + json_pointer_escape(m[1].str()), "required key is missing");
        } else if (d == "Value type not permitted by 'type' constraint.") {
            wrong_type(tokens, pointer, value);
        } else if (std::regex_match(d, m, re_compare)) {
            out_of_bounds(m, tokens, pointer);
        } else if (d == "Failed to match against any enum values.") {
            not_in_enum(tokens, pointer, value);
        } else if (d == "Failed to match expected value set by 'const' constraint.") {
            const std::string expected = first_value_of(tokens, "const");
            add_line(pointer, expected.empty() ? "has the wrong value" : "must be " + expected);
        } else if (d == "Failed to match regex specified by 'pattern' constraint.") {
            std::string pattern;
            for (const auto& n : nodes_at(tokens))
                if (const auto p = n.schema->find("pattern"); p != n.schema->end() && p->is_string()) {
                    pattern = p->get<std::string>();
                    break;
                }
            add_line(pointer, pattern.empty() ? "has the wrong format" : "must match the pattern " + pattern);
        } else if (std::regex_match(d, m, re_count)) {
            const std::string what =
                m[1] == "Array" ? " items" : (m[1] == "String" ? " characters" : " keys");
            const std::string bound = m[3] == "more" ? "at most " : "at least ";
            add_line(pointer, "must have " + bound + m[4].str() + what);
        } else if (d.rfind("Failed to validate", 0) == 0 || d.rfind("Cannot validate item", 0) == 0) {
            wrappers_.push_back({pointer, "does not match the schema"});
        } else {
            std::string msg = d;
            if (!msg.empty()) msg[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(msg[0])));
            if (!msg.empty() && msg.back() == '.') msg.pop_back();
            add_line(pointer, msg);
        }
    }

    // valijson names only the first unknown key; report every key no applicable schema lists.
    void unknown_keys(const std::string& first, const std::vector<std::string>& tokens,
                      const std::string& pointer, const json* value) {
        std::set<std::string> known;
        for (const auto& n : nodes_at(tokens))
            if (const auto p = n.schema->find("properties"); p != n.schema->end() && p->is_object())
                for (const auto& [k, _] : p->items()) known.insert(k);
        std::vector<std::string> unknown{first};
        if (value && value->is_object())
            for (const auto& [k, _] : value->items())
                if (!known.count(k) && k != unknown.front()) unknown.push_back(k);
        for (const auto& k : unknown) {
            std::string msg = "unknown key";
            std::string best;
            std::size_t best_d = 3;
            for (const auto& kk : known) {
                const std::size_t dist = edit_distance(k, kk);
                if (dist < best_d) best_d = dist, best = kk;
            }
            if (!best.empty()) msg += " (did you mean '" + best + "'?)";
            add_line(pointer + "/" + json_pointer_escape(k), msg);
        }
    }

    void wrong_type(const std::vector<std::string>& tokens, const std::string& pointer, const json* value) {
        std::vector<std::string> types;
        for (const auto& n : nodes_at(tokens)) {
            const auto t = n.schema->find("type");
            if (t == n.schema->end()) continue;
            std::vector<std::string> ts;
            if (t->is_string())
                ts.push_back(t->get<std::string>());
            else if (t->is_array())
                for (const auto& x : *t)
                    if (x.is_string()) ts.push_back(x.get<std::string>());
            for (const auto& x : ts) {
                const std::string phrase = schema_type_phrase(x);
                if (std::find(types.begin(), types.end(), phrase) == types.end()) types.push_back(phrase);
            }
        }
        std::string msg = types.empty() ? "has the wrong type" : "must be " + join_or(types);
        if (value) msg += ", not " + type_name(*value);
        add_line(pointer, msg);
    }

    void out_of_bounds(const std::smatch& m, const std::vector<std::string>& tokens,
                       const std::string& pointer) {
        const bool greater = m[1] == "greater";
        const bool inclusive = m[2].matched && m[2].length() > 0;
        std::string bound;
        const char* key = greater ? (inclusive ? "minimum" : "exclusiveMinimum")
                                  : (inclusive ? "maximum" : "exclusiveMaximum");
        for (const auto& n : nodes_at(tokens))
            if (const auto b = n.schema->find(key); b != n.schema->end() && b->is_number()) {
                bound = format_value(*b);
                break;
            }
        if (bound.empty()) {
            try {
                bound = format_number(std::stod(m[3].str()));
            } catch (const std::exception&) {
                bound = m[3].str();
            }
        }
        add_line(pointer, std::string("must be ") + (greater ? ">" : "<") + (inclusive ? "= " : " ") + bound);
    }

    void not_in_enum(const std::vector<std::string>& tokens, const std::string& pointer, const json* value) {
        std::vector<std::string> allowed;
        for (const auto& n : nodes_at(tokens))
            if (const auto e = n.schema->find("enum"); e != n.schema->end() && e->is_array())
                for (const auto& x : *e) allowed.push_back(format_value(x));
        const std::string what = tokens.size() == 1 && tokens[0] == "kind" ? "unknown kind" : "unknown value";
        std::string msg = value ? what + " " + format_value(*value) : what;
        if (!allowed.empty()) msg += "; must be one of " + join_or(allowed);
        add_line(pointer, msg);
    }

    // One error per field: a wrong type makes the other complaints about that value moot; distinct reasons
    // for the same field are joined.
    static std::vector<ValidationError> merged_per_field(const std::vector<ValidationError>& out) {
        std::vector<ValidationError> merged;
        for (const auto& e : out) {
            auto it = std::find_if(merged.begin(), merged.end(),
                                   [&](const ValidationError& x) { return x.pointer == e.pointer; });
            if (it == merged.end()) {
                merged.push_back(e);
                continue;
            }
            const bool new_is_type =
                e.message.rfind("must be ", 0) == 0 && e.message.find(", not ") != std::string::npos;
            const bool old_is_type =
                it->message.rfind("must be ", 0) == 0 && it->message.find(", not ") != std::string::npos;
            if (old_is_type) continue;
            if (new_is_type)
                it->message = e.message;
            else
                it->message += "; " + e.message;
        }
        return merged;
    }
};

}  // namespace

std::vector<ValidationError> SchemaRegistry::validate(const std::string& schema_name, const json& doc) const {
    if (!has(schema_name)) throw std::invalid_argument("unknown schema '" + schema_name + "'");
    const Impl& impl = *impl_;
    const std::string name = schema_for_kind(impl, schema_name, doc);
    valijson::Validator validator(valijson::Validator::kStrongTypes);
    valijson::ValidationResults results;
    valijson::adapters::NlohmannJsonAdapter target(doc);
    if (validator.validate(*impl.compiled.at(name), target, &results)) return {};
    ErrorWords words(impl, name, doc);
    valijson::ValidationResults::Error error;
    while (results.popError(error)) words.add(error);
    return words.finish();
}

std::filesystem::path default_schema_dir() {
    if (const char* env = std::getenv("GMDEM_SCHEMA_DIR"); env && *env) return env;
    const std::filesystem::path compiled = GMDEM_SCHEMA_DIR_DEFAULT;
    std::error_code ec;
    if (!compiled.empty() && std::filesystem::is_directory(compiled, ec)) return compiled;
    return "/usr/share/gmdem/schemas";
}

}  // namespace gmdem::io
