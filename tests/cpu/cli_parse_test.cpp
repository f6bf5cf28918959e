// tests/cpu/cli_parse_test.cpp: the option parser and the help text come from one declaration per command.
#include <gtest/gtest.h>

#include "app/commands.h"

using namespace vkprt;

namespace {
const cli::Command& renderCommand() {
    for (const app::CommandEntry& c : app::commands())
        if (c.spec.name == "render") return c.spec;
    throw std::runtime_error("no render command");
}
std::vector<std::string> v(std::initializer_list<const char*> a) { return {a.begin(), a.end()}; }
} // namespace

TEST(Cli, ParsesOptionsFlagsAndPositionals) {
    auto args = v({"scene.gltf", "--width", "64", "--height=32", "--no-background", "--exposure", "-1.5"});
    Result<cli::Args> r = cli::parse(renderCommand(), args);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->positional, v({"scene.gltf"}));
    EXPECT_EQ(r->getInt("--width", 0, 1, 100).value(), 64);
    EXPECT_EQ(r->getInt("--height", 0, 1, 100).value(), 32);
    EXPECT_DOUBLE_EQ(r->getFloat("--exposure", 0, -10, 10).value(), -1.5);
    EXPECT_TRUE(r->has("--no-background"));
    EXPECT_FALSE(r->has("--probe"));
}

TEST(Cli, RejectsBadArgumentsWithTheirNames) {
    struct Case { std::vector<std::string> args; const char* expect; };
    std::vector<Case> cases = {
        {v({"a.gltf", "--bogus"}), "unknown option --bogus"},
        {v({"a.gltf", "--width"}), "--width needs a value"},
        {v({}), "missing SCENE"},
        {v({"a.gltf", "b.gltf"}), "unexpected argument 'b.gltf'"},
        {v({"a.gltf", "--no-background=1"}), "takes no value"},
    };
    for (const Case& c : cases) {
        Result<cli::Args> r = cli::parse(renderCommand(), c.args);
        ASSERT_FALSE(r.ok()) << c.expect;
        EXPECT_NE(r.error().message.find(c.expect), std::string::npos) << r.error().message;
    }
    Result<cli::Args> r = cli::parse(renderCommand(), v({"a.gltf", "--width", "12x"}));
    ASSERT_TRUE(r.ok());
    EXPECT_FALSE(r->getInt("--width", 0, 1, 100).ok());
    r = cli::parse(renderCommand(), v({"a.gltf", "--width", "0"}));
    EXPECT_NE(r->getInt("--width", 0, 1, 100).error().message.find("out of range"), std::string::npos);
}

TEST(Cli, HelpDescribesEveryOption) {
    for (const app::CommandEntry& c : app::commands()) {
        std::string help = cli::commandHelp(c.spec);
        for (const cli::Option& o : c.spec.options) EXPECT_NE(help.find(o.name), std::string::npos) << o.name;
        for (const cli::Option& o : cli::commonOptions()) EXPECT_NE(help.find(o.name), std::string::npos) << o.name;
        EXPECT_NE(app::mainHelp().find(c.spec.name), std::string::npos);
    }
}
