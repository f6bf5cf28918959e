// tests/cpu/json_test.cpp: src/core/json.h: valid documents, every escape, numbers, error positions and
// messages, the depth limit, and hostile input (every truncation and many byte flips of a sample) not crashing.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/json.h"

using namespace vkprt;

namespace {

json::Value parsed(std::string_view text) {
    Result<json::Value> r = json::parse(text);
    EXPECT_TRUE(r.ok()) << text << ": " << (r.ok() ? "" : r.error().message);
    return r.ok() ? r.value() : json::Value();
}

std::string errorOf(std::string_view text) {
    Result<json::Value> r = json::parse(text);
    return r.ok() ? "(parsed)" : r.error().message;
}

double numberOf(std::string_view text) {
    json::Value v = parsed(text);
    return v.isNumber() ? v.number() : std::nan("");
}

std::string stringOf(std::string_view text) {
    json::Value v = parsed(text);
    return v.isString() ? v.string() : "(not a string)";
}

} // namespace

TEST(Json, ParsesScalarsAtTheTop) {
    EXPECT_TRUE(parsed("null").isNull());
    EXPECT_TRUE(parsed("true").boolean());
    EXPECT_FALSE(parsed("false").boolean());
    EXPECT_EQ(parsed("\"x\"").string(), "x");
    EXPECT_EQ(parsed("0").number(), 0.0);
    EXPECT_EQ(parsed("true").kind(), json::Kind::Bool);
}

TEST(Json, ParsesNumbers) {
    EXPECT_EQ(numberOf("0"), 0.0);
    EXPECT_FALSE(std::signbit(numberOf("0")));
    EXPECT_EQ(numberOf("-0"), 0.0);
    EXPECT_TRUE(std::signbit(numberOf("-0")));
    EXPECT_TRUE(std::signbit(numberOf("-0.0e5")));
    EXPECT_EQ(numberOf("42"), 42.0);
    EXPECT_EQ(numberOf("-17"), -17.0);
    EXPECT_EQ(numberOf("0.1"), 0.1); // correctly rounded
    EXPECT_EQ(numberOf("-1.5"), -1.5);
    EXPECT_EQ(numberOf("1e2"), 100.0);
    EXPECT_EQ(numberOf("1E+2"), 100.0);
    EXPECT_EQ(numberOf("-2.5e-3"), -2.5e-3);
    EXPECT_EQ(numberOf("6.02214076E23"), 6.02214076e23);
    EXPECT_EQ(numberOf("123456789012"), 123456789012.0);
    EXPECT_EQ(numberOf("1.7976931348623157e308"), 1.7976931348623157e308);
    EXPECT_EQ(numberOf("5e-324"), 5e-324);                 // the smallest subnormal
    EXPECT_EQ(numberOf("1e-400"), 0.0);                    // below it: rounds to zero, not an error
    EXPECT_TRUE(std::signbit(numberOf("-1e-400")));
    EXPECT_EQ(numberOf("0." + std::string(400, '0') + "1"), 0.0);   // the same written out
    EXPECT_EQ(numberOf("1" + std::string(400, '0') + "e-390"), 1e10); // big digits, small exponent
    EXPECT_EQ(numberOf("0e99999999999999999999"), 0.0); // zero with a huge exponent is still zero
}

TEST(Json, ParsesEveryEscape) {
    EXPECT_EQ(stringOf(R"("\" \\ \/ \b \f \n \r \t")"), "\" \\ / \b \f \n \r \t");
    EXPECT_EQ(stringOf(R"("\u0041\u00e9\u00E9")"), "A\xC3\xA9\xC3\xA9");        // é both cases of hex
    EXPECT_EQ(stringOf(R"("\u20AC")"), "\xE2\x82\xAC");                         // euro sign, 3 bytes
    EXPECT_EQ(stringOf(R"("\uD83D\uDE00")"), "\xF0\x9F\x98\x80");               // U+1F600, a surrogate pair
    EXPECT_EQ(stringOf(R"("\uDBFF\uDFFF")"), "\xF4\x8F\xBF\xBF");               // U+10FFFF, the last one
    EXPECT_EQ(stringOf(R"("a\u0000b")"), std::string("a\0b", 3));               // NUL survives
    EXPECT_EQ(stringOf("\"h\xC3\xA9llo \xF0\x9F\x98\x80\""), "h\xC3\xA9llo \xF0\x9F\x98\x80"); // raw UTF-8 kept
    EXPECT_EQ(stringOf(R"("")"), "");
}

