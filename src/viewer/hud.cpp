// src/viewer/hud.cpp: Dear ImGui set-up and its draw over the swapchain image; the viewer's panel.
#include "viewer/hud.h"

#include <algorithm>

#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>

#include "core/check.h"
#include "viewer/swapchain.h"
#include "viewer/window.h"
#include "vk/resources.h"

namespace vkprt {

namespace {
void checkImGuiVk(VkResult r) {
    if (r != VK_SUCCESS) VK_CHECK(r);
}
} // namespace

Result<std::unique_ptr<Hud>> Hud::create(vk::Context& ctx, Window& window, const Swapchain& swapchain) {
    std::unique_ptr<Hud> hud(new Hud(ctx));
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr; // no imgui.ini in the working directory
    ImGui::StyleColorsDark();
    ImGui::GetStyle().Alpha = 0.92f;

    VkAttachmentDescription color{};
    color.format = swapchain.format();
    color.samples = VK_SAMPLE_COUNT_1_BIT;
    color.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD; // over the frame
    color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    color.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    color.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    color.initialLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    color.finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkSubpassDescription subpass{};
    subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    subpass.colorAttachmentCount = 1;
    subpass.pColorAttachments = &ref;
    // the copy into the image (made visible by record()'s barrier) -> the overlay's blending reads it
    VkSubpassDependency dep{};
    dep.srcSubpass = VK_SUBPASS_EXTERNAL;
    dep.dstSubpass = 0;
    dep.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    dep.dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    dep.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    dep.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    VkRenderPassCreateInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    rp.attachmentCount = 1;
    rp.pAttachments = &color;
    rp.subpassCount = 1;
    rp.pSubpasses = &subpass;
    rp.dependencyCount = 1;
    rp.pDependencies = &dep;
    VK_CHECK(vkCreateRenderPass(ctx.device(), &rp, nullptr, &hud->renderPass_));

    VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16}};
    VkDescriptorPoolCreateInfo pool{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pool.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
    pool.maxSets = 16;
    pool.poolSizeCount = 1;
    pool.pPoolSizes = sizes;
    VK_CHECK(vkCreateDescriptorPool(ctx.device(), &pool, nullptr, &hud->pool_));

    if (!ImGui_ImplGlfw_InitForVulkan(window.handle(), true)) return Error{"the HUD's GLFW backend did not start"};
    hud->glfwInit_ = true;
    ImGui_ImplVulkan_InitInfo info{};
    info.Instance = ctx.instance();
    info.PhysicalDevice = ctx.physicalDevice();
    info.Device = ctx.device();
    info.QueueFamily = ctx.queue(vk::Context::kGraphicsQueue).family;
    info.Queue = ctx.queue(vk::Context::kGraphicsQueue).handle;
    info.DescriptorPool = hud->pool_;
    info.MinImageCount = 2;
    info.ImageCount = std::max(swapchain.imageCount(), 2u);
    info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    info.CheckVkResultFn = checkImGuiVk;
    if (!ImGui_ImplVulkan_Init(&info, hud->renderPass_)) return Error{"the HUD's Vulkan backend did not start"};
    hud->vulkanInit_ = true;
    ctx.runOnce([&](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
    ImGui_ImplVulkan_DestroyFontUploadObjects();
    hud->createFramebuffers(swapchain);
    return hud;
}

Hud::~Hud() {
    vkDeviceWaitIdle(ctx_.device()); // shutdown: the last frames may still draw the overlay
    if (vulkanInit_) ImGui_ImplVulkan_Shutdown();
    if (glfwInit_) ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    destroyFramebuffers();
    if (pool_) vkDestroyDescriptorPool(ctx_.device(), pool_, nullptr);
    if (renderPass_) vkDestroyRenderPass(ctx_.device(), renderPass_, nullptr);
}

void Hud::createFramebuffers(const Swapchain& swapchain) {
    extent_ = swapchain.extent();
    for (uint32_t i = 0; i < swapchain.imageCount(); ++i) {
        VkImageView view = swapchain.view(i);
        VkFramebufferCreateInfo fb{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        fb.renderPass = renderPass_;
        fb.attachmentCount = 1;
        fb.pAttachments = &view;
        fb.width = extent_.width;
        fb.height = extent_.height;
        fb.layers = 1;
        VkFramebuffer f = VK_NULL_HANDLE;
        VK_CHECK(vkCreateFramebuffer(ctx_.device(), &fb, nullptr, &f));
        framebuffers_.push_back(f);
        images_.push_back(swapchain.image(i));
    }
}

void Hud::destroyFramebuffers() {
    for (VkFramebuffer f : framebuffers_) vkDestroyFramebuffer(ctx_.device(), f, nullptr);
    framebuffers_.clear();
    images_.clear();
}

void Hud::swapchainRecreated(const Swapchain& swapchain) {
    destroyFramebuffers();
    ImGui_ImplVulkan_SetMinImageCount(2);
    createFramebuffers(swapchain);
}

void Hud::newFrame() {
    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
}

void Hud::skipFrame() { ImGui::EndFrame(); }

bool Hud::wantsMouse() const { return ImGui::GetIO().WantCaptureMouse; }
bool Hud::wantsKeyboard() const { return ImGui::GetIO().WantCaptureKeyboard; }

void Hud::record(VkCommandBuffer cmd, uint32_t index) {
    ImGui::Render();
    PRT_ASSERT(index < framebuffers_.size(), "swapchain image index out of range");
    // the copy (or blit) wrote the image -> the overlay blends over it
    vk::imageBarrier(cmd, images_[index], VK_IMAGE_ASPECT_COLOR_BIT,
                     {VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                      VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                      VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT});
    VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    begin.renderPass = renderPass_;
    begin.framebuffer = framebuffers_[index];
    begin.renderArea = {{0, 0}, extent_};
    vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
    ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
    vkCmdEndRenderPass(cmd); // -> PRESENT_SRC_KHR
}

bool HudPanel::draw(const Frame& frame, Session& session, Controls& controls, ControlTarget& target,
                    PresentMode& mode) {
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    if (frame.collapsed) ImGui::SetNextWindowCollapsed(true, ImGuiCond_FirstUseEver);
    // Auto-sized, sections folded by default: on lavapipe every pixel the panel covers costs a blend.
    ImGui::Begin("vkprt", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
    figures(frame, session);
    const transfer::Settings ts = session.transferSettings();
    ImGui::Text("probe %s; %d bands (order %d), %u samples", controls.state().probeName.c_str(), ts.bands,
                ts.bands - 1, ts.samples);
    if (ImGui::CollapsingHeader("transfer")) transfer(session);
    bool modeChanged = false;
    if (ImGui::CollapsingHeader("lighting and display")) modeChanged = lighting(session, controls, target, mode);
    if (ImGui::CollapsingHeader("objects")) objects(session, controls, target);
    ImGui::Text("H: help");
    ImGui::End();
    bool& showHelp = controls.state().showHelp;
    if (showHelp) {
        ImGui::SetNextWindowPos(ImVec2(440, 8), ImGuiCond_FirstUseEver);
        ImGui::Begin("controls", &showHelp);
        ImGui::TextUnformatted(kViewerHelp);
        ImGui::End();
    }
    return modeChanged;
}

// The frame times of the finished frames (the device interval between frames, and their GPU time), the passes,
// the update's progress.
void HudPanel::figures(const Frame& frame, Session& session) {
    const std::vector<FrameRecord>& frames = *frame.frames;
    ImGui::Text("%s on %s", frame.sceneName.c_str(), frame.deviceName.c_str());
    const size_t n = std::min<size_t>(frames.size(), 240);
    std::vector<float> ms;
    for (size_t i = frames.size() - n; i < frames.size(); ++i) ms.push_back(float(frames[i].frameMs));
    const FrameRecord* last = frames.empty() ? nullptr : &frames.back();
    ImGui::Text("%.1f fps, frame %.2f ms, GPU %.2f ms (render %.2f, update %.2f)", frame.dt > 0 ? 1.0 / frame.dt : 0.0,
                last ? last->frameMs : 0.0, last ? last->graphicsMs + last->computeMs : 0.0,
                last ? last->graphicsMs : 0.0, last ? last->computeMs : 0.0);
    if (last && last->passMask) { // the render's passes (FramePass), device ms
        std::string passes;
        for (uint32_t p = 0; p < kFramePassCount; ++p)
            if (last->passMask & (1u << p)) {
                char text[48];
                std::snprintf(text, sizeof text, "%s%s %.2f", passes.empty() ? "" : ", ", framePassName(FramePass(p)),
                              last->passMs[p]);
                passes += text;
            }
        ImGui::Text("passes (ms): %s", passes.c_str());
    }
    if (frame.hostPresents)
        ImGui::Text("presenting on the host: %.2f ms a frame kept from the update", session.hostReserveMs());
    if (!ms.empty())
        ImGui::PlotLines("##frames", ms.data(), int(ms.size()), 0, "frame time (ms)", 0.0f, 50.0f, ImVec2(300, 40));
    if (session.currentUpdate() && last) updateFigures(frame, session, *last, n);
    else ImGui::Text("transfer up to date (%zu updates so far)", session.updates().size());
}

// While an update runs: its progress, its ray rate over the last `n` frames, its budget.
void HudPanel::updateFigures(const Frame& frame, Session& session, const FrameRecord& last, size_t n) {
    const std::vector<FrameRecord>& frames = *frame.frames;
    const auto& u = session.currentUpdate();
    double rays = 0, compute = 0;
    for (size_t i = frames.size() - n; i < frames.size(); ++i) {
        rays += double(frames[i].rays);
        compute += frames[i].computeMs;
    }
    const Session::ObjectProgress objects = session.updateObjectProgress();
    ImGui::Text(session.firstBakeRunning() ? "first bake: %u of %u objects, %u of %u vertices done, %.1f s so far"
                                           : "updating: %u of %u objects, %u of %u vertices done, %.1f s since the edit",
                objects.done, objects.queued, last.done, last.queued, frame.time - u->start);
    ImGui::ProgressBar(last.queued ? float(last.done) / float(last.queued) : 0.0f, ImVec2(300, 0));
    ImGui::Text("%.2f M rays/s of update time, %u edit(s)", compute > 0 ? rays / compute * 1e-3 : 0.0, u->edits);
    const Session::UpdateBudget& budget = session.updateBudget();
    ImGui::Text("update budget %.2f ms a frame%s", budget.ms,
                budget.minimum ? " (its minimum: rendering fills the frame)" : "");
}

// A change recomputes every vertex progressively (coarse first), the old shading shown meanwhile.
void HudPanel::transfer(Session& session) {
    const transfer::Settings ts = session.transferSettings();
    static const uint32_t kSamples[] = {64, 128, 256, 400, 1024, 2048, 4096};
    int current = 0;
    for (int i = 0; i < 7; ++i)
        if (kSamples[i] == ts.samples) current = i;
    const char* names[] = {"64", "128", "256", "400", "1024", "2048", "4096"};
    int chosen = current;
    if (ImGui::Combo("samples per vertex", &chosen, names, 7) && kSamples[chosen] != ts.samples) {
        transfer::Settings next = ts;
        next.samples = kSamples[chosen];
        session.setTransferSettings(next);
    }
    const char* bandNames[] = {"1", "2", "3", "4", "5", "6", "7", "8"};
    int band = ts.bands - 1;
    if (ImGui::Combo("SH bands", &band, bandNames, 8) && band + 1 != ts.bands) {
        transfer::Settings next = ts;
        next.bands = band + 1;
        session.setTransferSettings(next);
    }
}

bool HudPanel::lighting(Session& session, Controls& controls, ControlTarget& target, PresentMode& mode) {
    float ev = session.exposure();
    if (ImGui::SliderFloat("exposure (EV)", &ev, -8.0f, 8.0f)) session.setToneMap(ev, session.toneCurve());
    int curve = int(session.toneCurve());
    const char* curves[] = {"clamp", "Reinhard", "ACES"};
    if (ImGui::Combo("tone curve", &curve, curves, 3)) session.setToneMap(session.exposure(), uint32_t(curve));
    int display = int(session.displayMode());
    const char* displays[ScenePass::kDisplayModes];
    for (uint32_t m = 0; m < ScenePass::kDisplayModes; ++m)
        displays[m] = ScenePass::displayModeLabel(ScenePass::DisplayMode(m));
    if (ImGui::Combo("display", &display, displays, int(ScenePass::kDisplayModes)))
        session.setDisplayMode(ScenePass::DisplayMode(display));
    float ambient = session.ambient();
    if (ImGui::SliderFloat("ambient fill", &ambient, 0.0f, 2.0f)) session.setAmbient(std::max(ambient, 0.0f));
    const int bands = session.transferSettings().bands;
    int shown = session.shownBands() == 0 ? bands : session.shownBands();
    if (ImGui::SliderInt("SH bands shown", &shown, 1, bands)) session.setShownBands(shown >= bands ? 0 : shown);
    bool background = session.background();
    if (ImGui::Checkbox("background", &background)) session.setBackground(background);
    ImGui::SameLine();
    bool showUpdate = session.displayFlags() != 0;
    if (ImGui::Checkbox("show the update", &showUpdate))
        session.setDisplayFlags(showUpdate ? DISPLAY_FLAG_QUEUED | DISPLAY_FLAG_AFFECTED : 0u);
    ControlState& state = controls.state();
    SunLight& sun = state.sun;
    ImGui::Checkbox("turn the lighting", &state.spinLighting);
    ImGui::SameLine();
    if (ImGui::Checkbox("directional light", &sun.on)) {
        if (sun.on) state.sunChanged = true;
        else controls.showGivenProbe(target);
    }
    if (sun.on) {
        state.sunChanged |= ImGui::SliderAngle("azimuth", &sun.azimuth, -180.0f, 180.0f);
        state.sunChanged |= ImGui::SliderAngle("elevation", &sun.elevation, -90.0f, 90.0f);
        state.sunChanged |= ImGui::SliderFloat("angular radius (deg)", &sun.radiusDegrees, 0.27f, 45.0f, "%.2f",
                                               ImGuiSliderFlags_Logarithmic);
        state.sunChanged |= ImGui::SliderFloat("sky", &sun.sky, 0.0f, 1.0f);
    }
    int pm = int(mode);
    const char* modes[] = {"fifo (vsync)", "mailbox", "immediate"};
    if (ImGui::Combo("present", &pm, modes, 3) && pm != int(mode)) {
        mode = PresentMode(pm);
        return true;
    }
    return false;
}

// The objects (click one to select it), the selection's bend and wave, the undo history's counts.
void HudPanel::objects(Session& session, Controls& controls, ControlTarget& target) {
    ControlState& state = controls.state();
    std::optional<uint32_t>& selected = state.selected;
    for (uint32_t o = 0; o < session.scene().objects.size(); ++o) {
        bool isSel = selected && *selected == o;
        if (ImGui::Selectable(session.scene().objects[o].name.c_str(), isSel))
            selected = isSel ? std::nullopt : std::optional<uint32_t>(o);
    }
    if (selected) {
        const ObjectState now = target.objectState(*selected);
        float bend = now.deformation.kind == DeformKind::Bend ? now.deformation.amount : 0.0f;
        float wave = now.deformation.kind == DeformKind::Wave ? now.deformation.amount : 0.0f;
        bool changed = false;
        ObjectState next = now;
        if (ImGui::SliderFloat("bend", &bend, -1.0f, 1.0f)) {
            next.deformation = Deformation{DeformKind::Bend, bend, now.deformation.frequency};
            changed = true;
        }
        if (ImGui::IsItemActivated()) sliderStart_ = now;
        if (ImGui::IsItemDeactivatedAfterEdit())
            state.history.push({*selected, sliderStart_, target.objectState(*selected)});
        if (ImGui::SliderFloat("wave", &wave, -0.3f, 0.3f)) {
            next.deformation = Deformation{DeformKind::Wave, wave, now.deformation.frequency};
            changed = true;
        }
        if (ImGui::IsItemActivated()) sliderStart_ = now;
        if (ImGui::IsItemDeactivatedAfterEdit())
            state.history.push({*selected, sliderStart_, target.objectState(*selected)});
        if (changed) target.setObjectState(*selected, next);
    }
    ImGui::Text("undo %zu, redo %zu (ctrl+Z, ctrl+Y)", state.history.undoable(), state.history.redoable());
}

} // namespace vkprt
