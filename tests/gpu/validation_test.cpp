// tests/gpu/validation_test.cpp: the validation check itself: a deliberately invalid call must be counted, so
// that a zero count in every other test means something.
#include "gpu_fixture.h"

#include "core/check.h"
#include "vk/resources.h"

using namespace vkprt;
using vkprt::test::GpuTest;

TEST_F(GpuTest, InvalidUsageIsCaughtByTheValidationCheck) {
    ASSERT_TRUE(context().validationEnabled());
    context().setQuietValidation(true);
    ASSERT_EQ(context().validationMessageCount(), 0u);
    // VUID-VkBufferCreateInfo-usage-requiredbitmask: usage must not be 0.
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = 256;
    info.usage = 0;
    VkBuffer buffer = VK_NULL_HANDLE;
    VkResult r = vkCreateBuffer(context().device(), &info, nullptr, &buffer);
    if (r == VK_SUCCESS) vkDestroyBuffer(context().device(), buffer, nullptr);
    EXPECT_GE(context().validationMessageCount(), 1u);
    bool named = false;
    for (const std::string& m : context().validationMessages())
        named = named || m.find("VUID-VkBufferCreateInfo-usage") != std::string::npos;
    EXPECT_TRUE(named) << "the message names the rule that was broken";
    context().clearValidationMessages(); // expected: do not fail the fixture's zero-message check
    context().setQuietValidation(false);
}

TEST_F(GpuTest, ValidUsageReportsNothing) {
    vk::Buffer buffer(context(), 256, VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::MemoryKind::Readback, "valid");
    context().runOnce([&](VkCommandBuffer cmd) {
        vkCmdFillBuffer(cmd, buffer.handle(), 0, 256, 0x01020304u);
        // the fill writes the buffer -> the host reads it
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
    });
    buffer.invalidate();
    EXPECT_EQ(static_cast<const uint32_t*>(buffer.mapped())[63], 0x01020304u);
    EXPECT_EQ(context().validationMessageCount(), 0u);
}

TEST_F(GpuTest, TimelineTicketsPassInOrder) {
    vk::GpuTicket a = context().submit(0, VK_NULL_HANDLE);
    vk::GpuTicket b = context().submit(0, VK_NULL_HANDLE, std::span<const vk::GpuTicket>(&a, 1));
    EXPECT_EQ(b.value, a.value + 1);
    context().wait(b);
    EXPECT_TRUE(context().passed(a));
    EXPECT_TRUE(context().passed(b));
    EXPECT_FALSE(context().passed(vk::GpuTicket{0, b.value + 1}));
}
