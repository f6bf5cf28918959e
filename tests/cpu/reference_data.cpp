// tests/cpu/reference_data.cpp: a small recursive-descent JSON reader (RFC 8259, enough for our reference
// files: no \u escapes beyond ASCII) and the mapping of sh-reference.json onto ShReference. Debian's tinygltf
// package ships no nlohmann/json.hpp, and the tests need nothing more than this.
#include "reference_data.h"

#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace vkprt::test {
namespace {

struct Json {
    enum class Kind { Null, Bool, Number, String, Array, Object } kind = Kind::Null;
    double number = 0.0;
    std::string text;
    std::vector<Json> items;
    std::map<std::string, Json> fields;
};

class Parser {
public:
    Parser(const std::string& text, std::string name) : s_(text), name_(std::move(name)) {}

    Json document() {
        Json v = value();
        skipSpace();
        if (pos_ != s_.size()) fail("trailing characters");
        return v;
    }

private:
    [[noreturn]] void fail(const std::string& why) const {
        throw std::runtime_error(name_ + ": offset " + std::to_string(pos_) + ": " + why);
    }
    void skipSpace() {
        while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\n' || s_[pos_] == '\r' || s_[pos_] == '\t'))
            ++pos_;
    }
    bool eat(char c) {
        skipSpace();
        if (pos_ < s_.size() && s_[pos_] == c) return ++pos_, true;
        return false;
    }
    void expect(char c) {
        if (!eat(c)) fail(std::string("expected '") + c + "'");
    }
    bool word(const char* w) {
        size_t n = std::char_traits<char>::length(w);
        if (s_.compare(pos_, n, w) != 0) return false;
        pos_ += n;
        return true;
    }

    Json value() {
        skipSpace();
        if (pos_ >= s_.size()) fail("unexpected end");
        Json v;
        char c = s_[pos_];
        if (c == '{') return object();
        if (c == '[') return array();
        if (c == '"') return v.kind = Json::Kind::String, v.text = string(), v;
        if (word("true")) return v.kind = Json::Kind::Bool, v.number = 1.0, v;
        if (word("false")) return v.kind = Json::Kind::Bool, v;
        if (word("null")) return v;
        const char* start = s_.c_str() + pos_;
        char* end = nullptr;
        v.number = std::strtod(start, &end); // also takes "-0.0" and exponents
        if (end == start) fail("expected a value");
        pos_ += size_t(end - start);
        v.kind = Json::Kind::Number;
        return v;
    }
    Json array() {
        Json v;
        v.kind = Json::Kind::Array;
        expect('[');
        if (eat(']')) return v;
        do v.items.push_back(value());
        while (eat(','));
        expect(']');
        return v;
    }
    Json object() {
        Json v;
        v.kind = Json::Kind::Object;
        expect('{');
        if (eat('}')) return v;
        do {
            skipSpace();
            std::string key = string();
            expect(':');
            v.fields[key] = value();
        } while (eat(','));
        expect('}');
        return v;
    }
    std::string string() {
        if (pos_ >= s_.size() || s_[pos_] != '"') fail("expected a string");
        std::string out;
        for (++pos_; pos_ < s_.size() && s_[pos_] != '"'; ++pos_) {
            if (s_[pos_] != '\\') {
                out += s_[pos_];
                continue;
            }
            if (++pos_ >= s_.size()) break;
            char e = s_[pos_];
            if (e == 'u') { // \uXXXX: ASCII only, which is all our files use
                out += char(std::strtol(s_.substr(pos_ + 1, 4).c_str(), nullptr, 16));
                pos_ += 4;
            } else {
                out += e == 'n' ? '\n' : e == 't' ? '\t' : e == 'r' ? '\r' : e == 'b' ? '\b' : e == 'f' ? '\f' : e;
            }
        }
        if (pos_ >= s_.size()) fail("unterminated string");
        ++pos_;
        return out;
    }

