// src/viewer/swapchain.h: the window's swapchain: creation and re-creation on resize, the present mode
// (FIFO, vsync, by default; MAILBOX or IMMEDIATE on request, falling back to FIFO, which every device has),
// one "rendered" semaphore per image for presentation.
//  - Images are used as blit destinations (TRANSFER_DST) and colour attachments (the overlay); an sRGB
//    format is preferred (B8G8R8A8_SRGB or R8G8B8A8_SRGB), else the first one offered.
//  - acquire() and present() report an out-of-date or suboptimal swapchain by returning false; the caller
//    recreates it with the window's current size.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "core/error.h"
#include "vk/context.h"

namespace vkprt {

enum class PresentMode { Fifo, Mailbox, Immediate };
Result<PresentMode> parsePresentMode(const std::string& word); // fifo, mailbox, immediate
const char* presentModeName(PresentMode mode);

class Swapchain {
public:
    // Takes ownership of `surface`. Fails when the device's graphics queue cannot present to it.
    static Result<std::unique_ptr<Swapchain>> create(vk::Context& ctx, VkSurfaceKHR surface, PresentMode mode,
                                                     VkExtent2D size);
    ~Swapchain();
    Swapchain(const Swapchain&) = delete;
    Swapchain& operator=(const Swapchain&) = delete;

    // Waits for the device to go idle (shutdown and resize only: the frame loop never does) and rebuilds
    // with `size` and `mode`.
    void recreate(VkExtent2D size, PresentMode mode);
    // The next image, `signal` signalled when it is free to write; false: recreate first.
    bool acquire(VkSemaphore signal, uint32_t& index);
    // Presents `index` once its rendered() semaphore is signalled; false: recreate before the next frame.
    bool present(uint32_t index);

    VkImage image(uint32_t i) const { return images_[i]; }
    VkImageView view(uint32_t i) const { return views_[i]; }
    VkSemaphore rendered(uint32_t i) const { return rendered_[i]; }
    uint32_t imageCount() const { return uint32_t(images_.size()); }
    VkFormat format() const { return format_; }
    VkExtent2D extent() const { return extent_; }
    PresentMode mode() const { return mode_; }              // the mode in use
    PresentMode requestedMode() const { return requested_; }
    bool canCopyOut() const { return canCopyOut_; } // images allow TRANSFER_SRC (window screenshots)

private:
    Swapchain(vk::Context& ctx, VkSurfaceKHR surface) : ctx_(ctx), surface_(surface) {}
    void build(VkExtent2D size);
    void destroyImages();
    vk::Context& ctx_;
    VkSurfaceKHR surface_ = VK_NULL_HANDLE;
    VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
    std::vector<VkImage> images_;
    std::vector<VkImageView> views_;
    std::vector<VkSemaphore> rendered_;
    VkFormat format_ = VK_FORMAT_UNDEFINED;
    VkColorSpaceKHR colorSpace_ = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
    VkExtent2D extent_{0, 0};
    PresentMode mode_ = PresentMode::Fifo, requested_ = PresentMode::Fifo;
    bool canCopyOut_ = false;
};

} // namespace vkprt
