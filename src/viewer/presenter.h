// src/viewer/presenter.h: the viewer's way to the window: the swapchain, one "acquired" semaphore per frame slot,
// the copy (or blit) of the session's frame into the acquired image, presentation (at once, or deferred by a
// frame on a CPU device), and the window screenshot (the presented image, HUD included, read back into a PNG).
//  - Per frame: fit() (rebuilds on a resize or a new mode), acquire(), then in the frame's command buffer
//    recordCopy() (and the HUD), recordWindowShot() when a shot is armed; submit waiting for wait(slot) and
//    signalling signal(index); present(); after the frame, writeWindowShot() when one was recorded.
//  - flush() presents a deferred image now: before the swapchain changes, while minimised, at shutdown.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>

#include <glm/glm.hpp>
#include <vulkan/vulkan.h>

#include "core/error.h"
#include "schedule/scheduler.h"
#include "viewer/swapchain.h"
#include "vk/context.h"
#include "vk/pipeline.h"
#include "vk/resources.h"

namespace vkprt {

class Presenter {
public:
    Presenter(vk::Context& ctx, std::unique_ptr<Swapchain> swapchain);
    ~Presenter() = default; // the caller flush()es and lets the device finish first
    Presenter(const Presenter&) = delete;
    Presenter& operator=(const Presenter&) = delete;

    const Swapchain& swapchain() const { return *swapchain_; }
    // On a CPU device (lavapipe) each frame is presented after the next one is submitted (presenter.cpp says why).
    bool defersPresent() const { return deferPresent_; }
    PresentMode mode() const { return mode_; }   // the one asked for
    void setMode(PresentMode mode);               // rebuilds at the next fit()
    // Rebuilds the swapchain when the window's framebuffer size differs, it was resized, a present failed or the
    // mode changed; true when it did (the HUD and the session then follow the new extent).
    bool fit(glm::uvec2 size, bool resized);
    // The next image for frame slot `slot`; nullopt: the swapchain is out of date (rebuilt at the next fit()).
    std::optional<uint32_t> acquire(uint32_t slot);
    VkSemaphoreSubmitInfo wait(uint32_t slot) const;     // the acquire, waited for by the copy
    VkSemaphoreSubmitInfo signal(uint32_t index) const;  // the frame's end, waited for by presentation
    // The session's colour (in `layout`) into image `index`: present layout, or TRANSFER_DST_OPTIMAL for the HUD.
    void recordCopy(VkCommandBuffer cmd, const vk::Image& color, VkImageLayout layout, uint32_t index,
                    bool leaveForOverlay) const;
    void present(uint32_t index);
    void flush();

    // A window screenshot of this frame: prepareWindowShot() before recording (false: this swapchain cannot be
    // read back, said on stderr), recordWindowShot() last in the frame, writeWindowShot() once the frame is done.
    bool prepareWindowShot();
    bool windowShotPending() const { return shot_ != nullptr; }
    void recordWindowShot(VkCommandBuffer cmd, uint32_t index) const;
    Status writeWindowShot(const std::string& path, GpuTicket frame); // `frame`: the ticket of the frame it read

private:
    using Semaphore = vk::Owned<VkSemaphore, vkDestroySemaphore>;
    vk::Context& ctx_;
    std::unique_ptr<Swapchain> swapchain_;
    std::array<Semaphore, Scheduler::kMaxFramesInFlight> acquired_;
    PresentMode mode_;
    bool deferPresent_ = false, recreate_ = false;
    std::optional<uint32_t> pending_;   // the deferred present
    std::unique_ptr<vk::Buffer> shot_;  // this frame's window screenshot, until written
    VkExtent2D shotExtent_{0, 0};
};

} // namespace vkprt
