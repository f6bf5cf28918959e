// tests/cpu/cli_parse_test.cpp: options are declared once, bound to the fields they set: parsing writes the
// fields, the help shows the fields' values as the defaults, and bad arguments are named.
#include <gtest/gtest.h>

#include <set>

#include "app/commands.h"
#include "session/session.h"
#include "transfer/transfer.h"

using namespace vkprt;

namespace {
std::vector<std::string> v(std::initializer_list<const char*> a) { return {a.begin(), a.end()}; }

const app::CommandEntry& entry(const std::string& name) {
    for (const app::CommandEntry& c : app::commands())
        if (c.spec.name == name) return c;
    throw std::runtime_error("no command " + name);
}

enum class Colour { Red, Green };

// A command with one option of each kind, bound to these fields.
struct Fields {
    int count = 7;
    double scale = 0.25;
    uint64_t big = 0;
    std::string name = "plain";
    bool loud = false, quiet = true;
    Colour colour = Colour::Green;
    cli::OptionSet set;
    cli::Command command{"try", "FILE", 1, 1, "a test command", "A test command."};
    Fields() {
        set.group("numbers");
        set.number("--count", "N", "how many", count, 1, 100);
        set.number("--scale", "K", "how much", scale, -1.0, 1.0);
        set.number("--big", "N", "a 64-bit count", big, uint64_t(1), uint64_t(1) << 40).defaultText = "unlimited";
        set.group("words");
        set.text("--name", "NAME", "a name", name);
        set.flag("--loud", "shout", loud);
        set.flag("--no-quiet", "do not whisper", quiet, false);
        set.choice("--colour", "the colour", colour, {{"red", Colour::Red}, {"green", Colour::Green}});
    }
};
} // namespace

TEST(Cli, ParsingWritesTheBoundFields) {
    Fields f;
    auto args = v({"x.gltf", "--count", "64", "--scale=-0.5", "--big", "1099511627776", "--name", "n 1", "--loud",
                   "--no-quiet", "--colour", "red"});
    Result<cli::Parsed> r = cli::parse(f.command, f.set, args);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->positional, v({"x.gltf"}));
    EXPECT_FALSE(r->help);
    EXPECT_EQ(f.count, 64);
    EXPECT_DOUBLE_EQ(f.scale, -0.5);
    EXPECT_EQ(f.big, uint64_t(1) << 40);
    EXPECT_EQ(f.name, "n 1");
    EXPECT_TRUE(f.loud);
    EXPECT_FALSE(f.quiet);
    EXPECT_EQ(f.colour, Colour::Red);
}

TEST(Cli, FieldsNotGivenKeepTheirDefaultsAndALaterOptionWins) {
    Fields f;
    Result<cli::Parsed> r = cli::parse(f.command, f.set, v({"x", "--count", "3", "--count", "9"}));
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(f.count, 9);
    EXPECT_DOUBLE_EQ(f.scale, 0.25);
    EXPECT_EQ(f.name, "plain");
    EXPECT_FALSE(f.loud);
    EXPECT_TRUE(f.quiet);
    EXPECT_EQ(f.colour, Colour::Green);
}

TEST(Cli, TheHelpShowsEachFieldsValueAsItsDefault) {
    Fields f;
    const std::string help = cli::commandHelp(f.command, f.set);
    for (const char* line : {"--count N", "how many (default: 7)", "how much (default: 0.25)", "(default: unlimited)",
                             "a name (default: plain)", "--colour red|green", "the colour (default: green)",
                             "numbers options:", "words options:", "usage: vkprt try FILE"})
        EXPECT_NE(help.find(line), std::string::npos) << line << " not in:\n" << help;
    EXPECT_EQ(help.find("shout (default"), std::string::npos) << "a flag has no default";
    // A different field value declares a different default: the value is read when the option is declared.
    Fields g;
    g.count = 40;
    cli::OptionSet other;
    other.number("--count", "N", "how many", g.count, 1, 100);
    EXPECT_EQ(other.find("--count")->defaultText, "40");
}

TEST(Cli, BadArgumentsAreNamed) {
    struct Case {
        std::vector<std::string> args;
        const char* expect;
    };
    const std::vector<Case> cases = {
        {v({"a", "--bogus"}), "unknown option --bogus"},
        {v({"a", "--count"}), "--count needs a value (N)"},
        {v({}), "missing FILE"},
        {v({"a", "b"}), "unexpected argument 'b'"},
        {v({"a", "--loud=1"}), "--loud takes no value"},
        {v({"a", "--count", "12x"}), "--count: '12x' is not a whole number"},
        {v({"a", "--count", "0"}), "--count: 0 is out of range (1 to 100)"},
        {v({"a", "--scale", "2"}), "--scale: 2 is out of range (-1 to 1)"},
        {v({"a", "--scale", "nan"}), "--scale: 'nan' is not a number"},
        {v({"a", "--colour", "blue"}), "--colour: 'blue' is not one of red or green"},
    };
    for (const Case& c : cases) {
        Fields f;
        Result<cli::Parsed> r = cli::parse(f.command, f.set, c.args);
        ASSERT_FALSE(r.ok()) << c.expect;
        EXPECT_NE(r.error().message.find(c.expect), std::string::npos) << r.error().message;
        EXPECT_EQ(f.count, 7) << c.expect;
    }
    // --help beside bad values: help, and nothing is written.
    Fields f;
    Result<cli::Parsed> r = cli::parse(f.command, f.set, v({"--count", "12x", "--name", "x", "--help"}));
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_TRUE(r->help);
    EXPECT_EQ(f.name, "plain");
}

