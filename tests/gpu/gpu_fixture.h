// tests/gpu/gpu_fixture.h: every GPU test runs on a Context with VK_LAYER_KHRONOS_validation on; any
// validation message fails the test. Without a usable device the tests skip and say why, unless
// PRT_REQUIRE_GPU=1 (set by `make test`), which makes them fail instead.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "vk/context.h"

namespace vkprt::test {

// A validated Context on the test device (PRT_TEST_DEVICE), with synchronisation validation too on request;
// null when there is none, with the reason in `whyNot`. gpuRequired(): PRT_REQUIRE_GPU=1 (a missing device then
// fails the test instead of skipping it).
std::unique_ptr<vk::Context> openTestContext(bool synchronizationValidation, std::string& whyNot);
bool gpuRequired();

class GpuTest : public ::testing::Test {
protected:
    void SetUp() override;
    void TearDown() override;
    vk::Context& context() { return *context_; }

private:
    std::unique_ptr<vk::Context> context_;
};

} // namespace vkprt::test
