// tests/gpu/gpu_fixture.h: every GPU test runs on a Context with VK_LAYER_KHRONOS_validation on; any
// validation message fails the test. Without a usable device (or the layer) the tests fail and say why, unless
// PRT_ALLOW_SKIP=1 (tests/skip_rule.h), which makes them skip instead.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "skip_rule.h"
#include "vk/context.h"

namespace vkprt::test {

// A validated Context on the test device (PRT_TEST_DEVICE), with synchronisation validation too on request;
// null when there is none, with the reason in `whyNot`; a test then calls PRT_CANNOT_RUN. gpuRequired(): true
// unless PRT_ALLOW_SKIP=1 (a missing device fails the test).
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
