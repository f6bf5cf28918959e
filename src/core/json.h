// src/core/json.h: a small strict JSON reader (RFC 8259) for scripts and reference files, and quote() for
// writers. Mapping a document onto structs, and what its fields mean, is left to each reader.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <type_traits>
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
    // Defined below Member: the variant's special members need it complete (clang instantiates them here).
    Value(); // null
    explicit Value(bool b);
    explicit Value(double d);
    explicit Value(std::string s);
    explicit Value(const char* s); // not Value(bool)
    explicit Value(std::vector<Value> items);
    explicit Value(std::vector<Member> members);
    Value(const Value&);
    Value(Value&&) noexcept;
    Value& operator=(const Value&);
    Value& operator=(Value&&) noexcept;
    ~Value();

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

inline Value::Value() = default;
inline Value::Value(bool b) : v_(b) {}
inline Value::Value(double d) : v_(d) {}
inline Value::Value(std::string s) : v_(std::move(s)) {}
inline Value::Value(const char* s) : v_(std::string(s)) {}
inline Value::Value(std::vector<Value> items) : v_(std::move(items)) {}
inline Value::Value(std::vector<Member> members) : v_(std::move(members)) {}
inline Value::Value(const Value&) = default;
inline Value::Value(Value&&) noexcept = default;
inline Value& Value::operator=(const Value&) = default;
inline Value& Value::operator=(Value&&) noexcept = default;
inline Value::~Value() = default;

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

// The one writer of every JSON text vkprt prints or writes (bake --json, sh, bench --report, cache list --json):
// values go in document order, the commas and colons come from the writer, strings through quote(), numbers
// with 9 significant digits (%.9g: a float exactly, a double to 1e-9) and non-finite ones as null (JSON has no
// NaN), so its output always parses. PRT_ASSERTs a well-formed sequence: a key before each value of an object,
// none in an array, every object and array closed before text().
class Writer {
public:
    Writer& beginObject();
    Writer& endObject();
    Writer& beginArray();
    Writer& endArray();
    Writer& key(std::string_view name); // in an object, before each value
    Writer& value(std::string_view s);
    Writer& value(const std::string& s) { return value(std::string_view(s)); }
    Writer& value(const char* s) { return value(std::string_view(s)); }
    Writer& value(double v);
    Writer& value(bool b);
    template <class T>
        requires(std::is_integral_v<T> && !std::is_same_v<T, bool>)
    Writer& value(T v) {
        return raw(std::to_string(v));
    }
    Writer& null();
    // key(name).value(v)
    template <class T>
    Writer& field(std::string_view name, const T& v) {
        key(name);
        return value(v);
    }
    // A line break before the next key or value, for files people read too (bench's report, a frame a line).
    Writer& newline();
    // The finished text (one value, complete).
    const std::string& text() const;

private:
    Writer& raw(std::string_view token); // a scalar token, after the separator its place needs
    void separate(bool isKey);
    void open(char c, bool object);
    void close(char c, bool object);

    struct Level {
        bool object;
        bool empty = true;
    };
    std::string out_;
    std::vector<Level> levels_;
    bool afterKey_ = false, breakLine_ = false, done_ = false;
};

} // namespace vkprt::json
