// tests/cpu/spirv_test.cpp: the SPIR-V layout check that loadSpirv applies before a module reaches the driver:
// a well-formed module passes; a short file, a wrong magic number or version, an instruction of 0 words, a
// truncated last instruction and a module without an entry point are each named.
#include <gtest/gtest.h>

#include <vector>

#include "vk/pipeline.h"

using namespace vkprt;

namespace {
// A minimal well-formed module's words: the header, OpCapability Shader, OpMemoryModel Logical GLSL450,
// OpEntryPoint GLCompute %1 "main".
std::vector<uint32_t> minimalModule() {
    const uint32_t main = 'm' | 'a' << 8 | 'i' << 16 | 'n' << 24;
    return {0x07230203u, 0x00010500u, 0u, 2u, 0u,       // header: magic, version 1.5, generator, bound, schema
            2u << 16 | 17u, 1u,                          // OpCapability Shader
            3u << 16 | 14u, 0u, 1u,                      // OpMemoryModel Logical GLSL450
            5u << 16 | 15u, 5u, 1u, main, 0u};           // OpEntryPoint GLCompute %1 "main"
}
} // namespace

TEST(Spirv, AWellFormedModulePasses) { EXPECT_EQ(vk::spirvLayoutProblem(minimalModule()), ""); }

TEST(Spirv, EachBreakOfTheLayoutIsNamed) {
    std::vector<uint32_t> m = minimalModule();
    EXPECT_NE(vk::spirvLayoutProblem(std::vector<uint32_t>(m.begin(), m.begin() + 4)).find("five-word header"),
              std::string::npos);
    std::vector<uint32_t> magic = m;
    magic[0] = 0x03022307u; // the other byte order
    EXPECT_NE(vk::spirvLayoutProblem(magic).find("bad magic"), std::string::npos);
    std::vector<uint32_t> version = m;
    version[1] = 0x00020000u;
    EXPECT_NE(vk::spirvLayoutProblem(version).find("version"), std::string::npos);
    std::vector<uint32_t> bound = m;
    bound[3] = 0;
    EXPECT_NE(vk::spirvLayoutProblem(bound).find("id bound"), std::string::npos);
    std::vector<uint32_t> zero = m;
    zero[5] = 17u; // a word count of 0
    EXPECT_NE(vk::spirvLayoutProblem(zero).find("0 words at word 5"), std::string::npos);
    std::vector<uint32_t> truncated(m.begin(), m.end() - 1);
    EXPECT_NE(vk::spirvLayoutProblem(truncated).find("at word 10 runs past the end"), std::string::npos);
    std::vector<uint32_t> noEntry(m.begin(), m.begin() + 10);
    EXPECT_NE(vk::spirvLayoutProblem(noEntry).find("no entry point"), std::string::npos);
}
