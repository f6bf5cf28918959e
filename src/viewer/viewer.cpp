// src/viewer/viewer.cpp: the viewer's frame loop, input handling and presentation, and the event lines it prints
// for whoever drives it (tests/cli/viewer_test.sh waits for them instead of the clock).
#include "viewer/viewer.h"

#include <sys/stat.h>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include <glm/gtc/matrix_transform.hpp>

#include "core/check.h"
#include "core/exit_status.h"
#include "core/file_io.h"
#include "core/log.h"
#include "core/paths.h"
#include "image/image_io.h"
#include "math/sh.h"
#include "session/bench.h"
#include <imgui.h>

#include "viewer/hud.h"
#include "viewer/interaction.h"
#include "viewer/swapchain.h"
#include "viewer/window.h"

namespace vkprt {

namespace {
using Clock = std::chrono::steady_clock;
using paths::kDefaultProbe;
using paths::resolveDataPath;

const char* kHelp =
    "vkprt view controls:\n"
    "  left drag            orbit the camera about its target\n"
    "  shift+left / middle  pan\n"
    "  right drag, wheel    zoom\n"
    "  W A S D, Q E         fly (forward, left, back, right, down, up)\n"
    "  F, C                 frame the whole scene, the selected object\n"
    "  click                select an object (click empty space: none)\n"
    "  left drag on the selection   move it on the ground plane (hold X or Z: along that axis, Y: vertically)\n"
    "  [ ]                  turn the selection about the vertical (15 degrees)\n"
    "  , .                  scale the selection down / up (10%)\n"
    "  B, shift+B           bend the selection more / less; N, shift+N: wave\n"
    "  ctrl+Z, ctrl+Y       undo, redo an edit (ctrl+shift+Z redoes too)\n"
    "  ctrl+left drag       turn the lighting about the vertical\n"
    "  R                    turn the lighting continuously (on / off)\n"
    "  L                    directional light (a disc over a dim sky) instead of the probe; ctrl+left drag\n"
    "                       then moves it; page up / down: its angular size\n"
    "  0-9                  probe: 0 the one given (or the default), 1-9 the bundled ones; drop a file to load it\n"
    "  + / -                exposure up / down (1/2 EV)\n"
    "  T                    tone curve: clamp, Reinhard, ACES\n"
    "  M                    display: albedo x transfer, transfer alone (grey), unshadowed, transfer x texture\n"
    "  G                    ambient fill (unshadowed term added): off, 0.25, 0.5, 1\n"
    "  K                    the probe as background (on / off)\n"
    "  U                    show the update: vertices being recomputed (red), their objects (amber)\n"
    "  O                    SH order shown: all, then bands 1, 2, ... (what each order adds)\n"
    "  V                    present mode: fifo, mailbox, immediate\n"
    "  P, F12               screenshot of the scene (PNG); shift+P: of the window, HUD included\n"
    "  H                    this help\n"
    "  Esc                  quit\n";

int userError(const std::string& message) {
    std::fprintf(stderr, "vkprt: %s\n", message.c_str());
    return kExitUsage;
}

// One line on stdout for an event that a test or a script driving the window waits for, flushed at once:
//   capture N written: PATH          the N-th capture or screenshot of the run is complete at PATH
//   selected NAME, selection cleared a click picked an object, or nothing
//   drag started: NAME               a press on the selection began dragging it
//   drag ended: NAME at (X, Y, Z)    the button was released; the object's origin, world space
//   update settled: ...              no update runs any more: every edit so far is on screen at its full count
void printEvent(const std::string& line) {
    std::fputs((line + "\n").c_str(), stdout);
    std::fflush(stdout);
}

// Which file a path names now (device and inode; nullopt: none). PNGs are written to a temporary name and renamed
// into place, so once the path names another file than when a capture was requested, that capture is complete.
using FileIdentity = std::pair<dev_t, ino_t>;
std::optional<FileIdentity> fileIdentity(const std::string& path) {
    struct stat st{};
    if (::stat(path.c_str(), &st) != 0) return std::nullopt;
    return FileIdentity{st.st_dev, st.st_ino};
}

std::vector<std::string> bundledProbes() {
    std::vector<std::string> out;
    std::error_code ec;
    Result<std::string> dir = resolveDataPath("scenes/probes");
    if (!dir) return out; // nothing to cycle through; the default probe's load names a missing data folder
    for (const auto& e : std::filesystem::directory_iterator(*dir, ec)) {
        std::string ext = e.path().extension().string();
        if (ext == ".hdr" || ext == ".exr") out.push_back(e.path().string());
    }
    std::sort(out.begin(), out.end());
    return out;
}

// Orbit, pan, zoom and fly on a look-at camera; up stays the world's +y.
struct CameraControl {
    static void orbit(Camera& c, glm::dvec2 delta) {
        glm::vec3 offset = c.eye - c.target;
        float r = glm::length(offset);
        float yaw = std::atan2(offset.x, offset.z) - float(delta.x) * 0.008f;
        float pitch = std::asin(std::clamp(offset.y / r, -1.0f, 1.0f)) + float(delta.y) * 0.008f;
        pitch = std::clamp(pitch, -1.5f, 1.5f);
        c.eye = c.target + r * glm::vec3(std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw));
    }
    static void pan(Camera& c, glm::dvec2 delta, float height) {
        glm::vec3 forward = glm::normalize(c.target - c.eye);
        glm::vec3 right = glm::normalize(glm::cross(forward, c.up));
        glm::vec3 up = glm::cross(right, forward);
        float scale = glm::length(c.target - c.eye) * 2.0f * std::tan(glm::radians(c.fovYDegrees) * 0.5f) / height;
        glm::vec3 move = (-float(delta.x) * right + float(delta.y) * up) * scale;
        c.eye += move;
        c.target += move;
    }
    static void zoom(Camera& c, double steps) {
        glm::vec3 offset = c.eye - c.target;
        c.eye = c.target + offset * float(std::pow(0.88, steps));
    }
    static void fly(Camera& c, glm::vec3 local, float distance) {
        glm::vec3 forward = glm::normalize(c.target - c.eye);
        glm::vec3 right = glm::normalize(glm::cross(forward, c.up));
        glm::vec3 move = (local.x * right + local.y * c.up + local.z * forward) * distance;
        c.eye += move;
        c.target += move;
    }
};

Bounds worldBoundsOf(const Scene& scene, uint32_t object) {
    const Object& o = scene.objects[object];
    const Bounds& b = scene.meshes[o.mesh].bounds;
    Bounds out;
    for (int i = 0; i < 8; ++i)
        out.extend(glm::vec3(o.worldFromObject * glm::vec4((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y,
                                                          (i & 4) ? b.max.z : b.min.z, 1.0f)));
    return out;
}

ObjectState stateOf(const Session& s, uint32_t object) {
    return ObjectState{s.scene().objects[object].worldFromObject, s.deformation(object)};
}

void applyState(Session& s, uint32_t object, const ObjectState& state) {
    const ObjectState now = stateOf(s, object);
    if (now.worldFromObject != state.worldFromObject) s.setTransform(object, state.worldFromObject);
    if (!(now.deformation.kind == state.deformation.kind && now.deformation.amount == state.deformation.amount &&
          now.deformation.frequency == state.deformation.frequency))
        s.setDeformation(object, state.deformation);
}

// The presented image (in PRESENT_SRC_KHR) into `buffer`, tightly packed, and back: the overlay's (or the
// blit's) writes -> the copy -> presentation.
void recordWindowCopy(VkCommandBuffer cmd, VkImage image, VkExtent2D extent, const vk::Buffer& buffer) {
    vk::recordColorReadback(cmd, image, extent, buffer,
                            {VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
                             VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                             VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT},
                            {VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_2_NONE, 0});
}

// One swapchain image made from the session's frame: colour (in `layout`) -> a copy (same format and size: the
// session renders in the swapchain's format) or a blit -> present layout (or left in TRANSFER_DST_OPTIMAL for the
// overlay).
void recordPresentCopy(VkCommandBuffer cmd, const vk::Image& color, VkImageLayout layout, VkImage target,
                       VkFormat targetFormat, VkExtent2D extent, bool leaveForOverlay) {
    const bool copy = color.desc().format == targetFormat && color.desc().width == extent.width &&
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
} // namespace

int runViewer(const ViewerOptions& options) {
    Result<PresentMode> requestedMode = parsePresentMode(options.presentMode);
    if (!requestedMode) return userError("--present: " + requestedMode.error().message);
    Result<Scene> scene = loadScene(options.scene);
    if (!scene) return userError(scene.error().message);
    std::optional<Script> script;
    if (!options.script.empty()) {
        Result<Script> s = loadScript(options.script);
        if (!s) return userError(s.error().message);
        if (Status c = checkObjects(*s, *scene); !c) return userError(c.error().message);
        script = std::move(s.value());
    }
    Result<std::string> resolvedProbe = options.probe.empty() ? resolveDataPath(kDefaultProbe) : options.probe;
    if (!resolvedProbe) return userError(resolvedProbe.error().message);
    const std::string probePath = *resolvedProbe;
    Result<Probe> probe = loadProbe(probePath);
    if (!probe) return userError(probe.error().message);
    std::map<std::string, Probe> scriptProbes;
    if (script) {
        Result<std::map<std::string, Probe>> p = loadScriptProbes(*script);
        if (!p) return userError(p.error().message);
        scriptProbes = std::move(p.value());
    }

    Result<std::unique_ptr<Window>> window =
        Window::create(options.session.width, options.session.height, "vkprt - " + scene->path);
    if (!window) return userError(window.error().message);
    Window& win = **window;
    vk::ContextOptions co;
    co.validate = options.validate;
    co.deviceSelector = options.device;
    co.instanceExtensions = Window::requiredInstanceExtensions();
    co.deviceExtensions = {VK_KHR_SWAPCHAIN_EXTENSION_NAME};
    Result<std::unique_ptr<vk::Context>> ctxResult = vk::Context::create(co);
    if (!ctxResult) return userError(ctxResult.error().message);
    vk::Context& ctx = **ctxResult;
    Result<VkSurfaceKHR> surface = win.createSurface(ctx.instance());
    if (!surface) return userError(surface.error().message);
    glm::uvec2 fb = win.framebufferSize();
    Result<std::unique_ptr<Swapchain>> swapchainResult =
        Swapchain::create(ctx, *surface, *requestedMode, {std::max(fb.x, 1u), std::max(fb.y, 1u)});
    if (!swapchainResult) return userError(swapchainResult.error().message);
    Swapchain& swapchain = **swapchainResult;
    std::unique_ptr<Hud> hud;
    if (options.hud) {
        Result<std::unique_ptr<Hud>> h = Hud::create(ctx, win, swapchain);
        if (!h) return userError(h.error().message);
        hud = std::move(h.value());
    }

    SessionOptions so = options.session;
    if (swapchain.format() == VK_FORMAT_B8G8R8A8_SRGB || swapchain.format() == VK_FORMAT_R8G8B8A8_SRGB)
        so.colorFormat = swapchain.format(); // presenting is then a copy
    so.width = std::max(swapchain.extent().width, 1u);
    so.height = std::max(swapchain.extent().height, 1u);
    const Bounds bounds = scene->worldBounds();
    const std::string scenePath = scene->path;
    auto session = std::make_unique<Session>(ctx, std::move(scene.value()), *probe, so);
    session->setDisplayMode(options.display);
    session->setDisplayFlags(options.displayFlags);
    session->setShownBands(options.shownBands);
    std::optional<ScriptDriver> driver;
    if (script) driver.emplace(*script, std::move(scriptProbes), bounds, options.captureDir);
    std::vector<std::string> probes = bundledProbes();

    VkSemaphore acquired[Scheduler::kMaxFramesInFlight] = {};
    for (VkSemaphore& s : acquired) {
        VkSemaphoreCreateInfo info{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        VK_CHECK(vkCreateSemaphore(ctx.device(), &info, nullptr, &s));
    }
    std::printf("vkprt view: %s on %s, present mode %s (press H for the controls)\n", scenePath.c_str(),
                ctx.deviceInfo().name.c_str(), presentModeName(swapchain.mode()));
    std::fflush(stdout); // the line says the bake is done and frames begin (tests wait for it)

    PresentMode mode = *requestedMode;
    std::optional<uint32_t> selected;
    struct Drag {
        uint32_t object = 0;
        glm::vec3 planePoint{0.0f}, planeNormal{0.0f, 1.0f, 0.0f}, last{0.0f};
        ObjectState start;
    };
    std::optional<Drag> drag;
    EditHistory history;
    std::vector<FrameRecord> allFrames; // finished frames, for the graph and the report
    std::string probeName = std::filesystem::path(probePath).filename().string();
    bool showHelp = options.showHelp;
    struct SunLight {
        bool on = false;
        float azimuth = 0.8f, elevation = 0.9f, radiusDegrees = 4.0f, sky = 0.05f, irradiance = 3.14159265f;
    } sun;
    bool sunChanged = options.directional;
    sun.on = options.directional;
    auto applySun = [&] {
        glm::vec3 dir(std::cos(sun.elevation) * std::sin(sun.azimuth), std::sin(sun.elevation),
                      std::cos(sun.elevation) * std::cos(sun.azimuth));
        sh::DirectionalLight light;
        light.direction = dir;
        light.irradiance = glm::vec3(sun.irradiance);
        light.angularRadius = glm::radians(sun.radiusDegrees);
        session->setLightingRotation(glm::mat3(1.0f));
        session->setProbe(makeSunSkyProbe(dir, light.angularRadius, light.irradiance, glm::vec3(sun.sky)),
                          sh::projectSunSky(light, glm::vec3(sun.sky), sh::kMaxBands));
        probeName = "directional light";
    };
    std::optional<std::string> windowShot; // the next presented image, HUD included, goes to this PNG
    if (!options.windowScreenshot.empty() && options.screenshotAfter < 0.0) windowShot = options.windowScreenshot;
    bool windowShotArmed = options.windowScreenshot.empty();
    auto describe = [&](uint32_t o) { return session->scene().objects[o].name; };
    bool recreate = false, spinLighting = false, screenshotTaken = false;
    int screenshots = 0;
    const Clock::time_point t0 = Clock::now();
    Clock::time_point lastTitle = t0, lastFrame = t0;
    double t = 0.0;
    uint64_t loops = 0; // frames begun, for --fixed-step
    std::vector<std::string> captures;
    // Captures that the session writes beside the frame loop, not yet complete: their number in `captures`
    // (from 1), path, and the file the path named when they were requested.
    struct PendingCapture {
        size_t number;
        std::string path;
        std::optional<FileIdentity> was;
    };
    std::vector<PendingCapture> pendingCaptures;
    auto captureRequested = [&](const std::string& path) {
        captures.push_back(path);
        pendingCaptures.push_back({captures.size(), path, fileIdentity(path)});
    };
    auto reportWrittenCaptures = [&] {
        std::erase_if(pendingCaptures, [](const PendingCapture& c) {
            const std::optional<FileIdentity> now = fileIdentity(c.path);
            if (!now || now == c.was) return false;
            printEvent("capture " + std::to_string(c.number) + " written: " + c.path);
            return true;
        });
    };
    bool wasUpdating = false;
    size_t updatesSettled = 0; // update records already described by an "update settled" line
    std::optional<std::string> failure;
    const double period = options.frameCapHz > 0.0 ? 1.0 / options.frameCapHz : 0.0;
    Clock::time_point nextFrame = t0;
    // On a CPU device (lavapipe) vkQueuePresentKHR does the presentation's work itself: it waits until the
    // frame is rendered and copies it to the window (XPutImage). Presenting frame k right after submitting it
    // would leave the device idle while that happens and while frame k+1 is prepared, so there each frame is
    // presented after the next one is submitted: the device renders k+1 while the host shows k. A GPU
    // presents asynchronously, so there every frame is presented at once (no added latency). Needs a second
    // image to acquire while one waits (the swapchain asks for minImageCount + 1).
    const bool deferPresent = ctx.deviceInfo().type == VK_PHYSICAL_DEVICE_TYPE_CPU;
    std::optional<uint32_t> pendingPresent;
    // There the host's share of a frame is measured too: per frame, the time the loop was busy (all but the
    // frame cap's sleep) minus the device time; its median over the last frames is reserved out of the
    // update's budget (Session::setHostReserveMs), so that batches fill what the window leaves of each frame.
    // At most a quarter of the frame: a host slowed down far more than the device (validation layers, a loaded
    // machine) would otherwise leave the update only its minimum share (kMinUpdateShare).
    HostShare hostShare(1000.0 / options.session.targetHz, 0.25);
    std::optional<Clock::time_point> busySince;
    auto measureHostShare = [&](Clock::time_point busyEnd) {
        if (!deferPresent || !busySince) return;
        const double busyMs = std::chrono::duration<double, std::milli>(busyEnd - *busySince).count();
        session->setHostReserveMs(hostShare.add(busyMs, session->lastDeviceMs()));
    };
    auto flushPresent = [&] {
        if (pendingPresent && !swapchain.present(*pendingPresent)) recreate = true;
        pendingPresent.reset();
    };
    while (!win.shouldClose()) {
        measureHostShare(Clock::now());
        if (period > 0.0) {
            std::this_thread::sleep_until(nextFrame);
            nextFrame = std::max(nextFrame + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period)),
                                 Clock::now());
        }
        busySince = Clock::now();
        win.poll();
        if (hud) hud->newFrame();
        InputEvents ev = win.events();
        const bool mouseFree = !hud || !hud->wantsMouse(), keysFree = !hud || !hud->wantsKeyboard();
        if (!mouseFree) {
            ev.buttonsPressed.clear();
            ev.cursorDelta = glm::dvec2(0.0);
            ev.scroll = 0.0;
        }
        if (!keysFree) ev.keysPressed.clear();
        for (FrameRecord& f : session->takeFrames()) allFrames.push_back(f);
        const Clock::time_point now = Clock::now();
        const double dt = std::chrono::duration<double>(now - lastFrame).count();
        lastFrame = now;
        // Session time follows the clock; while a script plays it advances at most 0.1 s a frame, so that a
        // stall (lavapipe compiling shader variants on first use, a loaded machine) never jumps over a
        // script's events and captures out of order: a replay shows every step. --fixed-step: exactly that
        // much a frame (frame k at k * step, as in `vkprt bench`), whatever the machine's speed.
        if (options.fixedStep > 0.0) t = double(loops) * options.fixedStep;
        else if (driver) t += std::min(dt, 0.1);
        else t = std::chrono::duration<double>(now - t0).count();
        ++loops;

        // ---- input ----
        Camera cam = session->camera();
        bool camMoved = false;
        const glm::uvec2 size = win.framebufferSize();
        // Click: select (or drag the selection); a drag of the selection moves it, one undoable edit.
        const bool plainLeft = !win.modifierDown(GLFW_MOD_CONTROL | GLFW_MOD_SHIFT);
        for (int b : ev.buttonsPressed) {
            if (b != GLFW_MOUSE_BUTTON_LEFT || !plainLeft) continue;
            const Ray ray = cursorRay(cam, win.cursorPixels(), size);
            std::optional<Pick> hit = pick(session->bvh(), ray);
            if (hit && selected && hit->object == *selected) {
                Drag d;
                d.object = hit->object;
                d.planePoint = d.last = hit->point;
                if (win.keyDown(GLFW_KEY_Y)) { // vertical: a plane facing the camera, about the vertical
                    glm::vec3 f = cam.target - cam.eye;
                    d.planeNormal = glm::normalize(glm::vec3(f.x, 0.0f, f.z) + glm::vec3(1e-6f, 0.0f, 0.0f));
                }
                d.start = stateOf(*session, hit->object);
                drag = d;
                printEvent("drag started: " + describe(d.object));
            } else {
                selected = hit ? std::optional<uint32_t>(hit->object) : std::nullopt;
                printEvent(selected ? "selected " + describe(*selected) : std::string("selection cleared"));
            }
        }
        // A release ends the drag after this frame's motion: a move and the release polled together still move.
        const bool leftReleased = std::find(ev.buttonsReleased.begin(), ev.buttonsReleased.end(),
                                            GLFW_MOUSE_BUTTON_LEFT) != ev.buttonsReleased.end();
        // The cursor's motion in a poll that also saw a button go down does not orbit, pan, zoom or turn
        // anything: part of it (all, for a click at a new place: the move there, then the press) came before the
        // press, and a click whose release came a poll later turned the camera by the jump to where it clicked.
        const glm::dvec2 motion = ev.buttonsPressed.empty() ? ev.cursorDelta : glm::dvec2(0.0);
        const bool left = mouseFree && win.buttonDown(GLFW_MOUSE_BUTTON_LEFT);
        const bool middle = mouseFree && win.buttonDown(GLFW_MOUSE_BUTTON_MIDDLE);
        const bool right = mouseFree && win.buttonDown(GLFW_MOUSE_BUTTON_RIGHT);
        if (drag && (leftReleased || win.buttonDown(GLFW_MOUSE_BUTTON_LEFT))) {
            const Ray ray = cursorRay(cam, win.cursorPixels(), size);
            if (std::optional<glm::vec3> p = intersectPlane(ray, drag->planePoint, drag->planeNormal)) {
                glm::vec3 delta = *p - drag->last;
                if (drag->planeNormal.y != 0.0f) delta.y = 0.0f; // the ground plane
                else delta = glm::vec3(0.0f, delta.y, 0.0f);     // vertical only
                if (win.keyDown(GLFW_KEY_X)) delta = glm::vec3(delta.x, 0.0f, 0.0f);
                if (win.keyDown(GLFW_KEY_Z)) delta = glm::vec3(0.0f, 0.0f, delta.z);
                drag->last += delta;
                if (delta != glm::vec3(0.0f))
                    session->setTransform(drag->object, glm::translate(glm::mat4(1.0f), delta) *
                                                            session->scene().objects[drag->object].worldFromObject);
            }
            if (leftReleased) {
                history.push({drag->object, drag->start, stateOf(*session, drag->object)});
                const glm::vec3 origin(session->scene().objects[drag->object].worldFromObject[3]);
                char at[96];
                std::snprintf(at, sizeof at, " at (%.3f, %.3f, %.3f)", origin.x, origin.y, origin.z);
                printEvent("drag ended: " + describe(drag->object) + at);
                drag.reset();
            }
        } else if (left && win.modifierDown(GLFW_MOD_CONTROL) && sun.on) {
            if (motion != glm::dvec2(0.0)) {
                sun.azimuth -= float(motion.x) * 0.01f;
                sun.elevation = std::clamp(sun.elevation - float(motion.y) * 0.01f, -1.5f, 1.5f);
                sunChanged = true;
            }
        } else if (left && win.modifierDown(GLFW_MOD_CONTROL)) {
            float angle = float(motion.x) * 0.01f;
            if (angle != 0.0f)
                session->setLightingRotation(glm::mat3(glm::rotate(glm::mat4(1.0f), angle, glm::vec3(0, 1, 0))) *
                                             session->lightingRotation());
        } else if ((left && win.modifierDown(GLFW_MOD_SHIFT)) || middle) {
            CameraControl::pan(cam, motion, float(std::max(size.y, 1u)));
            camMoved = motion != glm::dvec2(0.0);
        } else if (left && !drag) {
            CameraControl::orbit(cam, motion);
            camMoved = motion != glm::dvec2(0.0);
        } else if (right) {
            CameraControl::zoom(cam, -motion.y * 0.02);
            camMoved = motion.y != 0.0;
        }
        if (ev.scroll != 0.0) {
            CameraControl::zoom(cam, ev.scroll);
            camMoved = true;
        }
        glm::vec3 fly(0.0f);
        if (keysFree && win.keyDown(GLFW_KEY_W)) fly.z += 1;
        if (win.keyDown(GLFW_KEY_S)) fly.z -= 1;
        if (win.keyDown(GLFW_KEY_D)) fly.x += 1;
        if (win.keyDown(GLFW_KEY_A)) fly.x -= 1;
        if (win.keyDown(GLFW_KEY_E)) fly.y += 1;
        if (win.keyDown(GLFW_KEY_Q)) fly.y -= 1;
        if (!keysFree) fly = glm::vec3(0.0f);
        if (fly != glm::vec3(0.0f)) {
            CameraControl::fly(cam, fly, float(dt) * 0.5f * glm::length(bounds.max - bounds.min));
            camMoved = true;
        }
        std::optional<std::string> screenshot;
        for (int key : ev.keysPressed) {
            switch (key) {
            case GLFW_KEY_ESCAPE: win.requestClose(); break;
            case GLFW_KEY_H:
                showHelp = !showHelp;
                if (!hud) {
                    std::fputs(kHelp, stdout);
                    std::fflush(stdout);
                }
                break;
            case GLFW_KEY_Z:
            case GLFW_KEY_Y:
                if (win.modifierDown(GLFW_MOD_CONTROL)) {
                    const bool redo = key == GLFW_KEY_Y || win.modifierDown(GLFW_MOD_SHIFT);
                    if (std::optional<Edit> e = redo ? history.redo() : history.undo())
                        applyState(*session, e->object, redo ? e->after : e->before);
                }
                break;
            case GLFW_KEY_F:
                cam = frameBounds(bounds, float(size.x) / float(std::max(size.y, 1u)), cam.fovYDegrees);
                camMoved = true;
                break;
            case GLFW_KEY_R: spinLighting = !spinLighting; break;
            case GLFW_KEY_M:
                session->setDisplayMode(
                    ScenePass::DisplayMode((uint32_t(session->displayMode()) + 1) % ScenePass::kDisplayModes));
                break;
            case GLFW_KEY_G: {
                const float a = session->ambient();
                session->setAmbient(a < 0.125f ? 0.25f : a < 0.375f ? 0.5f : a < 0.75f ? 1.0f : 0.0f);
                break;
            }
            case GLFW_KEY_K: session->setBackground(!session->background()); break;
            case GLFW_KEY_O: {
                const int bands = session->transferSettings().bands, shown = session->shownBands();
                session->setShownBands(shown == 0 ? 1 : shown + 1 >= bands ? 0 : shown + 1);
                break;
            }
            case GLFW_KEY_L:
                sun.on = !sun.on;
                if (sun.on) sunChanged = true;
                else {
                    session->setProbe(*probe);
                    probeName = std::filesystem::path(probePath).filename().string();
                }
                break;
            case GLFW_KEY_PAGE_UP:
            case GLFW_KEY_PAGE_DOWN:
                if (sun.on) {
                    sun.radiusDegrees = std::clamp(sun.radiusDegrees * (key == GLFW_KEY_PAGE_UP ? 1.25f : 0.8f), 0.27f, 45.0f);
                    sunChanged = true;
                }
                break;
            case GLFW_KEY_U:
                session->setDisplayFlags(session->displayFlags() ? 0u : DISPLAY_FLAG_QUEUED | DISPLAY_FLAG_AFFECTED);
                break;
            case GLFW_KEY_C:
                if (selected) {
                    Bounds b = worldBoundsOf(session->scene(), *selected);
                    glm::vec3 dir = glm::normalize(cam.eye - cam.target);
                    float r = 0.5f * glm::length(b.max - b.min);
                    cam.target = b.center();
                    cam.eye = cam.target + dir * (r / std::sin(glm::radians(cam.fovYDegrees) * 0.5f) * 1.1f);
                    camMoved = true;
                }
                break;
            case GLFW_KEY_LEFT_BRACKET:
            case GLFW_KEY_RIGHT_BRACKET:
            case GLFW_KEY_COMMA:
            case GLFW_KEY_PERIOD:
            case GLFW_KEY_B:
            case GLFW_KEY_N: {
                if (!selected) break;
                ObjectState before = stateOf(*session, *selected), after = before;
                const glm::mat4& m = before.worldFromObject;
                const glm::vec3 pivot = glm::vec3(m[3]);
                const bool shift = win.modifierDown(GLFW_MOD_SHIFT);
                if (key == GLFW_KEY_LEFT_BRACKET || key == GLFW_KEY_RIGHT_BRACKET) {
                    float a = glm::radians(key == GLFW_KEY_LEFT_BRACKET ? -15.0f : 15.0f);
                    after.worldFromObject = glm::translate(glm::mat4(1.0f), pivot) *
                                            glm::rotate(glm::mat4(1.0f), a, glm::vec3(0, 1, 0)) *
                                            glm::translate(glm::mat4(1.0f), -pivot) * m;
                } else if (key == GLFW_KEY_COMMA || key == GLFW_KEY_PERIOD) {
                    float f = key == GLFW_KEY_PERIOD ? 1.1f : 1.0f / 1.1f;
                    after.worldFromObject = m * glm::scale(glm::mat4(1.0f), glm::vec3(f));
                } else {
                    DeformKind kind = key == GLFW_KEY_B ? DeformKind::Bend : DeformKind::Wave;
                    float step = (kind == DeformKind::Bend ? 0.1f : 0.05f) * (shift ? -1.0f : 1.0f);
                    float amount = before.deformation.kind == kind ? before.deformation.amount : 0.0f;
                    after.deformation = Deformation{kind, amount + step, before.deformation.frequency};
                }
                applyState(*session, *selected, after);
                history.push({*selected, before, after});
                break;
            }
            case GLFW_KEY_T: session->setToneMap(session->exposure(), (session->toneCurve() + 1) % 3); break;
            case GLFW_KEY_EQUAL:
            case GLFW_KEY_KP_ADD: session->setToneMap(session->exposure() + 0.5f, session->toneCurve()); break;
            case GLFW_KEY_MINUS:
            case GLFW_KEY_KP_SUBTRACT: session->setToneMap(session->exposure() - 0.5f, session->toneCurve()); break;
            case GLFW_KEY_V:
                mode = PresentMode((int(mode) + 1) % 3);
                recreate = true;
                break;
            case GLFW_KEY_P:
            case GLFW_KEY_F12:
                if (win.modifierDown(GLFW_MOD_SHIFT)) {
                    windowShot = (std::filesystem::path(options.captureDir) /
                                  ("vkprt-window-" + std::to_string(++screenshots) + ".png"))
                                     .string();
                    break;
                }
                screenshot = (std::filesystem::path(options.captureDir) /
                              ("vkprt-screenshot-" + std::to_string(++screenshots) + ".png"))
                                 .string();
                break;
            default:
                if (key >= GLFW_KEY_0 && key <= GLFW_KEY_9) {
                    int k = key - GLFW_KEY_0;
                    if (k == 0) {
                        session->setProbe(*probe);
                        probeName = std::filesystem::path(probePath).filename().string();
                    } else if (size_t(k) <= probes.size()) {
                        Result<Probe> p = loadProbe(probes[k - 1]);
                        if (p) {
                            session->setProbe(*p);
                            probeName = std::filesystem::path(probes[k - 1]).filename().string();
                        }
                        else std::fprintf(stderr, "vkprt: %s\n", p.error().message.c_str());
                    }
                }
            }
        }
        for (const std::string& path : ev.dropped) {
            Result<Probe> p = loadProbe(path);
            if (p) {
                session->setProbe(*p);
                probeName = std::filesystem::path(path).filename().string();
            } else {
                std::fprintf(stderr, "vkprt: %s\n", p.error().message.c_str()); // the viewer goes on
            }
        }
        if (spinLighting)
            session->setLightingRotation(glm::mat3(glm::rotate(glm::mat4(1.0f), float(dt) * 0.5f, glm::vec3(0, 1, 0))) *
                                         session->lightingRotation());
        if (hud) {
            ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
            if (options.hudCollapsed) ImGui::SetNextWindowCollapsed(true, ImGuiCond_FirstUseEver);
            // Auto-sized, sections folded by default: on lavapipe every pixel the panel covers costs a blend.
            ImGui::Begin("vkprt", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
            ImGui::Text("%s on %s", std::filesystem::path(scenePath).filename().c_str(), ctx.deviceInfo().name.c_str());
            // frame times of the finished frames: the device interval between frames, and their GPU time
            const size_t n = std::min<size_t>(allFrames.size(), 240);
            std::vector<float> ms;
            for (size_t i = allFrames.size() - n; i < allFrames.size(); ++i) ms.push_back(float(allFrames[i].frameMs));
            const FrameRecord* last = allFrames.empty() ? nullptr : &allFrames.back();
            ImGui::Text("%.1f fps, frame %.2f ms, GPU %.2f ms (render %.2f, update %.2f)", dt > 0 ? 1.0 / dt : 0.0,
                        last ? last->frameMs : 0.0, last ? last->graphicsMs + last->computeMs : 0.0,
                        last ? last->graphicsMs : 0.0, last ? last->computeMs : 0.0);
            if (last && last->passMask) { // the render's passes (FramePass), device ms
                std::string passes;
                for (uint32_t p = 0; p < kFramePassCount; ++p)
                    if (last->passMask & (1u << p)) {
                        char ms[48];
                        std::snprintf(ms, sizeof ms, "%s%s %.2f", passes.empty() ? "" : ", ", framePassName(FramePass(p)),
                                      last->passMs[p]);
                        passes += ms;
                    }
                ImGui::Text("passes (ms): %s", passes.c_str());
            }
            if (deferPresent) ImGui::Text("presenting on the host: %.2f ms a frame kept from the update", session->hostReserveMs());
            if (!ms.empty()) ImGui::PlotLines("##frames", ms.data(), int(ms.size()), 0, "frame time (ms)", 0.0f, 50.0f, ImVec2(300, 40));
            const auto& u = session->currentUpdate();
            if (u && last) {
                double rays = 0, compute = 0;
                for (size_t i = allFrames.size() - n; i < allFrames.size(); ++i) {
                    rays += double(allFrames[i].rays);
                    compute += allFrames[i].computeMs;
                }
                const Session::ObjectProgress objects = session->updateObjectProgress();
                ImGui::Text("updating: %u of %u objects, %u of %u vertices done, %.1f s since the edit", objects.done,
                            objects.queued, last->done, last->queued, t - u->start);
                ImGui::ProgressBar(last->queued ? float(last->done) / float(last->queued) : 0.0f, ImVec2(300, 0));
                ImGui::Text("%.2f M rays/s of update time, %u edit(s)", compute > 0 ? rays / compute * 1e-3 : 0.0, u->edits);
                const Session::UpdateBudget& budget = session->updateBudget();
                ImGui::Text("update budget %.2f ms a frame%s", budget.ms,
                            budget.minimum ? " (its minimum: rendering fills the frame)" : "");
            } else {
                ImGui::Text("transfer up to date (%zu updates so far)", session->updates().size());
            }
            const transfer::Settings ts = session->transferSettings();
            ImGui::Text("probe %s; %d bands (order %d), %u samples", probeName.c_str(), ts.bands, ts.bands - 1, ts.samples);
            if (ImGui::CollapsingHeader("transfer")) {
                // A change recomputes every vertex progressively (coarse first), the old shading shown meanwhile.
                static const uint32_t kSamples[] = {64, 128, 256, 400, 1024, 2048, 4096};
                int current = 0;
                for (int i = 0; i < 7; ++i)
                    if (kSamples[i] == ts.samples) current = i;
                const char* names[] = {"64", "128", "256", "400", "1024", "2048", "4096"};
                int chosen = current;
                if (ImGui::Combo("samples per vertex", &chosen, names, 7) && kSamples[chosen] != ts.samples) {
                    transfer::Settings next = ts;
                    next.samples = kSamples[chosen];
                    session->setTransferSettings(next);
                }
                const char* bandNames[] = {"1", "2", "3", "4", "5", "6", "7", "8"};
                int band = ts.bands - 1;
                if (ImGui::Combo("SH bands", &band, bandNames, 8) && band + 1 != ts.bands) {
                    transfer::Settings next = ts;
                    next.bands = band + 1;
                    session->setTransferSettings(next);
                }
            }
            if (ImGui::CollapsingHeader("lighting and display")) {
            float ev2 = session->exposure();
            if (ImGui::SliderFloat("exposure (EV)", &ev2, -8.0f, 8.0f)) session->setToneMap(ev2, session->toneCurve());
            int curve = int(session->toneCurve());
            const char* curves[] = {"clamp", "Reinhard", "ACES"};
            if (ImGui::Combo("tone curve", &curve, curves, 3)) session->setToneMap(session->exposure(), uint32_t(curve));
            int display = int(session->displayMode());
            const char* displays[ScenePass::kDisplayModes];
            for (uint32_t m = 0; m < ScenePass::kDisplayModes; ++m)
                displays[m] = ScenePass::displayModeLabel(ScenePass::DisplayMode(m));
            if (ImGui::Combo("display", &display, displays, int(ScenePass::kDisplayModes)))
                session->setDisplayMode(ScenePass::DisplayMode(display));
            float ambient = session->ambient();
            if (ImGui::SliderFloat("ambient fill", &ambient, 0.0f, 2.0f)) session->setAmbient(std::max(ambient, 0.0f));
            {
                const int bands = session->transferSettings().bands;
                int shown = session->shownBands() == 0 ? bands : session->shownBands();
                if (ImGui::SliderInt("SH bands shown", &shown, 1, bands))
                    session->setShownBands(shown >= bands ? 0 : shown);
            }
            bool background = session->background();
            if (ImGui::Checkbox("background", &background)) session->setBackground(background);
            ImGui::SameLine();
            bool showUpdate = session->displayFlags() != 0;
            if (ImGui::Checkbox("show the update", &showUpdate))
                session->setDisplayFlags(showUpdate ? DISPLAY_FLAG_QUEUED | DISPLAY_FLAG_AFFECTED : 0u);
            ImGui::Checkbox("turn the lighting", &spinLighting);
            ImGui::SameLine();
            if (ImGui::Checkbox("directional light", &sun.on)) {
                if (sun.on) sunChanged = true;
                else {
                    session->setProbe(*probe);
                    probeName = std::filesystem::path(probePath).filename().string();
                }
            }
            if (sun.on) {
                sunChanged |= ImGui::SliderAngle("azimuth", &sun.azimuth, -180.0f, 180.0f);
                sunChanged |= ImGui::SliderAngle("elevation", &sun.elevation, -90.0f, 90.0f);
                sunChanged |= ImGui::SliderFloat("angular radius (deg)", &sun.radiusDegrees, 0.27f, 45.0f, "%.2f",
                                                 ImGuiSliderFlags_Logarithmic);
                sunChanged |= ImGui::SliderFloat("sky", &sun.sky, 0.0f, 1.0f);
            }
            int pm = int(mode);
            const char* modes[] = {"fifo (vsync)", "mailbox", "immediate"};
            if (ImGui::Combo("present", &pm, modes, 3) && pm != int(mode)) {
                mode = PresentMode(pm);
                recreate = true;
            }
            }
            if (ImGui::CollapsingHeader("objects")) {
                for (uint32_t o = 0; o < session->scene().objects.size(); ++o) {
                    bool isSel = selected && *selected == o;
                    if (ImGui::Selectable(session->scene().objects[o].name.c_str(), isSel))
                        selected = isSel ? std::nullopt : std::optional<uint32_t>(o);
                }
                if (selected) {
                    ObjectState now = stateOf(*session, *selected);
                    float bend = now.deformation.kind == DeformKind::Bend ? now.deformation.amount : 0.0f;
                    float wave = now.deformation.kind == DeformKind::Wave ? now.deformation.amount : 0.0f;
                    static ObjectState sliderStart;
                    bool changed = false;
                    ObjectState next = now;
                    if (ImGui::SliderFloat("bend", &bend, -1.0f, 1.0f)) {
                        next.deformation = Deformation{DeformKind::Bend, bend, now.deformation.frequency};
                        changed = true;
                    }
                    if (ImGui::IsItemActivated()) sliderStart = now;
                    if (ImGui::IsItemDeactivatedAfterEdit()) history.push({*selected, sliderStart, stateOf(*session, *selected)});
                    if (ImGui::SliderFloat("wave", &wave, -0.3f, 0.3f)) {
                        next.deformation = Deformation{DeformKind::Wave, wave, now.deformation.frequency};
                        changed = true;
                    }
                    if (ImGui::IsItemActivated()) sliderStart = now;
                    if (ImGui::IsItemDeactivatedAfterEdit()) history.push({*selected, sliderStart, stateOf(*session, *selected)});
                    if (changed) applyState(*session, *selected, next);
                }
                ImGui::Text("undo %zu, redo %zu (ctrl+Z, ctrl+Y)", history.undoable(), history.redoable());
            }
            ImGui::Text("H: help");
            ImGui::End();
            if (showHelp) {
                ImGui::SetNextWindowPos(ImVec2(440, 8), ImGuiCond_FirstUseEver);
                ImGui::Begin("controls", &showHelp);
                ImGui::TextUnformatted(kHelp);
                ImGui::End();
            }
        }
        if (sunChanged && sun.on) applySun();
        sunChanged = false;
        if (camMoved) session->setCamera(fitDepthRange(cam, bounds));

        // ---- the script, screenshots ----
        if (driver)
            for (const std::string& c : driver->apply(*session, t)) captureRequested(c);
        if (options.screenshotAfter >= 0.0 && !windowShotArmed && t >= options.screenshotAfter) {
            windowShot = options.windowScreenshot;
            windowShotArmed = true;
        }
        if (options.screenshotAfter >= 0.0 && !screenshotTaken && t >= options.screenshotAfter) {
            screenshot = options.screenshot.empty()
                             ? (std::filesystem::path(options.captureDir) / "screenshot.png").string()
                             : options.screenshot;
            screenshotTaken = true;
        }
        if (screenshot) {
            session->requestCapture(*screenshot);
            captureRequested(*screenshot);
        }

        // ---- the frame ----
        if (size.x == 0 || size.y == 0) { // minimised: nothing to present
            flushPresent();
            if (hud) hud->skipFrame();
            win.waitEvents();
            continue;
        }
        if (ev.resized || recreate || size.x != swapchain.extent().width || size.y != swapchain.extent().height) {
            flushPresent();
            swapchain.recreate({size.x, size.y}, mode);
            if (hud) hud->swapchainRecreated(swapchain);
            session->resize(swapchain.extent().width, swapchain.extent().height);
            recreate = false;
        }
        session->waitForNextSlot();
        const uint32_t slot = session->nextSlot();
        uint32_t index = 0;
        if (!swapchain.acquire(acquired[slot], index)) {
            if (hud) hud->skipFrame();
            recreate = true;
            continue;
        }
        Session::FrameOutput out;
        const VkExtent2D extent = swapchain.extent();
        std::unique_ptr<vk::Buffer> shotBuffer;
        if (windowShot && !swapchain.canCopyOut()) {
            std::fprintf(stderr, "vkprt: this swapchain cannot be read back: no window screenshot\n");
            windowShot.reset();
        }
        if (windowShot)
            shotBuffer = std::make_unique<vk::Buffer>(ctx, VkDeviceSize(extent.width) * extent.height * 4,
                                                      VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::MemoryKind::Readback,
                                                      "window screenshot");
        const VkImage target = swapchain.image(index);
        out.record = [&](VkCommandBuffer cmd, const vk::Image& color, VkImageLayout layout) {
            recordPresentCopy(cmd, color, layout, target, swapchain.format(), extent, hud != nullptr);
            session->endPass(FramePass::Present);
            if (hud) hud->record(cmd, index);
            if (shotBuffer) recordWindowCopy(cmd, target, extent, *shotBuffer);
            if (hud || shotBuffer) session->endPass(FramePass::Hud);
        };
        VkSemaphoreSubmitInfo wait{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
        wait.semaphore = acquired[slot];
        wait.stageMask = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT; // the copy or blit into the image
        VkSemaphoreSubmitInfo signal{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
        signal.semaphore = swapchain.rendered(index);
        signal.stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
        out.waits = {wait};
        out.signals = {signal};
        session->frame(t, &out);
        if (deferPresent) {
            flushPresent(); // the previous frame, now that this one is queued behind it
            pendingPresent = index;
        } else if (!swapchain.present(index)) {
            recreate = true;
        }
        if (shotBuffer) { // a screenshot of the window: waits for this frame (a key press, not the frame loop)
            ctx.wait(session->lastGraphicsTicket());
            shotBuffer->invalidate();
            std::vector<uint8_t> rgba(static_cast<const uint8_t*>(shotBuffer->mapped()),
                                      static_cast<const uint8_t*>(shotBuffer->mapped()) + shotBuffer->size());
            const bool bgra = swapchain.format() == VK_FORMAT_B8G8R8A8_SRGB || swapchain.format() == VK_FORMAT_B8G8R8A8_UNORM;
            for (size_t i = 0; i < rgba.size(); i += 4) {
                if (bgra) std::swap(rgba[i], rgba[i + 2]);
                rgba[i + 3] = 255;
            }
            if (Status st = writePng(*windowShot, extent.width, extent.height, rgba.data()); !st) {
                failure = st.error().message;
                break;
            }
            captures.push_back(*windowShot);
            printEvent("capture " + std::to_string(captures.size()) + " written: " + *windowShot);
            windowShot.reset();
            if (options.screenshotAfter >= 0.0 && !script) win.requestClose();
        }

        if (std::chrono::duration<double>(now - lastTitle).count() > 0.5) {
            lastTitle = now;
            char title[256];
            const auto& u = session->currentUpdate();
            std::snprintf(title, sizeof title, "vkprt - %s - %.1f fps%s%s%s", std::filesystem::path(scenePath).filename().c_str(),
                          dt > 0 ? 1.0 / dt : 0.0, u ? " - updating" : "", selected ? " - selected: " : "",
                          selected ? describe(*selected).c_str() : "");
            win.setTitle(title);
        }
        if (session->captureError()) {
            failure = session->captureError()->message;
            break;
        }
        reportWrittenCaptures();
        // Edits are applied by session->frame(), so when no update runs after it, every edit made so far is
        // shown at its full sample count (the update ends with the frame that shows its last jobs).
        const bool updatingNow = session->updating();
        if (wasUpdating && !updatingNow) {
            std::string line = "update settled";
            if (session->updates().size() > updatesSettled) {
                const UpdateRecord& u = session->updates().back();
                char detail[128];
                std::snprintf(detail, sizeof detail, ": %u edit(s), %u vertices, %.2f s of session time", u.edits,
                              u.vertices, u.end - u.start);
                line += detail;
            }
            printEvent(line);
            updatesSettled = session->updates().size();
        }
        wasUpdating = updatingNow;
        if (options.screenshotAfter >= 0.0 && screenshotTaken && !script) win.requestClose();
        if ((options.exitAfterScript && driver && driver->finished(t) && !session->updating()))
            win.requestClose();
    }
    flushPresent();
    session->finish();
    if (session->captureError() && !failure) failure = session->captureError()->message;
    reportWrittenCaptures();
    for (const std::string& c : captures) std::printf("wrote %s\n", c.c_str());
    int status = kExitOk;
    if (!options.report.empty()) {
        BenchReport report;
        report.scene = scenePath;
        report.script = script ? script->name : "";
        report.device = ctx.deviceInfo().name;
        report.options.session = so;
        report.options.frameCapHz = options.frameCapHz;
        for (FrameRecord& f : session->takeFrames()) allFrames.push_back(f);
        report.frames = std::move(allFrames);
        report.updates = session->updates();
        report.cost = session->costModel().costs();
        report.raysPerSample = session->costModel().raysPerSample();
        report.captures = captures;
        summarizeFrames(report, 5);
        std::string json = reportJson(report);
        if (Status s = writeBytesAtomically(options.report, json.data(), json.size()); !s) {
            std::fprintf(stderr, "vkprt: %s\n", s.error().message.c_str());
            status = kExitUsage;
        } else {
            std::printf("frame time, idle:   median %.2f ms, p95 %.2f ms (%zu frames)\n", report.idle.median,
                        report.idle.p95, report.idle.count);
            std::printf("frame time, update: median %.2f ms, p95 %.2f ms (%zu frames)\n", report.update.median,
                        report.update.p95, report.update.count);
            std::printf("report: %s\n", options.report.c_str());
        }
    }
    session.reset();
    for (VkSemaphore s : acquired) vkDestroySemaphore(ctx.device(), s, nullptr);
    if (failure) {
        std::fprintf(stderr, "vkprt: %s\n", failure->c_str());
        return kExitUsage;
    }
    if (ctx.validationMessageCount() != 0) status = kExitFailure;
    return status;
}

} // namespace vkprt
