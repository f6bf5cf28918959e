// src/viewer/hud.cpp: Dear ImGui set-up and its draw over the swapchain image.
#include "viewer/hud.h"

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

} // namespace vkprt
