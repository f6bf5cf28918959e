// src/viewer/swapchain.cpp: swapchain set-up and the acquire/present calls.
#include "viewer/swapchain.h"

#include <algorithm>

#include "core/check.h"

namespace vkprt {

Result<PresentMode> parsePresentMode(const std::string& word) {
    if (word == "fifo") return PresentMode::Fifo;
    if (word == "mailbox") return PresentMode::Mailbox;
    if (word == "immediate") return PresentMode::Immediate;
    return Error{"expected fifo, mailbox or immediate, got \"" + word + "\""};
}

const char* presentModeName(PresentMode mode) {
    switch (mode) {
    case PresentMode::Fifo: return "fifo";
    case PresentMode::Mailbox: return "mailbox";
    case PresentMode::Immediate: return "immediate";
    }
    return "?";
}

namespace {
VkPresentModeKHR vkMode(PresentMode m) {
    switch (m) {
    case PresentMode::Mailbox: return VK_PRESENT_MODE_MAILBOX_KHR;
    case PresentMode::Immediate: return VK_PRESENT_MODE_IMMEDIATE_KHR;
    default: return VK_PRESENT_MODE_FIFO_KHR;
    }
}
} // namespace

Result<std::unique_ptr<Swapchain>> Swapchain::create(vk::Context& ctx, VkSurfaceKHR surface, PresentMode mode,
                                                     VkExtent2D size) {
    VkBool32 supported = VK_FALSE;
    VK_CHECK(vkGetPhysicalDeviceSurfaceSupportKHR(ctx.physicalDevice(), ctx.queue(vk::Context::kGraphicsQueue).family,
                                                  surface, &supported));
    if (!supported) {
        vkDestroySurfaceKHR(ctx.instance(), surface, nullptr);
        return Error{ctx.deviceInfo().name + ": its graphics queue cannot present to this window"};
    }
    std::unique_ptr<Swapchain> s(new Swapchain(ctx, surface));
    s->requested_ = mode;
    s->build(size);
    return s;
}

Swapchain::~Swapchain() {
    vkDeviceWaitIdle(ctx_.device()); // shutdown: presentation may still read the images
    destroyImages();
    if (swapchain_) vkDestroySwapchainKHR(ctx_.device(), swapchain_, nullptr);
    vkDestroySurfaceKHR(ctx_.instance(), surface_, nullptr);
}

void Swapchain::destroyImages() {
    for (VkImageView v : views_) vkDestroyImageView(ctx_.device(), v, nullptr);
    for (VkSemaphore s : rendered_) vkDestroySemaphore(ctx_.device(), s, nullptr);
    views_.clear();
    rendered_.clear();
    images_.clear();
}

void Swapchain::recreate(VkExtent2D size, PresentMode mode) {
    vkDeviceWaitIdle(ctx_.device()); // a resize, not a frame: nothing else may use the old images
    requested_ = mode;
    build(size);
}

void Swapchain::build(VkExtent2D size) {
    VkPhysicalDevice pd = ctx_.physicalDevice();
    VkSurfaceCapabilitiesKHR caps;
    VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(pd, surface_, &caps));
    uint32_t n = 0;
    VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(pd, surface_, &n, nullptr));
    std::vector<VkSurfaceFormatKHR> formats(n);
    VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(pd, surface_, &n, formats.data()));
    PRT_ASSERT(!formats.empty(), "a surface offers a format");
    VkSurfaceFormatKHR chosen = formats[0];
    for (const VkSurfaceFormatKHR& f : formats)
        if ((f.format == VK_FORMAT_B8G8R8A8_SRGB || f.format == VK_FORMAT_R8G8B8A8_SRGB) &&
            f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) {
            chosen = f;
            break;
        }
    VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(pd, surface_, &n, nullptr));
    std::vector<VkPresentModeKHR> modes(n);
    VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(pd, surface_, &n, modes.data()));
    mode_ = std::find(modes.begin(), modes.end(), vkMode(requested_)) != modes.end() ? requested_ : PresentMode::Fifo;

    VkExtent2D extent = caps.currentExtent;
    if (extent.width == 0xFFFFFFFFu) { // the surface takes the swapchain's size
        extent.width = std::clamp(size.width, caps.minImageExtent.width, caps.maxImageExtent.width);
        extent.height = std::clamp(size.height, caps.minImageExtent.height, caps.maxImageExtent.height);
    }
    uint32_t count = std::max(caps.minImageCount + 1, 3u);
    if (caps.maxImageCount) count = std::min(count, caps.maxImageCount);

    VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    info.surface = surface_;
    info.minImageCount = count;
    info.imageFormat = chosen.format;
    info.imageColorSpace = chosen.colorSpace;
    info.imageExtent = extent;
    info.imageArrayLayers = 1;
    info.imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT |
                      (caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT); // window screenshots
    canCopyOut_ = (caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT) != 0;
    info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.preTransform = caps.currentTransform;
    info.compositeAlpha = (caps.supportedCompositeAlpha & VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR)
                              ? VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR
                              : VkCompositeAlphaFlagBitsKHR(caps.supportedCompositeAlpha & -caps.supportedCompositeAlpha);
    info.presentMode = vkMode(mode_);
    info.clipped = VK_TRUE;
    info.oldSwapchain = swapchain_;
    VkSwapchainKHR next = VK_NULL_HANDLE;
    VK_CHECK(vkCreateSwapchainKHR(ctx_.device(), &info, nullptr, &next));
    destroyImages();
    if (swapchain_) vkDestroySwapchainKHR(ctx_.device(), swapchain_, nullptr);
    swapchain_ = next;
    format_ = chosen.format;
    colorSpace_ = chosen.colorSpace;
    extent_ = extent;

    VK_CHECK(vkGetSwapchainImagesKHR(ctx_.device(), swapchain_, &n, nullptr));
    images_.resize(n);
    VK_CHECK(vkGetSwapchainImagesKHR(ctx_.device(), swapchain_, &n, images_.data()));
    for (VkImage image : images_) {
        VkImageViewCreateInfo v{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        v.image = image;
        v.viewType = VK_IMAGE_VIEW_TYPE_2D;
        v.format = format_;
        v.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        VkImageView view = VK_NULL_HANDLE;
        VK_CHECK(vkCreateImageView(ctx_.device(), &v, nullptr, &view));
        views_.push_back(view);
        VkSemaphoreCreateInfo s{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        VkSemaphore sem = VK_NULL_HANDLE;
        VK_CHECK(vkCreateSemaphore(ctx_.device(), &s, nullptr, &sem));
        rendered_.push_back(sem);
    }
}

bool Swapchain::acquire(VkSemaphore signal, uint32_t& index) {
    VkResult r = vkAcquireNextImageKHR(ctx_.device(), swapchain_, UINT64_MAX, signal, VK_NULL_HANDLE, &index);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) return false;
    if (r != VK_SUBOPTIMAL_KHR) VK_CHECK(r);
    return true; // suboptimal: still usable this frame
}

bool Swapchain::present(uint32_t index) {
    VkPresentInfoKHR p{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    p.waitSemaphoreCount = 1;
    p.pWaitSemaphores = &rendered_[index];
    p.swapchainCount = 1;
    p.pSwapchains = &swapchain_;
    p.pImageIndices = &index;
    VkResult r = vkQueuePresentKHR(ctx_.queue(vk::Context::kGraphicsQueue).handle, &p);
    if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) return false;
    VK_CHECK(r);
    return true;
}

} // namespace vkprt