    const std::string& s_;
    std::string name_;
    size_t pos_ = 0;
};

// Shape checks: each names the field, so a changed file says what changed.
const Json& field(const Json& obj, const std::string& key) {
    auto it = obj.fields.find(key);
    if (obj.kind != Json::Kind::Object || it == obj.fields.end())
        throw std::runtime_error("sh-reference.json: missing field \"" + key + "\"");
    return it->second;
}

std::vector<double> numbers(const Json& array, const char* what) {
    if (array.kind != Json::Kind::Array) throw std::runtime_error(std::string("sh-reference.json: ") + what);
    std::vector<double> out;
    for (const Json& item : array.items) {
        if (item.kind != Json::Kind::Number) throw std::runtime_error(std::string("sh-reference.json: ") + what);
        out.push_back(item.number);
    }
    return out;
}

glm::dvec3 vec3Of(const Json& array, const char* what) {
    std::vector<double> v = numbers(array, what);
    if (v.size() != 3) throw std::runtime_error(std::string("sh-reference.json: ") + what + " is not 3 numbers");
    return {v[0], v[1], v[2]};
}

// A list of rows of numbers, flattened row by row.
std::vector<double> rowsOf(const Json& rows, size_t rowLength, const char* what) {
    std::vector<double> out;
    for (const Json& row : rows.items) {
        std::vector<double> r = numbers(row, what);
        if (r.size() != rowLength) throw std::runtime_error(std::string("sh-reference.json: ") + what + " row size");
        out.insert(out.end(), r.begin(), r.end());
    }
    return out;
}

ShReference::Rotation rotationOf(const Json& entry, size_t coeffs) {
    ShReference::Rotation rot;
    std::vector<double> r = rowsOf(field(entry, "matrix"), 3, "rotation matrix");
    if (r.size() != 9) throw std::runtime_error("sh-reference.json: rotation matrix is not 3x3");
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) rot.matrix[col][row] = r[row * 3 + col]; // file rows -> glm columns
    rot.sh = rowsOf(field(entry, "sh_matrix"), coeffs, "sh_matrix");
    if (rot.sh.size() != coeffs * coeffs) throw std::runtime_error("sh-reference.json: sh_matrix is not square");
    return rot;
}

std::string joinedText(const Json& v) { // a string, or a list of strings joined by spaces
    if (v.kind == Json::Kind::String) return v.text;
    std::string out;
    for (const Json& item : v.items) out += (out.empty() ? "" : " ") + item.text;
    return out;
}

} // namespace

ShReference loadShReference() {
    const std::string path = PRT_SOURCE_DIR "/tests/data/sh-reference.json";
    std::ifstream file(path, std::ios::binary);
    if (!file) throw std::runtime_error(path + ": cannot open (it is committed under tests/data/)");
    std::stringstream buffer;
    buffer << file.rdbuf();
    const std::string text = buffer.str();
    const Json root = Parser(text, path).document();

    ShReference ref;
    ref.bands = int(field(root, "bands").number);
    const size_t coeffs = size_t(ref.bands) * ref.bands;
    for (const Json& d : field(root, "directions").items) ref.directions.push_back(vec3Of(d, "directions"));
    for (const Json& v : field(root, "values").items) {
        ref.values.push_back(numbers(v, "values"));
        if (ref.values.back().size() != coeffs) throw std::runtime_error("sh-reference.json: values row size");
    }
    for (const Json& r : field(root, "rotations").items) ref.rotations.push_back(rotationOf(r, coeffs));
    for (const Json& t : field(root, "unoccluded_transfer").items)
        ref.unoccludedTransfer.emplace_back(vec3Of(field(t, "normal"), "normal"),
                                            numbers(field(t, "transfer"), "transfer"));
    ref.rotationRule = joinedText(field(root, "rotation_rule"));
    ref.unoccludedTransferRule = joinedText(field(root, "unoccluded_transfer_rule"));
    ref.generatedBy = joinedText(field(root, "generated_by"));
    return ref;
}

} // namespace vkprt::test
