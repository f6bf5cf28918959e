// src/core/json.h: a small strict JSON reader (RFC 8259) for scripts and reference files, and quote() for
// writers. Mapping a document onto structs, and what its fields mean, is left to each reader.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/error.h"

namespace vkprt::json {

// Limits that keep hostile input from exhausting the stack or memory.
constexpr int kMaxDepth = 256;                         // arrays and objects nested inside each other
constexpr size_t kMaxTextBytes = size_t(64) << 20;     // 64 MiB of text

enum class Kind { Null, Bool, Number, String, Array, Object };

struct Member;

// One JSON value. The accessors for a kind (array(), number(), ...) PRT_ASSERT that the value is of that kind:
// check with isArray() and friends first. Objects keep their members in document order.
class Value {
public:
    Value() = default; // null
    explicit Value(bool b) : v_(b) {}
    explicit Value(double d) : v_(d) {}
    explicit Value(std::string s) : v_(std::move(s)) {}
    explicit Value(const char* s) : v_(std::string(s)) {} // not Value(bool)
    explicit Value(std::vector<Value> items) : v_(std::move(items)) {}
    explicit Value(std::vector<Member> members);

    Kind kind() const { return static_cast<Kind>(v_.index()); }
    bool isNull() const { return kind() == Kind::Null; }
    bool isBool() const { return kind() == Kind::Bool; }
    bool isNumber() const { return kind() == Kind::Number; }
    bool isString() const { return kind() == Kind::String; }
    bool isArray() const { return kind() == Kind::Array; }
    bool isObject() const { return kind() == Kind::Object; }

    bool boolean() const;
    double number() const;
    const std::string& string() const;
    const std::vector<Value>& array() const;
    const std::vector<Member>& members() const; // an object's members, in document order

    // The member named `key` of an object (keys are unique, parse() sees to it), or null when there is none or
    // this is not an object. Linear in the member count.
    const Value* find(std::string_view key) const;

private:
    // The alternatives in Kind's order: kind() is the index.
    std::variant<std::monostate, bool, double, std::string, std::vector<Value>, std::vector<Member>> v_;
};

struct Member {
    std::string key;
    Value value;
};

inline Value::Value(std::vector<Member> members) : v_(std::move(members)) {}

// Parses one JSON text. Strict RFC 8259: no comments, trailing commas, single quotes, NaN or leading zeros;
// strings must be valid UTF-8 with control characters escaped; \uXXXX escapes (surrogate pairs included)
// become UTF-8; numbers become the nearest double (magnitudes beyond a double's range are an error, tiny
// ones round to 0); duplicate keys in one object are an error. A leading UTF-8 byte order mark is skipped
// (RFC 8259 section 8.1 allows it). Never throws: every problem, out of memory included, is an Error whose
// message is one line, "line L, column C: what", for the caller to prefix with the file's name. Lines and
// columns count from 1; a column counts characters (UTF-8 code points), so a tab is one column.
Result<Value> parse(std::string_view text);

// `s` as a JSON string literal with its quotes: '"', '\' and control characters escaped (\n, \t, ... or
// \u00XX), other characters kept as UTF-8. Bytes that are not valid UTF-8 become U+FFFD, so the result is
// always valid JSON.
std::string quote(std::string_view s);

} // namespace vkprt::json
