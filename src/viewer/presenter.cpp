// src/viewer/presenter.cpp: acquire, copy or blit, present (at once or deferred), the window screenshot.
#include "viewer/presenter.h"

#include <cstdio>
#include <vector>

#include "core/check.h"
#include "image/image_io.h"

namespace vkprt {

namespace {
// The presented image (in PRESENT_SRC_KHR) into `buffer`, tightly packed, and back: the overlay's (or the
// blit's) writes -> the copy -> presentation.
void recordWindowCopy(VkCommandBuffer cmd, VkImage image, VkExtent2D extent, const vk::Buffer& buffer) {
    vk::recordColorReadback(cmd, image, extent, buffer,
                            {VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
                             VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                             VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT},
                            {VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_2_NONE, 0});
}
} // namespace

Presenter::Presenter(vk::Context& ctx, std::unique_ptr<Swapchain> swapchain)
    : ctx_(ctx), swapchain_(std::move(swapchain)), mode_(swapchain_->requestedMode()) {
    for (Semaphore& s : acquired_) {
        VkSemaphoreCreateInfo info{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        VkSemaphore handle = VK_NULL_HANDLE;
        VK_CHECK(vkCreateSemaphore(ctx.device(), &info, nullptr, &handle));
        s = Semaphore(ctx.device(), handle);
    }
    // On a CPU device (lavapipe) vkQueuePresentKHR does the presentation's work itself: it waits until the
    // frame is rendered and copies it to the window (XPutImage). Presenting frame k right after submitting it
    // would leave the device idle while that happens and while frame k+1 is prepared, so there each frame is
    // presented after the next one is submitted: the device renders k+1 while the host shows k. A GPU
    // presents asynchronously, so there every frame is presented at once (no added latency). Needs a second
    // image to acquire while one waits (the swapchain asks for minImageCount + 1).
    deferPresent_ = ctx.deviceInfo().type == VK_PHYSICAL_DEVICE_TYPE_CPU;
}

void Presenter::setMode(PresentMode mode) {
    mode_ = mode;
    recreate_ = true;
}

bool Presenter::fit(glm::uvec2 size, bool resized) {
    const VkExtent2D extent = swapchain_->extent();
    if (!resized && !recreate_ && size.x == extent.width && size.y == extent.height) return false;
    flush();
    swapchain_->recreate({size.x, size.y}, mode_);
    recreate_ = false;
    return true;
}

std::optional<uint32_t> Presenter::acquire(uint32_t slot) {
    uint32_t index = 0;
    if (swapchain_->acquire(acquired_[slot].handle(), index)) return index;
    recreate_ = true;
    return std::nullopt;
}

VkSemaphoreSubmitInfo Presenter::wait(uint32_t slot) const {
    VkSemaphoreSubmitInfo wait{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
    wait.semaphore = acquired_[slot].handle();
    wait.stageMask = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT; // the copy or blit into the image
    return wait;
}

VkSemaphoreSubmitInfo Presenter::signal(uint32_t index) const {
    VkSemaphoreSubmitInfo signal{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
    signal.semaphore = swapchain_->rendered(index);
    signal.stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
    return signal;
}

// One swapchain image made from the session's frame: colour (in `layout`) -> a copy (same format and size: the
// session renders in the swapchain's format) or a blit -> present layout (or left in TRANSFER_DST_OPTIMAL for the
// overlay).
void Presenter::recordCopy(VkCommandBuffer cmd, const vk::Image& color, VkImageLayout layout, uint32_t index,
                           bool leaveForOverlay) const {
    const VkImage target = swapchain_->image(index);
    const VkExtent2D extent = swapchain_->extent();
    const bool copy = color.desc().format == swapchain_->format() && color.desc().width == extent.width &&
                      color.desc().height == extent.height;
    const VkPipelineStageFlags2 stage = copy ? VK_PIPELINE_STAGE_2_COPY_BIT : VK_PIPELINE_STAGE_2_BLIT_BIT;
    // the frame's colour writes (or the capture copy) -> the copy or blit reads them
    vk::imageBarrier(cmd, color, {layout, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                  VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_2_COPY_BIT,
                                  VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, stage, VK_ACCESS_2_TRANSFER_READ_BIT});
    // the acquire (the semaphore waited for at the transfer stages) -> the copy or blit overwrites the image
    vk::imageBarrier(cmd, target, VK_IMAGE_ASPECT_COLOR_BIT,
                     {VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                      0, stage, VK_ACCESS_2_TRANSFER_WRITE_BIT});
    if (copy) { // on lavapipe a plain copy, where the blit converts every pixel to float and back
        VkImageCopy region{};
        region.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.extent = {extent.width, extent.height, 1};
        vkCmdCopyImage(cmd, color.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target,
                       VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    } else {
        VkImageBlit blit{};
        blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        blit.srcOffsets[1] = {int32_t(color.desc().width), int32_t(color.desc().height), 1};
        blit.dstOffsets[1] = {int32_t(extent.width), int32_t(extent.height), 1};
        vkCmdBlitImage(cmd, color.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target,
                       VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_NEAREST);
    }
    if (leaveForOverlay) return; // the HUD takes it from TRANSFER_DST_OPTIMAL to PRESENT_SRC_KHR
    // the copy or blit writes -> presentation (ordered by the rendered semaphore)
    vk::imageBarrier(cmd, target, VK_IMAGE_ASPECT_COLOR_BIT,
                     {VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, stage,
                      VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_NONE, 0});
}

void Presenter::present(uint32_t index) {
    if (deferPresent_) {
        flush(); // the previous frame, now that this one is queued behind it
        pending_ = index;
    } else if (!swapchain_->present(index)) {
        recreate_ = true;
    }
}

void Presenter::flush() {
    if (pending_ && !swapchain_->present(*pending_)) recreate_ = true;
    pending_.reset();
}

bool Presenter::prepareWindowShot() {
    if (!swapchain_->canCopyOut()) {
        std::fprintf(stderr, "vkprt: this swapchain cannot be read back: no window screenshot\n");
        return false;
    }
    shotExtent_ = swapchain_->extent();
    shot_ = std::make_unique<vk::Buffer>(ctx_, VkDeviceSize(shotExtent_.width) * shotExtent_.height * 4,
                                         VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::MemoryKind::Readback,
                                         "window screenshot");
    return true;
}

void Presenter::recordWindowShot(VkCommandBuffer cmd, uint32_t index) const {
    if (shot_) recordWindowCopy(cmd, swapchain_->image(index), shotExtent_, *shot_);
}

// Waits for the frame (a key press or the end of a run, not the frame loop), then writes opaque RGBA.
Status Presenter::writeWindowShot(const std::string& path, GpuTicket frame) {
    const std::unique_ptr<vk::Buffer> shot = std::move(shot_);
    ctx_.wait(frame);
    shot->invalidate();
    std::vector<uint8_t> rgba(static_cast<const uint8_t*>(shot->mapped()),
                              static_cast<const uint8_t*>(shot->mapped()) + shot->size());
    const VkFormat format = swapchain_->format();
    const bool bgra = format == VK_FORMAT_B8G8R8A8_SRGB || format == VK_FORMAT_B8G8R8A8_UNORM;
    for (size_t i = 0; i < rgba.size(); i += 4) {
        if (bgra) std::swap(rgba[i], rgba[i + 2]);
        rgba[i + 3] = 255;
    }
    return writePng(path, shotExtent_.width, shotExtent_.height, rgba.data());
}

} // namespace vkprt