// An argument's control characters are '?' in the message, so that it stays one line (the fuzzer's first finding,
// tests/fuzz/regressions/cli/: an unexpected argument holding a carriage return).
TEST(Cli, ArgumentsWithControlCharactersGiveOneLineErrors) {
    const std::vector<std::vector<std::string>> lines = {
        {"a", "b\r-x"}, {"a", "--bo\ngus"}, {"a", "--count", "1\n2"}, {"a", "--colour", "re\td"}};
    for (const std::vector<std::string>& args : lines) {
        Fields f;
        Result<cli::Parsed> r = cli::parse(f.command, f.set, args);
        ASSERT_FALSE(r.ok());
        for (char c : r.error().message) EXPECT_GE(uint8_t(c), 0x20) << r.error().message;
    }
    Fields f;
    Result<cli::Parsed> r = cli::parse(f.command, f.set, v({"a", "b\r-x"}));
    EXPECT_NE(r.error().message.find("unexpected argument 'b?-x'"), std::string::npos) << r.error().message;
}

// The defaults the commands show are the engine's: transfer::Settings for bake and render, SessionOptions for
// bench and view; so the help cannot drift from what runs.
TEST(Cli, CommandDefaultsComeFromTheEnginesStructs) {
    auto defaultOf = [](const std::string& command, const std::string& option) {
        std::unique_ptr<app::Front> front = app::makeFront(entry(command));
        const cli::Option* o = front->options().find(option);
        return o ? o->defaultText : std::string("(no ") + option + ")";
    };
    const transfer::Settings bake;
    const SessionOptions session;
    for (const char* c : {"bake", "render"}) {
        EXPECT_EQ(defaultOf(c, "--samples"), std::to_string(bake.samples)) << c;
        EXPECT_EQ(defaultOf(c, "--bands"), std::to_string(bake.bands)) << c;
    }
    for (const char* c : {"bench", "view"}) {
        EXPECT_EQ(defaultOf(c, "--samples"), std::to_string(session.settings.samples)) << c;
        EXPECT_EQ(defaultOf(c, "--coarse"), std::to_string(session.coarseSamples)) << c;
        EXPECT_EQ(defaultOf(c, "--width"), std::to_string(session.width)) << c;
        EXPECT_EQ(defaultOf(c, "--tonemap"), "aces") << c; // SessionOptions::toneCurve
    }
    EXPECT_EQ(defaultOf("render", "--tonemap"), "clamp");
    EXPECT_EQ(defaultOf("render", "--window"), "hanning");
    EXPECT_EQ(defaultOf("sh", "--window"), "none");
    EXPECT_EQ(defaultOf("bench", "--frame-cap"), "60");
    EXPECT_EQ(defaultOf("view", "--frame-cap"), "0");
}

TEST(Cli, EveryCommandDeclaresEachOptionOnceAndTakesTheDeviceGroup) {
    for (const app::CommandEntry& c : app::commands()) {
        std::unique_ptr<app::Front> front = app::makeFront(c);
        std::set<std::string> names;
        for (const cli::Group& g : front->options().groups())
            for (const cli::Option& o : g.options) {
                EXPECT_TRUE(names.insert(o.name).second) << c.spec.name << " declares " << o.name << " twice";
                EXPECT_FALSE(o.help.empty()) << c.spec.name << " " << o.name;
                EXPECT_TRUE(o.set) << c.spec.name << " " << o.name;
            }
        for (const char* common : {"--device", "--validate", "--verbose", "--help"})
            EXPECT_TRUE(names.count(common)) << c.spec.name << " lacks " << common;
        const std::string help = cli::commandHelp(c.spec, front->options());
        for (const std::string& n : names) EXPECT_NE(help.find(n), std::string::npos) << c.spec.name << " " << n;
        EXPECT_NE(app::mainHelp().find(c.spec.name), std::string::npos);
    }
}

TEST(Cli, RenderRefusesBadArgumentsWithTheirNames) {
    const std::vector<std::pair<std::vector<std::string>, const char*>> cases = {
        {v({"a.gltf", "--bogus"}), "unknown option --bogus"},
        {v({"a.gltf", "--width"}), "--width needs a value"},
        {v({}), "missing SCENE"},
        {v({"a.gltf", "b.gltf"}), "unexpected argument 'b.gltf'"},
        {v({"a.gltf", "--no-background=1"}), "takes no value"},
        {v({"a.gltf", "--width", "0"}), "--width: 0 is out of range"},
        {v({"a.gltf", "--display", "sepia"}), "--display: 'sepia' is not one of"},
        {v({"a.gltf", "--samples", "0"}), "--samples: 0 is out of range"},
    };
    for (const auto& [args, expect] : cases) {
        std::unique_ptr<app::Front> front = app::makeFront(entry("render"));
        Result<cli::Parsed> r = cli::parse(entry("render").spec, front->options(), args);
        ASSERT_FALSE(r.ok()) << expect;
        EXPECT_NE(r.error().message.find(expect), std::string::npos) << r.error().message;
    }
}
