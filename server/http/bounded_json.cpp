#include "server/http/bounded_json.hpp"

#include <utility>
#include <vector>

#include "engine/io/schema_validator.hpp"

namespace gmdem::server::http {

namespace {

using nlohmann::json;

// Builds the document as nlohmann's own DOM parser does (a stack of open containers; a child is added to its
// parent before it is filled, and nothing else is added to the parent meanwhile, so the pointers stay valid),
// and remembers the key of each open object for error pointers.
class BoundedBuilder : public nlohmann::json_sax<json> {
  public:
    explicit BoundedBuilder(std::size_t max_depth) : max_depth_(max_depth) {}

    bool null() override { return add(json(nullptr)); }
    bool boolean(bool v) override { return add(json(v)); }
    bool number_integer(number_integer_t v) override { return add(json(v)); }
    bool number_unsigned(number_unsigned_t v) override { return add(json(v)); }
    bool number_float(number_float_t v, const string_t&) override { return add(json(v)); }
    bool string(string_t& v) override { return add(json(std::move(v))); }
    bool binary(binary_t& v) override { return add(json::binary(std::move(v))); }
    bool start_object(std::size_t) override { return open(json::object()); }
    bool start_array(std::size_t) override { return open(json::array()); }
    bool key(string_t& k) override {
        stack_.back().key = std::move(k);
        return true;
    }
    bool end_object() override { return close(); }
    bool end_array() override { return close(); }
    bool parse_error(std::size_t position, const std::string& last_token,
                     const nlohmann::detail::exception& ex) override {
        // 406: a number too large for a double (1e999); every other id is a syntax error.
        result_.error =
            ex.id == 406 ? BoundedJsonParse::Error::NumberOverflow : BoundedJsonParse::Error::Syntax;
        result_.byte = position > 0 ? position - 1 : 0;
        result_.token = last_token.substr(0, 64);
        result_.pointer = pointer();
        return false;
    }

    BoundedJsonParse finish(bool ok) {
        if (ok && result_.error == BoundedJsonParse::Error::None) result_.value = std::move(root_);
        return std::move(result_);
    }
    void set_byte(std::size_t b) { result_.byte = b; }
    bool too_deep() const { return result_.error == BoundedJsonParse::Error::TooDeep; }

  private:
    struct Frame {
        json* node;
        std::string key;  // objects: the key of the member being read
    };

    json* place(json&& v) {
        if (stack_.empty()) {
            root_ = std::move(v);
            return &root_;
        }
        Frame& top = stack_.back();
        if (top.node->is_array()) {
            top.node->push_back(std::move(v));
            return &top.node->back();
        }
        json& slot = (*top.node)[top.key];
        slot = std::move(v);
        return &slot;
    }
    bool add(json&& v) {
        place(std::move(v));
        return true;
    }
    bool open(json&& container) {
        if (stack_.size() + 1 > max_depth_) {
            result_.error = BoundedJsonParse::Error::TooDeep;
            result_.pointer = pointer();
            return false;
        }
        json* node = place(std::move(container));
        stack_.push_back({node, {}});
        return true;
    }
    bool close() {
        stack_.pop_back();
        return true;
    }
    // Where the parser is: each open container's member being read (an array's next index for the innermost).
    std::string pointer() const {
        std::string out;
        for (std::size_t i = 0; i < stack_.size() && out.size() < 200; ++i) {
            const Frame& f = stack_[i];
            if (f.node->is_array()) {
                const std::size_t n = f.node->size();
                out += "/" + std::to_string(i + 1 < stack_.size() && n > 0 ? n - 1 : n);
            } else {
                out += "/" + gmdem::io::json_pointer_escape(f.key);
            }
        }
        if (out.size() > 200) out = out.substr(0, 200) + "...";
        return out;
    }

    std::size_t max_depth_;
    json root_;
    std::vector<Frame> stack_;
    BoundedJsonParse result_;
};

// The byte where the container that broke the limit opens: the (max_depth + 1)-th unclosed '[' or '{'
// outside strings. Only called once the SAX parse stopped there, so the text up to it is valid JSON.
std::size_t depth_violation_byte(std::string_view text, std::size_t max_depth) {
    std::size_t depth = 0;
    bool in_string = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (in_string) {
            if (c == '\\')
                ++i;
            else if (c == '"')
                in_string = false;
        } else if (c == '"') {
            in_string = true;
        } else if (c == '[' || c == '{') {
            if (++depth > max_depth) return i;
        } else if (c == ']' || c == '}') {
            if (depth > 0) --depth;
        }
    }
    return text.size();
}

}  // namespace

BoundedJsonParse parse_bounded_json(std::string_view text, std::size_t max_depth) {
    BoundedBuilder builder(max_depth);
    const bool ok = json::sax_parse(text.begin(), text.end(), &builder);
    if (builder.too_deep()) builder.set_byte(depth_violation_byte(text, max_depth));
    return builder.finish(ok);
}

}  // namespace gmdem::server::http
