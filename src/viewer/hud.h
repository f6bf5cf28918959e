// src/viewer/hud.h: the heads-up display's plumbing: Dear ImGui (Debian's libimgui-dev, 1.86) with its GLFW and
// Vulkan backends, drawn over the swapchain image after the frame is copied in. What the panels show is the
// viewer's business (viewer.cpp); this owns the context, the render pass, the framebuffers and the fonts.
#pragma once

#include <memory>
#include <vector>

#include <vulkan/vulkan.h>

#include "core/error.h"
#include "vk/context.h"

namespace vkprt {

class Swapchain;
class Window;

class Hud {
public:
    static Result<std::unique_ptr<Hud>> create(vk::Context& ctx, Window& window, const Swapchain& swapchain);
    ~Hud();
    Hud(const Hud&) = delete;
    Hud& operator=(const Hud&) = delete;

    void swapchainRecreated(const Swapchain& swapchain); // new framebuffers (the device is idle then)
    void newFrame();                                       // before building this frame's windows
    void skipFrame();                                      // a frame that is not drawn (minimised, out of date)
    bool wantsMouse() const;
    bool wantsKeyboard() const;
    // Ends the frame's windows and records them over swapchain image `index` (in TRANSFER_DST_OPTIMAL after the
    // copy), leaving it in PRESENT_SRC_KHR.
    void record(VkCommandBuffer cmd, uint32_t index);

private:
    explicit Hud(vk::Context& ctx) : ctx_(ctx) {}
    void createFramebuffers(const Swapchain& swapchain);
    void destroyFramebuffers();
    vk::Context& ctx_;
    VkRenderPass renderPass_ = VK_NULL_HANDLE;
    VkDescriptorPool pool_ = VK_NULL_HANDLE;
    std::vector<VkFramebuffer> framebuffers_;
    std::vector<VkImage> images_;
    VkExtent2D extent_{0, 0};
    bool glfwInit_ = false, vulkanInit_ = false;
};

} // namespace vkprt