TEST(Json, ParsesNestingInDocumentOrder) {
    json::Value v = parsed(R"({"z": [1, {"b": [], "a": {}}], "a": "x", "m": null})");
    ASSERT_TRUE(v.isObject());
    ASSERT_EQ(v.members().size(), 3u);
    EXPECT_EQ(v.members()[0].key, "z"); // insertion order, not sorted
    EXPECT_EQ(v.members()[1].key, "a");
    EXPECT_EQ(v.members()[2].key, "m");
    const json::Value* z = v.find("z");
    ASSERT_TRUE(z && z->isArray());
    ASSERT_EQ(z->array().size(), 2u);
    EXPECT_EQ(z->array()[0].number(), 1.0);
    const json::Value& inner = z->array()[1];
    EXPECT_TRUE(inner.find("b")->isArray() && inner.find("b")->array().empty());
    EXPECT_TRUE(inner.find("a")->isObject() && inner.find("a")->members().empty());
    EXPECT_TRUE(v.find("m")->isNull());
    EXPECT_EQ(v.find("missing"), nullptr);
    EXPECT_EQ(z->find("a"), nullptr); // not an object
}

TEST(Json, AcceptsAllJsonWhitespaceAndABom) {
    json::Value v = parsed(" \t\r\n{ \"a\" \n:\r\n [ 1 ,\t2 ] } \n\t");
    ASSERT_TRUE(v.isObject());
    EXPECT_EQ(v.find("a")->array().size(), 2u);
    EXPECT_EQ(parsed("\xEF\xBB\xBF[1]").array().size(), 1u);
}

TEST(Json, FindsKeysInLargeObjects) {
    std::string text = "{";
    for (int i = 0; i < 200; ++i) text += (i ? ",\"k" : "\"k") + std::to_string(i) + "\":" + std::to_string(i);
    json::Value v = parsed(text + "}");
    ASSERT_EQ(v.members().size(), 200u);
    EXPECT_EQ(v.find("k150")->number(), 150.0);
    // A duplicate late in a large object (where a hash set checks) is still caught, at the right column.
    std::string dup = text + ",\"k17\":0}";
    EXPECT_EQ(errorOf(dup), "line 1, column " + std::to_string(text.size() + 2) + ": duplicate key \"k17\"");
}

