// src/core/json.cpp: recursive-descent JSON parser (RFC 8259) with line/column errors, and quote().
// The parser keeps one error and unwinds by returning false; nothing in it throws except allocation.
#include "core/json.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <new>
#include <unordered_set>

#include "core/check.h"

namespace vkprt::json {

bool Value::boolean() const {
    PRT_ASSERT(isBool(), "json::Value::boolean() on a value that is not a boolean");
    return std::get<bool>(v_);
}

double Value::number() const {
    PRT_ASSERT(isNumber(), "json::Value::number() on a value that is not a number");
    return std::get<double>(v_);
}

const std::string& Value::string() const {
    PRT_ASSERT(isString(), "json::Value::string() on a value that is not a string");
    return std::get<std::string>(v_);
}

const std::vector<Value>& Value::array() const {
    PRT_ASSERT(isArray(), "json::Value::array() on a value that is not an array");
    return std::get<std::vector<Value>>(v_);
}

const std::vector<Member>& Value::members() const {
    PRT_ASSERT(isObject(), "json::Value::members() on a value that is not an object");
    return std::get<std::vector<Member>>(v_);
}

const Value* Value::find(std::string_view key) const {
    if (!isObject()) return nullptr;
    for (const Member& m : std::get<std::vector<Member>>(v_))
        if (m.key == key) return &m.value;
    return nullptr;
}

namespace {

// Length of the valid UTF-8 sequence starting at s[i] (1..4), or 0 when it is not valid: overlong forms,
// UTF-16 surrogates and code points above U+10FFFF are invalid (RFC 3629).
size_t utf8Length(std::string_view s, size_t i) {
    const auto byte = [&](size_t k) { return i + k < s.size() ? uint8_t(s[i + k]) : uint8_t(0); };
    const auto cont = [&](size_t k) { return (byte(k) & 0xC0) == 0x80; };
    uint8_t b0 = byte(0);
    if (b0 < 0x80) return 1;
    if (b0 >= 0xC2 && b0 <= 0xDF) return cont(1) ? 2 : 0;
    if (b0 >= 0xE0 && b0 <= 0xEF) {
        uint8_t b1 = byte(1);
        bool ok = cont(1) && cont(2) && !(b0 == 0xE0 && b1 < 0xA0) && !(b0 == 0xED && b1 >= 0xA0);
        return ok ? 3 : 0;
    }
    if (b0 >= 0xF0 && b0 <= 0xF4) {
        uint8_t b1 = byte(1);
        bool ok = cont(1) && cont(2) && cont(3) && !(b0 == 0xF0 && b1 < 0x90) && !(b0 == 0xF4 && b1 >= 0x90);
        return ok ? 4 : 0;
    }
    return 0;
}

void appendUtf8(std::string& out, uint32_t cp) {
    if (cp < 0x80) {
        out += char(cp);
    } else if (cp < 0x800) {
        out += char(0xC0 | (cp >> 6));
        out += char(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
        out += char(0xE0 | (cp >> 12));
        out += char(0x80 | ((cp >> 6) & 0x3F));
        out += char(0x80 | (cp & 0x3F));
    } else {
        out += char(0xF0 | (cp >> 18));
        out += char(0x80 | ((cp >> 12) & 0x3F));
        out += char(0x80 | ((cp >> 6) & 0x3F));
        out += char(0x80 | (cp & 0x3F));
    }
}

bool isDigit(char c) { return c >= '0' && c <= '9'; }

class Parser {
public:
    explicit Parser(std::string_view text) : s_(text) {}

    Result<Value> document() {
        if (s_.size() > kMaxTextBytes) return errorAt(0, "the text is larger than 64 MiB");
        if (s_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
        Value root;
        if (!value(root, 0)) return errorAt(errorPos_, errorWhat_);
        skipSpace();
        if (pos_ < s_.size()) return errorAt(pos_, "unexpected " + describe(pos_) + " after the document");
        return root;
    }

    // "line L, column C: what" for byte offset `at`.
    Error errorAt(size_t at, const std::string& what) const {
        size_t line = 1, lineStart = 0;
        for (size_t i = 0; i < at && i < s_.size(); ++i) {
            bool lf = s_[i] == '\n', loneCr = s_[i] == '\r' && (i + 1 >= s_.size() || s_[i + 1] != '\n');
            if (lf || loneCr) ++line, lineStart = i + 1;
        }
        size_t column = 1;
        for (size_t i = lineStart; i < at && i < s_.size(); ++i)
            if ((uint8_t(s_[i]) & 0xC0) != 0x80) ++column; // count code points, not continuation bytes
        return Error{"line " + std::to_string(line) + ", column " + std::to_string(column) + ": " + what};
    }

    size_t position() const { return pos_; }

private:
    bool fail(size_t at, std::string what) {
        errorPos_ = at;
        errorWhat_ = std::move(what);
        return false;
    }

    // The character at `at`, for messages: 'x' for printable ASCII, a name or a byte value otherwise.
    std::string describe(size_t at) const {
        if (at >= s_.size()) return "end of input";
        uint8_t c = uint8_t(s_[at]);
        if (c == '\n') return "line break";
        if (c == '\t') return "tab";
        if (c == '\'') return "\"'\"";
        if (c >= 0x20 && c < 0x7F) return std::string("'") + char(c) + "'";
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02X", unsigned(c));
        return std::string("byte ") + hex;
    }

    void skipSpace() {
        while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\n' || s_[pos_] == '\r' || s_[pos_] == '\t'))
            ++pos_;
    }

    bool value(Value& out, int depth) {
        skipSpace();
        if (pos_ >= s_.size()) return fail(pos_, "unexpected end of input, expected a value");
        char c = s_[pos_];
        if (c == '{' || c == '[') {
            if (depth >= kMaxDepth) return fail(pos_, "nesting deeper than " + std::to_string(kMaxDepth) + " levels");
            return c == '{' ? object(out, depth + 1) : array(out, depth + 1);
        }
        if (c == '"') {
            std::string text;
            if (!string(text)) return false;
            out = Value(std::move(text));
            return true;
        }
        if (c == '-' || isDigit(c)) return number(out);
        if (c == 't') return literal("true", Value(true), out);
        if (c == 'f') return literal("false", Value(false), out);
        if (c == 'n') return literal("null", Value(), out);
        if (c == '/') return fail(pos_, "comments are not allowed in JSON");
        if (c == '\'') return fail(pos_, "strings take double quotes in JSON");
        return fail(pos_, "expected a value, found " + describe(pos_));
    }

    bool literal(std::string_view word, Value v, Value& out) {
        if (s_.substr(pos_, word.size()) != word) {
            size_t at = pos_;
            while (at < s_.size() && at - pos_ < word.size() && s_[at] == word[at - pos_]) ++at;
            if (at >= s_.size()) return fail(at, "unexpected end of input in '" + std::string(word) + "'");
            return fail(at, "invalid literal, expected '" + std::string(word) + "'");
        }
        pos_ += word.size();
        out = std::move(v);
        return true;
    }

    bool array(Value& out, int depth) {
        std::vector<Value> items;
        ++pos_; // '['
        skipSpace();
        if (pos_ < s_.size() && s_[pos_] == ']') {
            ++pos_;
            out = Value(std::move(items));
            return true;
        }
        for (;;) {
            items.emplace_back();
            if (!value(items.back(), depth)) return false;
            skipSpace();
            if (pos_ >= s_.size()) return fail(pos_, "unexpected end of input in an array, expected ',' or ']'");
            if (s_[pos_] == ']') break;
            if (s_[pos_] != ',') return fail(pos_, "expected ',' or ']' after an array element, found " + describe(pos_));
            ++pos_;
            skipSpace();
            if (pos_ < s_.size() && s_[pos_] == ']') return fail(pos_, "trailing comma before ']'");
        }
        ++pos_;
        out = Value(std::move(items));
        return true;
    }

    bool object(Value& out, int depth) {
        std::vector<Member> members;
        std::unordered_set<std::string> seen; // the keys, once there are too many for a linear scan
        ++pos_; // '{'
        skipSpace();
        if (pos_ < s_.size() && s_[pos_] == '}') {
            ++pos_;
            out = Value(std::move(members));
            return true;
        }
        for (;;) {
            skipSpace();
            if (pos_ >= s_.size()) return fail(pos_, "unexpected end of input in an object, expected a key");
            if (s_[pos_] != '"') return fail(pos_, "expected a key in double quotes, found " + describe(pos_));
            size_t keyPos = pos_;
            std::string key;
            if (!string(key)) return false;
            bool duplicate = false;
            if (members.size() < 16) {
                for (const Member& m : members) duplicate = duplicate || m.key == key;
            } else {
                if (seen.empty())
                    for (const Member& m : members) seen.insert(m.key);
                duplicate = !seen.insert(key).second;
            }
            if (duplicate)
                return fail(keyPos, "duplicate key " + (key.size() > 40 ? quote(key.substr(0, 40)) + "..." : quote(key)));
            skipSpace();
            if (pos_ >= s_.size()) return fail(pos_, "unexpected end of input, expected ':' after the key");
            if (s_[pos_] != ':') return fail(pos_, "expected ':' after the key, found " + describe(pos_));
            ++pos_;
            members.push_back(Member{std::move(key), Value()});
            if (!value(members.back().value, depth)) return false;
            skipSpace();
            if (pos_ >= s_.size()) return fail(pos_, "unexpected end of input in an object, expected ',' or '}'");
            if (s_[pos_] == '}') break;
            if (s_[pos_] != ',') return fail(pos_, "expected ',' or '}' after an object member, found " + describe(pos_));
            ++pos_;
            skipSpace();
            if (pos_ < s_.size() && s_[pos_] == '}') return fail(pos_, "trailing comma before '}'");
        }
        ++pos_;
        out = Value(std::move(members));
        return true;
    }

    bool hex4(size_t at, uint32_t& out) {
        out = 0;
        for (size_t i = 0; i < 4; ++i) {
            if (at + i >= s_.size()) return fail(at + i, "unexpected end of input in a \\u escape");
            char c = s_[at + i];
            uint32_t d = isDigit(c) ? uint32_t(c - '0')
                       : (c >= 'a' && c <= 'f') ? uint32_t(c - 'a' + 10)
                       : (c >= 'A' && c <= 'F') ? uint32_t(c - 'A' + 10)
                       : 16;
            if (d == 16) return fail(at + i, "expected 4 hex digits after \\u, found " + describe(at + i));
            out = out * 16 + d;
        }
        return true;
    }

    // At '"'; leaves pos_ after the closing quote.
    bool string(std::string& out) {
        const size_t start = pos_++;
        for (;;) {
            if (pos_ >= s_.size()) return fail(start, "unterminated string (it starts here)");
            uint8_t c = uint8_t(s_[pos_]);
            if (c == '"') {
                ++pos_;
                return true;
            }
            if (c == '\n') return fail(pos_, "line break in a string (a missing '\"', or write it as \\n)");
            if (c < 0x20) {
                char hex[8];
                std::snprintf(hex, sizeof hex, "%04X", unsigned(c));
                return fail(pos_, std::string("control character U+") + hex + " in a string (escape it)");
            }
            if (c == '\\') {
                if (!escape(out)) return false;
                continue;
            }
            size_t n = utf8Length(s_, pos_);
            if (n == 0) return fail(pos_, "invalid UTF-8 in a string");
            out.append(s_.substr(pos_, n));
            pos_ += n;
        }
    }

    // At '\'; appends the escaped character and leaves pos_ after the escape.
    bool escape(std::string& out) {
        const size_t at = pos_++;
        if (pos_ >= s_.size()) return fail(pos_, "unexpected end of input in an escape");
        char e = s_[pos_++];
        switch (e) {
        case '"': out += '"'; return true;
        case '\\': out += '\\'; return true;
        case '/': out += '/'; return true;
        case 'b': out += '\b'; return true;
        case 'f': out += '\f'; return true;
        case 'n': out += '\n'; return true;
        case 'r': out += '\r'; return true;
        case 't': out += '\t'; return true;
        case 'u': break;
        default:
            if (pos_ - 1 < s_.size() && e >= 0x20 && e < 0x7F) return fail(at, std::string("invalid escape \\") + e);
            return fail(at, "invalid escape: '\\' followed by " + describe(pos_ - 1));
        }
        uint32_t cp = 0;
        if (!hex4(pos_, cp)) return false;
        pos_ += 4;
        if (cp >= 0xDC00 && cp <= 0xDFFF) return fail(at, "lone low surrogate in a \\u escape");
        if (cp >= 0xD800 && cp <= 0xDBFF) { // a high surrogate: a low one must follow (RFC 8259 section 7)
            if (s_.substr(pos_, 2) != "\\u") return fail(at, "high surrogate not followed by a \\u low surrogate");
            uint32_t low = 0;
            if (!hex4(pos_ + 2, low)) return false;
            if (low < 0xDC00 || low > 0xDFFF) return fail(pos_, "high surrogate not followed by a low surrogate");
            pos_ += 6;
            cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
        }
        appendUtf8(out, cp);
        return true;
    }

    // -? (0 | [1-9][0-9]*) (. [0-9]+)? ([eE] [+-]? [0-9]+)?, checked here; std::from_chars converts (it rounds
    // correctly and ignores the locale).
    bool number(Value& out) {
        const size_t start = pos_;
        if (s_[pos_] == '-') ++pos_;
        if (pos_ >= s_.size()) return fail(pos_, "unexpected end of input, expected a digit after '-'");
        if (!isDigit(s_[pos_])) return fail(pos_, "expected a digit after '-', found " + describe(pos_));
        if (s_[pos_] == '0' && pos_ + 1 < s_.size() && isDigit(s_[pos_ + 1]))
            return fail(pos_, "leading zeros are not allowed in numbers");
        // The decimal exponent of the first non-zero digit tells underflow from overflow when from_chars fails.
        bool seenNonZero = false;
        long leadExponent = 0;
        const size_t intStart = pos_;
        while (pos_ < s_.size() && isDigit(s_[pos_])) ++pos_;
        for (size_t i = intStart; i < pos_ && !seenNonZero; ++i)
            if (s_[i] != '0') seenNonZero = true, leadExponent = long(pos_ - i) - 1;
        if (pos_ < s_.size() && s_[pos_] == '.') {
            ++pos_;
            if (pos_ >= s_.size()) return fail(pos_, "unexpected end of input, expected a digit after '.'");
            if (!isDigit(s_[pos_])) return fail(pos_, "expected a digit after '.', found " + describe(pos_));
            for (long k = 1; pos_ < s_.size() && isDigit(s_[pos_]); ++pos_, ++k)
                if (!seenNonZero && s_[pos_] != '0') seenNonZero = true, leadExponent = -k;
        }
        long exponent = 0;
        if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
            ++pos_;
            bool negative = pos_ < s_.size() && s_[pos_] == '-';
            if (pos_ < s_.size() && (s_[pos_] == '+' || s_[pos_] == '-')) ++pos_;
            if (pos_ >= s_.size()) return fail(pos_, "unexpected end of input, expected a digit in the exponent");
            if (!isDigit(s_[pos_])) return fail(pos_, "expected a digit in the exponent, found " + describe(pos_));
            for (; pos_ < s_.size() && isDigit(s_[pos_]); ++pos_)
                exponent = std::min(exponent * 10 + (s_[pos_] - '0'), 1000000000L); // saturates; the range check follows
            if (negative) exponent = -exponent;
        }
        double d = 0.0;
        auto [end, ec] = std::from_chars(s_.data() + start, s_.data() + pos_, d);
        if (ec == std::errc::result_out_of_range) {
            if (!seenNonZero || leadExponent + exponent < 0) {
                d = s_[start] == '-' ? -0.0 : 0.0; // below the smallest subnormal: round to zero
            } else {
                return fail(start, "number out of range (a double reaches about 1.8e308)");
            }
        } else if (ec != std::errc() || end != s_.data() + pos_) {
            return fail(start, "unreadable number"); // not reached: the grammar was checked above
        }
        out = Value(d);
        return true;
    }

    std::string_view s_;
    size_t pos_ = 0;
    size_t errorPos_ = 0;
    std::string errorWhat_;
};

} // namespace

Result<Value> parse(std::string_view text) {
    Parser parser(text);
    try {
        return parser.document();
    } catch (const std::bad_alloc&) { // the only exception the parser can meet; callers get an Error instead
        return parser.errorAt(parser.position(), "out of memory while reading the document");
    }
}

std::string quote(std::string_view s) {
    std::string out;
    out.reserve(s.size() + 2);
    out += '"';
    for (size_t i = 0; i < s.size();) {
        uint8_t c = uint8_t(s[i]);
        if (c == '"' || c == '\\') {
            out += '\\';
            out += char(c);
        } else if (c < 0x20) {
            switch (c) {
            case '\b': out += "\\b"; break;
            case '\f': out += "\\f"; break;
            case '\n': out += "\\n"; break;
            case '\r': out += "\\r"; break;
            case '\t': out += "\\t"; break;
            default: {
                char hex[8];
                std::snprintf(hex, sizeof hex, "\\u%04X", unsigned(c));
                out += hex;
            }
            }
        } else if (c >= 0x80) {
            size_t n = utf8Length(s, i);
            if (n == 0) {
                out += "\xEF\xBF\xBD"; // U+FFFD for a byte that starts no valid sequence
                ++i;
                continue;
            }
            out.append(s.substr(i, n));
            i += n;
            continue;
        } else {
            out += char(c);
        }
        ++i;
    }
    out += '"';
    return out;
}

// Writer.
void Writer::separate(bool isKey) {
    PRT_ASSERT(!done_, "a JSON value after the text's one value");
    if (levels_.empty()) {
        PRT_ASSERT(!isKey, "a key outside an object");
        return;
    }
    Level& level = levels_.back();
    if (afterKey_) {
        PRT_ASSERT(!isKey, "two keys in a row");
        afterKey_ = false;
        return;
    }
    PRT_ASSERT(level.object == isKey, level.object ? "a value without its key in an object" : "a key in an array");
    if (!level.empty) out_ += breakLine_ ? "," : ", ";
    level.empty = false;
    if (breakLine_) out_ += "\n" + std::string(levels_.size(), ' ');
    breakLine_ = false;
}

Writer& Writer::raw(std::string_view token) {
    separate(false);
    out_ += token;
    if (levels_.empty()) done_ = true;
    return *this;
}

void Writer::open(char c, bool object) {
    separate(false);
    out_ += c;
    levels_.push_back({object});
}

void Writer::close(char c, bool object) {
    PRT_ASSERT(!levels_.empty() && levels_.back().object == object && !afterKey_, "a JSON close that opens nothing");
    levels_.pop_back();
    breakLine_ = false;
    out_ += c;
    if (levels_.empty()) done_ = true;
}

Writer& Writer::beginObject() {
    open('{', true);
    return *this;
}
Writer& Writer::endObject() {
    close('}', true);
    return *this;
}
Writer& Writer::beginArray() {
    open('[', false);
    return *this;
}
Writer& Writer::endArray() {
    close(']', false);
    return *this;
}

Writer& Writer::key(std::string_view name) {
    separate(true);
    out_ += quote(name);
    out_ += ": ";
    afterKey_ = true;
    return *this;
}

Writer& Writer::value(std::string_view s) { return raw(quote(s)); }
Writer& Writer::value(bool b) { return raw(b ? "true" : "false"); }
Writer& Writer::null() { return raw("null"); }
Writer& Writer::value(double v) {
    if (!std::isfinite(v)) return null();
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.9g", v);
    return raw(buffer);
}

Writer& Writer::newline() {
    breakLine_ = true;
    return *this;
}

const std::string& Writer::text() const {
    PRT_ASSERT(done_, "an unfinished JSON text");
    return out_;
}

} // namespace vkprt::json
