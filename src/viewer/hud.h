// src/viewer/hud.h: the heads-up display: Dear ImGui (Debian's libimgui-dev, 1.86) with its GLFW and Vulkan
// backends, drawn over the swapchain image after the frame is copied in. Hud owns the context, the render pass,
// the framebuffers and the fonts; HudPanel builds the viewer's windows (its panel and the controls' help) each
// frame, between Hud::newFrame() and Hud::record().
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "core/error.h"
#include "session/session.h"
#include "viewer/controls.h"
#include "viewer/swapchain.h"
#include "vk/context.h"

namespace vkprt {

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

// The viewer's panel: the frame and update figures, the transfer, lighting and display settings, the present
// mode, the objects (selection, bend and wave, undo counts); and the controls window while H has it open.
// Settings go to the session, object edits through the controls' target (one undoable edit per slider drag).
class HudPanel {
public:
    struct Frame {
        std::string sceneName, deviceName;
        const std::vector<FrameRecord>* frames = nullptr; // the finished frames, oldest first
        double dt = 0.0, time = 0.0;  // seconds since the last frame; session time
        bool hostPresents = false;    // presenting is the host's work (the viewer's deferred present)
        bool collapsed = false;       // the panel starts folded
    };
    // Returns true when the panel chose another present mode (then in `mode`).
    bool draw(const Frame& frame, Session& session, Controls& controls, ControlTarget& target, PresentMode& mode);

private:
    void figures(const Frame& frame, Session& session);
    void updateFigures(const Frame& frame, Session& session, const FrameRecord& last, size_t n);
    void transfer(Session& session);
    bool lighting(Session& session, Controls& controls, ControlTarget& target, PresentMode& mode);
    void objects(Session& session, Controls& controls, ControlTarget& target);
    ObjectState sliderStart_; // the object's state when a bend or wave slider was grabbed
};

} // namespace vkprt