// Each malformed input gives one line naming the position of the problem.
TEST(Json, MalformedInputsGiveOneLineWithLineAndColumn) {
    struct Case {
        std::string text, message;
    };
    const Case cases[] = {
        {"", "line 1, column 1: unexpected end of input, expected a value"},
        {"   \n  ", "line 2, column 3: unexpected end of input, expected a value"},
        {"[1,2", "line 1, column 5: unexpected end of input in an array, expected ',' or ']'"},
        {"[1 2]", "line 1, column 4: expected ',' or ']' after an array element, found '2'"},
        {"[1,]", "line 1, column 4: trailing comma before ']'"},
        {"{\"a\":1,}", "line 1, column 8: trailing comma before '}'"},
        {"{\"a\":1 \"b\":2}", "line 1, column 8: expected ',' or '}' after an object member, found '\"'"},
        {"{\"a\" 1}", "line 1, column 6: expected ':' after the key, found '1'"},
        {"{a:1}", "line 1, column 2: expected a key in double quotes, found 'a'"},
        {"{\"a\":1,\"a\":2}", "line 1, column 8: duplicate key \"a\""},
        {"{\"a\":", "line 1, column 6: unexpected end of input, expected a value"},
        {"[01]", "line 1, column 2: leading zeros are not allowed in numbers"},
        {"[1.]", "line 1, column 4: expected a digit after '.', found ']'"},
        {"[.5]", "line 1, column 2: expected a value, found '.'"},
        {"[1e]", "line 1, column 4: expected a digit in the exponent, found ']'"},
        {"[1e+]", "line 1, column 5: expected a digit in the exponent, found ']'"},
        {"[-]", "line 1, column 3: expected a digit after '-', found ']'"},
        {"[+1]", "line 1, column 2: expected a value, found '+'"},
        {"[1e400]", "line 1, column 2: number out of range (a double reaches about 1.8e308)"},
        {"[-1e400]", "line 1, column 2: number out of range (a double reaches about 1.8e308)"},
        {"[NaN]", "line 1, column 2: expected a value, found 'N'"},
        {"[Infinity]", "line 1, column 2: expected a value, found 'I'"},
        {"[tru]", "line 1, column 5: invalid literal, expected 'true'"},
        {"[nul", "line 1, column 5: unexpected end of input in 'null'"},
        {"[True]", "line 1, column 2: expected a value, found 'T'"},
        {"['a']", "line 1, column 2: strings take double quotes in JSON"},
        {"[1, // two\n2]", "line 1, column 5: comments are not allowed in JSON"},
        {"\"abc", "line 1, column 1: unterminated string (it starts here)"},
        {"\"a\nb\"", "line 1, column 3: line break in a string (a missing '\"', or write it as \\n)"},
        {"\"a\tb\"", "line 1, column 3: control character U+0009 in a string (escape it)"},
        {"\"\\x\"", "line 1, column 2: invalid escape \\x"},
        {"\"\\u12G4\"", "line 1, column 6: expected 4 hex digits after \\u, found 'G'"},
        {"\"\\u12", "line 1, column 6: unexpected end of input in a \\u escape"},
        {"\"\\uD800\"", "line 1, column 2: high surrogate not followed by a \\u low surrogate"},
        {"\"\\uDC00\"", "line 1, column 2: lone low surrogate in a \\u escape"},
        {"\"\\uD800\\u0041\"", "line 1, column 8: high surrogate not followed by a low surrogate"},
        {"\"\xC3\"", "line 1, column 2: invalid UTF-8 in a string"},
        {"\"\xED\xA0\x80\"", "line 1, column 2: invalid UTF-8 in a string"},   // an encoded surrogate
        {"\"\xC0\xAF\"", "line 1, column 2: invalid UTF-8 in a string"},       // overlong '/'
        {"\"\xF4\x90\x80\x80\"", "line 1, column 2: invalid UTF-8 in a string"}, // above U+10FFFF
        {"[\x01]", "line 1, column 2: expected a value, found byte 0x01"},
        {"[1] x", "line 1, column 5: unexpected 'x' after the document"},
        {"[1]\n\n  ]", "line 3, column 3: unexpected ']' after the document"},
        {"{\n  \"a\": 1,\n  \"b\": tru\n}", "line 3, column 11: invalid literal, expected 'true'"},
        {"[1,\r\n2,\r\nx]", "line 3, column 1: expected a value, found 'x'"}, // CRLF is one line break
        {"[1,\r2,\rx]", "line 3, column 1: expected a value, found 'x'"},     // and so is a lone CR
        {"[\"\xC3\xA9\", x]", "line 1, column 7: expected a value, found 'x'"}, // columns count characters
        {"\t[x]", "line 1, column 3: expected a value, found 'x'"},            // a tab is one column
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(json::quote(c.text));
        const std::string message = errorOf(c.text);
        EXPECT_EQ(message, c.message);
        EXPECT_EQ(message.find('\n'), std::string::npos);
    }
}

TEST(Json, RejectsNestingBeyondTheLimit) {
    const int limit = json::kMaxDepth;
    EXPECT_TRUE(json::parse(std::string(limit, '[') + std::string(limit, ']')).ok());
    EXPECT_EQ(errorOf(std::string(limit + 1, '[') + std::string(limit + 1, ']')),
              "line 1, column 257: nesting deeper than 256 levels");
    // Far deeper than any stack could take by recursion: still the same error, no crash.
    EXPECT_EQ(errorOf(std::string(1000000, '[')), "line 1, column 257: nesting deeper than 256 levels");
    std::string objects;
    for (int i = 0; i <= limit; ++i) objects += "{\"a\":";
    EXPECT_EQ(errorOf(objects + "1"), "line 1, column " + std::to_string(5 * limit + 1) + ": nesting deeper than 256 levels");
}

TEST(Json, NeverCrashesOnTruncatedOrCorruptedInput) {
    const std::string sample = "\xEF\xBB\xBF{\n  \"name\": \"caf\xC3\xA9 \\u00e9\\uD83D\\uDE00\\n\\\"\",\r\n"
                               "  \"values\": [0, -0, 1.5e-3, -2E+8, 123, true, false, null],\n"
                               "  \"nested\": {\"a\": [[], {}], \"b\": {\"c\": [1, [2, [3]]]}}\n}";
    ASSERT_TRUE(json::parse(sample).ok());
    for (size_t n = 0; n < sample.size(); ++n) {
        Result<json::Value> r = json::parse(std::string_view(sample).substr(0, n));
        ASSERT_FALSE(r.ok()) << "prefix of " << n << " bytes parsed";
        EXPECT_EQ(r.error().message.rfind("line ", 0), 0u) << r.error().message;
        EXPECT_EQ(r.error().message.find('\n'), std::string::npos) << r.error().message;
    }
    // Every byte replaced in turn by characters that matter to the grammar: parse or fail, never crash.
    const char replacements[] = {'"', '\\', '{', '}', '[', ']', ',', ':', '0', '-', 'e', '.', 'u', '\n', '\0', '\x80',
                                 '\xC3', '\xED', '\xFF', 't'};
    for (size_t i = 0; i < sample.size(); ++i)
        for (char c : replacements) {
            std::string mutated = sample;
            mutated[i] = c;
            Result<json::Value> r = json::parse(mutated);
            if (!r.ok()) {
                EXPECT_EQ(r.error().message.find('\n'), std::string::npos) << r.error().message;
            }
        }
}

