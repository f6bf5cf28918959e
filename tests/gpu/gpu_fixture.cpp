// tests/gpu/gpu_fixture.cpp: the validated Context for GPU tests, and the test runner's main().
#include "gpu_fixture.h"

#include <cstdlib>
#include <string>

#include "core/check.h"

namespace vkprt::test {

std::unique_ptr<vk::Context> openTestContext(bool synchronizationValidation, std::string& whyNot) {
    vk::ContextOptions options;
    options.validate = true;
    options.synchronizationValidation = synchronizationValidation;
    if (const char* device = std::getenv("PRT_TEST_DEVICE")) options.deviceSelector = device;
    Result<std::unique_ptr<vk::Context>> ctx = vk::Context::create(options);
    if (!ctx) {
        whyNot = ctx.error().message;
        return nullptr;
    }
    return std::move(ctx.value());
}

bool gpuRequired() { return !skipAllowed(); }

void GpuTest::SetUp() {
    std::string whyNot;
    context_ = openTestContext(false, whyNot);
    if (!context_) PRT_CANNOT_RUN("no Vulkan device with validation: " << whyNot);
}

void GpuTest::TearDown() {
    if (!context_) return;
    vkDeviceWaitIdle(context_->device());
    EXPECT_EQ(context_->validationMessageCount(), 0u) << "validation messages were reported";
    for (const std::string& m : context_->validationMessages()) ADD_FAILURE() << "validation: " << m;
    context_.reset();
}

} // namespace vkprt::test

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    try {
        return RUN_ALL_TESTS();
    } catch (const std::exception& e) { // a VulkanError outside a test body
        std::fprintf(stderr, "vkprt_gpu_tests: %s\n", e.what());
        return 1;
    }
}