TEST(Json, QuoteEscapesWhatJsonRequires) {
    EXPECT_EQ(json::quote("plain"), "\"plain\"");
    EXPECT_EQ(json::quote("a\"b\\c/d"), "\"a\\\"b\\\\c/d\"");
    EXPECT_EQ(json::quote("\b\f\n\r\t\x01\x1f"), "\"\\b\\f\\n\\r\\t\\u0001\\u001F\"");
    EXPECT_EQ(json::quote(std::string("a\0b", 3)), "\"a\\u0000b\"");
    EXPECT_EQ(json::quote("caf\xC3\xA9 \xF0\x9F\x98\x80"), "\"caf\xC3\xA9 \xF0\x9F\x98\x80\""); // UTF-8 kept
    EXPECT_EQ(json::quote("a\xFF" "b\xC3"), "\"a\xEF\xBF\xBD" "b\xEF\xBF\xBD\"");                // invalid -> U+FFFD
    // Round trip through the parser for every byte value that is valid on its own.
    std::string all;
    for (int c = 0; c < 128; ++c) all += char(c);
    all += "\xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80";
    EXPECT_EQ(stringOf(json::quote(all)), all);
}

TEST(Json, BuildsValuesInCode) {
    EXPECT_TRUE(json::Value("text").isString()); // a string literal is not taken for a bool
    EXPECT_EQ(json::Value("text").string(), "text");
    json::Value object(std::vector<json::Member>{{"a", json::Value(1.0)}, {"b", json::Value(true)}});
    EXPECT_EQ(object.find("a")->number(), 1.0);
    EXPECT_TRUE(object.find("b")->boolean());
}

// The writer: commas and colons in place, nesting, line breaks only between elements, numbers with 9 significant
// digits and non-finite ones as null, and every string (quotes, backslashes, control characters, UTF-8, bytes that
// are not UTF-8) parsed back by the reader as the writer's quote() spells it.
TEST(JsonWriter, WritesWhatTheReaderReadsBack) {
    const std::string hostile = std::string("q\"uo\\te\t tab \xC3\xA9\xE2\x82\xAC\n") + std::string(1, '\0') + "end";
    json::Writer w;
    w.beginObject()
        .field("path", hostile)
        .field("n", 3)
        .field("big", uint64_t(1) << 60)
        .field("x", 0.1)
        .field("nan", std::nan(""))
        .field("inf", HUGE_VAL)
        .field("yes", true)
        .key("list")
        .beginArray()
        .value(1.5)
        .null()
        .beginObject()
        .endObject()
        .beginArray()
        .endArray()
        .endArray();
    w.newline().field("after", "line").endObject();
    EXPECT_EQ(w.text().substr(w.text().find("\"n\"")),
              "\"n\": 3, \"big\": 1152921504606846976, \"x\": 0.1, \"nan\": null, \"inf\": null, \"yes\": true, "
              "\"list\": [1.5, null, {}, []],\n \"after\": \"line\"}");
    Result<json::Value> v = json::parse(w.text());
    ASSERT_TRUE(v.ok()) << v.error().message << "\n" << w.text();
    EXPECT_EQ(v->find("path")->string(), hostile);
    EXPECT_EQ(v->find("x")->number(), 0.1);
    EXPECT_TRUE(v->find("nan")->isNull());
    EXPECT_EQ(v->find("list")->array().size(), 4u);
    json::Writer bad;
    bad.value(std::string("a\xFF" "b"));
    EXPECT_EQ(json::parse(bad.text())->string(), "a\xEF\xBF\xBD" "b") << "invalid UTF-8 becomes U+FFFD";
    json::Writer number;
    number.value(1.0f / 3.0f);
    EXPECT_EQ(std::stof(number.text()), 1.0f / 3.0f) << "9 digits give a float back exactly";
}
